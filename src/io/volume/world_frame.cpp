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
                       const std::array<std::size_t, 3>& dims) {
    bool aligned = true;
    double length[3];
    for (int a = 0; a < 3; ++a) {
        length[a] = std::sqrt(axes[a][0] * axes[a][0] + axes[a][1] * axes[a][1] + axes[a][2] * axes[a][2]);
        for (int w = 0; w < 3; ++w)
            if (w != a && std::abs(axes[a][w]) > 1e-6 * length[a]) aligned = false;
    }
    WorldFrame frame;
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
    frame.note = !aligned        ? "oblique: rotation dropped, spacing = step lengths, origin = sample (0,0,0)"
                 : flips.empty() ? "axis-aligned"
                                 : "axis-aligned (" + flips + ")";
    return frame;
}

void place_in_world(Volume& volume, const WorldFrame& frame) {
    volume.spacing = frame.spacing;
    volume.origin = frame.origin;
    for (int a = 0; a < 3; ++a)
        if (frame.flipped[a]) flip(volume, a);
}

}  // namespace vkiso::io
