#include "world_frame.hpp"

#include <core/samples.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkiso::io {

namespace {

// Reverses the sample order along axis `a`, in the samples' own type.
void flip(Volume& v, int a) {
    const std::size_t n[3] = {v.nx, v.ny, v.nz};
    visit_sample_type(v.type, [&](auto tag) {
        auto* s = static_cast<decltype(tag)*>(v.data());
        for (std::size_t k = 0; k < (a == 2 ? n[2] / 2 : n[2]); ++k)
            for (std::size_t j = 0; j < (a == 1 ? n[1] / 2 : n[1]); ++j)
                for (std::size_t i = 0; i < (a == 0 ? n[0] / 2 : n[0]); ++i) {
                    const std::size_t mi = a == 0 ? n[0] - 1 - i : i, mj = a == 1 ? n[1] - 1 - j : j,
                                      mk = a == 2 ? n[2] - 1 - k : k;
                    std::swap(s[v.index(i, j, k)], s[v.index(mi, mj, mk)]);
                }
    });
}

// Beyond float's range a cast is undefined; an infinity is refused by
// Volume::validate with the file's name.
float narrow(double d) {
    return std::abs(d) <= double(std::numeric_limits<float>::max()) ? float(d)
                                                                     : std::numeric_limits<float>::infinity();
}

}  // namespace

WorldFrame world_frame(const std::array<std::array<double, 3>, 3>& axes, const std::array<double, 3>& origin,
                       const std::array<std::size_t, 3>& dims, const FrameField& from) {
    const auto refuse = [&](const std::string& why) {
        throw Error(from.file + ": " + from.field + ": " + why + " (singular frame)");
    };
    // Unit directions, so the tests below are relative and cannot overflow
    // (NIfTI-2 and NRRD steps are doubles of any size).
    double length[3], unit[3][3];
    for (int a = 0; a < 3; ++a) {
        for (int w = 0; w < 3; ++w)
            if (!std::isfinite(axes[a][w]) || !std::isfinite(origin[w])) refuse("not finite");
        length[a] = std::hypot(axes[a][0], axes[a][1], axes[a][2]);
        if (!(length[a] > 0) || !std::isfinite(length[a]))
            refuse(from.part + " " + std::to_string(a + 1) + " (axis " + "xyz"[a] + ") is zero");
        for (int w = 0; w < 3; ++w) unit[a][w] = axes[a][w] / length[a];
    }
    const auto cross = [&](int a, int b, int w) {
        const int p = (w + 1) % 3, q = (w + 2) % 3;
        return unit[a][p] * unit[b][q] - unit[a][q] * unit[b][p];
    };
    constexpr double kTolerance = 1e-6;  // of unit vectors: far above rounding, far below any real frame
    bool orthogonal = true;
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) {
            const double c = std::hypot(cross(a, b, 0), cross(a, b, 1), cross(a, b, 2));
            if (c <= kTolerance)
                refuse(from.part + "s " + std::to_string(a + 1) + " and " + std::to_string(b + 1) + " are parallel");
            const double dot = unit[a][0] * unit[b][0] + unit[a][1] * unit[b][1] + unit[a][2] * unit[b][2];
            if (std::abs(dot) > kTolerance) orthogonal = false;
        }
    const double det = unit[2][0] * cross(0, 1, 0) + unit[2][1] * cross(0, 1, 1) + unit[2][2] * cross(0, 1, 2);
    if (std::abs(det) <= kTolerance) refuse("the three " + from.part + "s lie in one plane");

    bool aligned = true;
    for (int a = 0; a < 3; ++a)
        for (int w = 0; w < 3; ++w)
            if (w != a && std::abs(unit[a][w]) > kTolerance) aligned = false;
    WorldFrame frame;
    for (int row = 0; row < 3; ++row) {
        for (int a = 0; a < 3; ++a) frame.matrix[row][a] = axes[a][row];
        frame.matrix[row][3] = origin[row];
    }
    frame.matrix[3] = {0, 0, 0, 1};
    frame.exact = aligned;
    std::string flips;
    for (int a = 0; a < 3; ++a) {
        frame.spacing[a] = narrow(length[a]);
        frame.origin[a] = narrow(origin[a]);
        if (aligned && axes[a][a] < 0) {
            // Sample n-1 becomes index 0: it sits at origin + (n-1) * step.
            frame.origin[a] = narrow(origin[a] + axes[a][a] * double(dims[a] - 1));
            frame.flipped[a] = true;
            flips += std::string(flips.empty() ? "" : ", ") + "xyz"[a] + " flipped";
        }
    }
    frame.note = aligned         ? (flips.empty() ? "axis-aligned" : "axis-aligned (" + flips + ")")
                 : orthogonal    ? "oblique: rotation dropped, spacing = step lengths, origin = sample (0,0,0)"
                                 : "sheared: shear and rotation dropped, spacing = step lengths, origin = sample (0,0,0)";
    return frame;
}

void place_in_world(Volume& volume, const WorldFrame& frame) {
    volume.spacing = frame.spacing;
    volume.origin = frame.origin;
    for (int a = 0; a < 3; ++a)
        if (frame.flipped[a]) flip(volume, a);
}

}  // namespace vkiso::io
