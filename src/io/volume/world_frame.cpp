#include "world_frame.hpp"

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>

namespace vkiso::io {

WorldFrame world_frame(const std::array<std::array<double, 3>, 3>& axes, const std::array<double, 3>& origin,
                       const FrameField& from) {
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

    // Each index axis along one world axis (any sign, any permutation)?
    bool aligned = true, permuted = false;
    for (int a = 0; a < 3; ++a) {
        int along = -1;
        for (int w = 0; w < 3; ++w)
            if (std::abs(unit[a][w]) > kTolerance) along = along < 0 ? w : 3;
        if (along == 3 || along < 0) aligned = false;
        else if (along != a) permuted = true;
    }
    WorldFrame frame;
    for (int row = 0; row < 3; ++row) {
        for (int a = 0; a < 3; ++a) frame.matrix[row][a] = axes[a][row];
        frame.matrix[row][3] = origin[row];
    }
    frame.matrix[3] = {0, 0, 0, 1};
    frame.orientation = orientation_code(frame.matrix);
    frame.note = frame.orientation + ", " +
                 (aligned ? (permuted ? "axis-aligned, axes permuted" : "axis-aligned")
                          : orthogonal ? "oblique" : "sheared");
    return frame;
}

void flip_lps_ras(std::array<std::array<double, 3>, 3>& axes, std::array<double, 3>& origin) {
    for (auto& axis : axes) axis[0] = -axis[0], axis[1] = -axis[1];
    origin[0] = -origin[0], origin[1] = -origin[1];
}

std::string orientation_code(const std::array<std::array<double, 4>, 4>& m) {
    static constexpr char kLetters[3][2] = {{'R', 'L'}, {'A', 'P'}, {'S', 'I'}};
    // nibabel's io_orientation: the nearest rotation to the frame's linear
    // part (its polar decomposition; here by Newton's iteration R <- (R +
    // R^-T) / 2, which converges for any invertible matrix), then, index
    // axis by index axis, the world axis it steps along most among those
    // no earlier index axis took.
    glm::dmat3 r(1.0);
    for (int c = 0; c < 3; ++c)
        for (int w = 0; w < 3; ++w) r[c][w] = m[w][c];
    for (int iteration = 0; iteration < 100; ++iteration) {
        const glm::dmat3 next = 0.5 * (r + glm::transpose(glm::inverse(r)));
        double change = 0;
        for (int c = 0; c < 3; ++c) change = std::max(change, glm::length(next[c] - r[c]));
        r = next;
        if (change < 1e-15) break;
    }
    std::string code;
    for (int a = 0; a < 3; ++a) {
        int along = 0;
        for (int w = 1; w < 3; ++w)
            if (std::abs(r[a][w]) > std::abs(r[a][along])) along = w;
        code += kLetters[along][r[a][along] < 0];
        for (int later = 0; later < 3; ++later) r[later][along] = 0;
    }
    return code;
}

glm::dmat4 to_glm(const std::array<std::array<double, 4>, 4>& matrix) {
    glm::dmat4 m(1.0);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m[c][r] = matrix[r][c];
    return m;
}

std::array<std::array<double, 4>, 4> from_glm(const glm::dmat4& m) {
    std::array<std::array<double, 4>, 4> matrix{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) matrix[r][c] = m[c][r];
    return matrix;
}

void place_in_world(Volume& volume, const WorldFrame& frame) { volume.set_index_to_world(to_glm(frame.matrix)); }

}  // namespace vkiso::io
