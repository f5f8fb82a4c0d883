// World frames (docs/frames.md): the grid is extracted as stored, and the
// mesh is then mapped by the volume's frame. Mapping after extraction, not
// reordering the samples, keeps the surface the grid's: Marching Cubes'
// choice on an ambiguous face is not mirror-symmetric, so a flipped copy of
// the samples would give another surface.
#include "frame.hpp"

#include <vkiso/vkiso.hpp>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace vkiso {

namespace {

bool is_identity(const glm::dmat4& m) { return m == glm::dmat4(1.0); }

std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

}  // namespace

glm::dmat4 index_to_world(const VolumeView& volume) {
    glm::dmat4 grid(1.0);
    for (int a = 0; a < 3; ++a) {
        grid[a][a] = double(volume.spacing[a]);
        grid[3][a] = double(volume.origin[a]);
    }
    return volume.frame * grid;
}

namespace {

// Volume's and VolumeView's set_index_to_world.
void place(const glm::dmat4& m, glm::vec3& spacing, glm::vec3& origin, glm::dmat4& frame) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) throw Error("index-to-world matrix: entry (" + std::to_string(r) + ", " +
                                                     std::to_string(c) + ") is not finite");
    if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1)
        throw Error("index-to-world matrix: its last row must be 0 0 0 1 (an affine map)");
    bool aligned = true;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (r == c ? !(m[c][r] > 0) : m[c][r] != 0) aligned = false;
    // The grid's floats must say the matrix exactly, or the frame holds it.
    for (int a = 0; a < 3 && aligned; ++a)
        if (double(float(m[a][a])) != m[a][a] || double(float(m[3][a])) != m[3][a]) aligned = false;
    if (aligned) {
        for (int a = 0; a < 3; ++a) {
            spacing[a] = float(m[a][a]);
            origin[a] = float(m[3][a]);
        }
        frame = glm::dmat4(1.0);
    } else {
        spacing = glm::vec3(1.0f);
        origin = glm::vec3(0.0f);
        frame = m;
    }
}

}  // namespace

void Volume::set_index_to_world(const glm::dmat4& m) { place(m, spacing, origin, frame); }
void VolumeView::set_index_to_world(const glm::dmat4& m) { place(m, spacing, origin, frame); }

void check_frame(const VolumeView& v, const std::string& who) {
    const glm::dmat4& f = v.frame;
    if (is_identity(f)) return;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(f[c][r]))
                throw Error(who + ": frame entry (" + std::to_string(r) + ", " + std::to_string(c) + ") is not finite");
    if (f[0][3] != 0 || f[1][3] != 0 || f[2][3] != 0 || f[3][3] != 1)
        throw Error(who + ": frame's last row must be 0 0 0 1 (an affine map)");
    // Invertible, relative to its columns' lengths, so the normals' inverse
    // transpose stays finite: the same bound the readers put on a header.
    const glm::dmat3 l(f);
    const double scale = glm::length(l[0]) * glm::length(l[1]) * glm::length(l[2]);
    if (!(std::abs(glm::determinant(l)) > 1e-12 * scale))
        throw Error(who + ": frame is singular (its three columns lie in one plane)");
    // Every grid corner's world coordinates within kMaxCoordinate.
    const glm::dmat4 m = index_to_world(v);
    const double n[3] = {double(v.nx - 1), double(v.ny - 1), double(v.first_plane + v.nz - 1)};
    for (int c = 0; c < 8; ++c) {
        const glm::dvec4 p = m * glm::dvec4(c & 1 ? n[0] : 0, c & 2 ? n[1] : 0, c & 4 ? n[2] : 0, 1);
        for (int a = 0; a < 3; ++a)
            if (!(std::abs(p[a]) <= kMaxCoordinate))
                throw Error(who + ": the frame puts a grid corner at " + "xyz"[a] + " = " + number(p[a]) +
                            "; coordinates are limited to +-2^60 (" + number(kMaxCoordinate) + ")");
    }
}

void transform_mesh(Mesh& mesh, const glm::dmat4& frame) {
    if (is_identity(frame)) return;
    const glm::dmat3 linear(frame);
    const glm::dvec3 shift(frame[3]);
    const glm::dmat3 normal_map = glm::transpose(glm::inverse(linear));
    for (glm::vec3& p : mesh.positions) p = glm::vec3(linear * glm::dvec3(p) + shift);
    for (glm::vec3& n : mesh.normals) {
        if (n == glm::vec3(0.0f)) continue;
        const glm::dvec3 w = normal_map * glm::dvec3(n);
        n = glm::vec3(w / glm::length(w));
    }
    if (glm::determinant(linear) < 0)
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
}

void reverse_facing(Mesh& mesh) {
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
    for (glm::vec3& n : mesh.normals)
        if (n != glm::vec3(0.0f)) n = -n;  // a zero normal stays +0, as every device writes it
}

std::string_view inside_name(Inside inside) { return inside == Inside::above ? "above" : "below"; }

Inside parse_inside(std::string_view name) {
    if (name == "below") return Inside::below;
    if (name == "above") return Inside::above;
    throw Error("inside: '" + std::string(name) + "' is neither 'below' nor 'above'");
}

}  // namespace vkiso
