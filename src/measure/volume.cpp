// The volume a mesh bounds (SPEC §5), by the divergence theorem: with
// F(p) = (p - o) / 3, div F = 1, so V = sum over the region's boundary of
// (p - o) . n dA / 3.
//
// A mesh cut by the grid box is closed by the parts of the box faces that lie
// in the region. Taking o = box.lo, those parts add nothing on the three low
// faces ((p - o) . n = 0 there) and L_a * A_a / 3 on the high face of axis a,
// where L_a is the box's length and A_a the area of the region on that face.
// A_a comes from Green's theorem in the face, A = closed integral of u dv with
// (u, v) measured from the face's low corner: the open edges of the mesh on
// the face give their part, the face's edge at u = U gives U times the length
// of the region on it, and nothing else does (u = 0 or dv = 0 elsewhere).
// That length runs from the points where the region's boundary arrives on the
// edge to those where it leaves, plus the stretch up to the box's high corner
// when that corner is in the region: the caller's one bit of knowledge.
#include "measure.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace vkiso::measure {

namespace {

double divergence_sum(const Mesh& mesh, const glm::dvec3& o) {
    double six_v = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::dvec3 a = glm::dvec3(mesh.positions[mesh.indices[3 * t]]) - o,
                         b = glm::dvec3(mesh.positions[mesh.indices[3 * t + 1]]) - o,
                         c = glm::dvec3(mesh.positions[mesh.indices[3 * t + 2]]) - o;
        six_v += glm::dot(a, glm::cross(b, c));
    }
    return six_v / 6.0;
}

// An antisymmetric hash of a directed edge: f(b, a) = -f(a, b) (mod 2^64), so
// the sum over a mesh's half-edges is 0 when every edge is run as often one
// way as the other (the mesh, as a chain, has no boundary), and otherwise is
// the sum over the unmatched ones, which is not 0 but by a 2^-64 accident.
// O(1) memory, where matching the edges up needs a table of them all.
std::uint64_t mix(std::uint64_t x) {  // splitmix64's finalizer
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}
std::uint64_t edge_hash(std::uint32_t a, std::uint32_t b) {
    return mix(a) * mix(b + 0x9e3779b97f4a7c15ull) - mix(b) * mix(a + 0x9e3779b97f4a7c15ull);
}

// Whether both points lie on one face of the box.
bool on_one_face(const glm::dvec3& pa, const glm::dvec3& pb, const Box& box) {
    for (int a = 0; a < 3; ++a)
        if ((pa[a] == box.lo[a] && pb[a] == box.lo[a]) || (pa[a] == box.hi[a] && pb[a] == box.hi[a])) return true;
    return false;
}

// A half-edge as its undirected edge (lower << 32 | upper) and its direction.
struct HalfEdge {
    std::uint64_t edge;
    bool down;  // runs upper -> lower
    bool operator<(const HalfEdge& o) const { return edge < o.edge || (edge == o.edge && down < o.down); }
};
HalfEdge half_edge(std::uint32_t a, std::uint32_t b) {
    return {std::uint64_t(std::min(a, b)) << 32 | std::max(a, b), a > b};
}

// Calls visit(from, to) for each directed edge run more often than its
// reverse, as often as it is in excess. Sorts `edges`.
template <class Visit>
void for_each_excess(std::vector<HalfEdge>& edges, Visit visit) {
    std::sort(edges.begin(), edges.end());
    for (std::size_t r = 0, e; r < edges.size(); r = e) {
        long net = 0;  // lower -> upper runs minus upper -> lower runs
        for (e = r; e < edges.size() && edges[e].edge == edges[r].edge; ++e) net += edges[e].down ? -1 : 1;
        const auto lo = std::uint32_t(edges[r].edge >> 32), hi = std::uint32_t(edges[r].edge);
        for (; net > 0; --net) visit(lo, hi);
        for (; net < 0; ++net) visit(hi, lo);
    }
}

// One pass over the triangles: calls triangle(a, b, c) with each one's
// corners, then visit(from, to) for each directed edge where the mesh is open
// (for_each_excess). Only the open edges on the box's faces are matched up
// explicitly; for the others it is checked, by the hash sum, that they all
// match, and the mesh has a hole if not.
template <class Triangle, class Visit>
void walk_triangles(const Mesh& mesh, const Box& box, Triangle triangle, Visit visit) {
    std::vector<HalfEdge> boxed;
    std::uint64_t off_box = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const std::uint32_t* i = &mesh.indices[3 * t];
        const glm::dvec3 p[3] = {glm::dvec3(mesh.positions[i[0]]), glm::dvec3(mesh.positions[i[1]]),
                                 glm::dvec3(mesh.positions[i[2]])};
        triangle(p[0], p[1], p[2]);
        for (int c = 0; c < 3; ++c) {
            const int d = c == 2 ? 0 : c + 1;
            if (i[c] == i[d]) continue;
            if (on_one_face(p[c], p[d], box)) boxed.push_back(half_edge(i[c], i[d]));
            else off_box += edge_hash(i[c], i[d]);
        }
    }
    if (off_box != 0) {
        // The error path: match the others up too, to name an open edge.
        auto on_box = [&](std::uint32_t a, std::uint32_t b) {
            return on_one_face(glm::dvec3(mesh.positions[a]), glm::dvec3(mesh.positions[b]), box);
        };
        auto next = [](std::size_t i) { return i % 3 == 2 ? i - 2 : i + 1; };
        std::vector<HalfEdge> off;
        for (std::size_t i = 0; i < mesh.triangle_count() * 3; ++i) {
            const std::uint32_t a = mesh.indices[i], b = mesh.indices[next(i)];
            if (a != b && !on_box(a, b)) off.push_back(half_edge(a, b));
        }
        std::string where;
        for_each_excess(off, [&](std::uint32_t a, std::uint32_t b) {
            if (where.empty()) where = std::to_string(a) + "-" + std::to_string(b);
        });
        throw Error("mesh is open at edge " + where + ", which does not lie on a face of the grid box: the mesh has a hole");
    }
    for_each_excess(boxed, visit);
}

// The volume closed against the box: six_v / 6 plus, on each high face, its
// length times the region's area on it over 3. `excess(visit)` calls
// visit(pa, pb) for each open edge on the box's faces, from pa to pb, in the
// order of for_each_excess.
template <class Excess>
double closed_volume(double six_v, const Box& box, bool hi_corner_inside, Excess excess) {
    const glm::dvec3 size = box.hi - box.lo;
    double area[3] = {0.0, 0.0, 0.0};     // Green's integral of u dv over the open edges on face hi_a
    double stretch[3] = {0.0, 0.0, 0.0};  // the region's length on that face's edge u = U
    excess([&](const glm::dvec3& pa, const glm::dvec3& pb) {
        for (int a = 0; a < 3; ++a) {
            if (pa[a] != box.hi[a] || pb[a] != box.hi[a]) continue;  // a low face adds nothing
            // The region's boundary in the face runs opposite to the mesh's
            // open edge: from pb to pa. (u, v) = the next two axes, so u x v
            // is the face's outward normal.
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            const double us = pb[u] - box.lo[u], vs = pb[v] - box.lo[v];
            const double ue = pa[u] - box.lo[u], ve = pa[v] - box.lo[v];
            area[a] += 0.5 * (us + ue) * (ve - vs);
            const bool start_on_edge = pb[u] == box.hi[u], end_on_edge = pa[u] == box.hi[u];
            if (end_on_edge && !start_on_edge) stretch[a] -= ve;  // arrives on the edge, runs along it
            if (start_on_edge && !end_on_edge) stretch[a] += vs;  // leaves the edge
        }
    });
    double volume = six_v / 6.0;
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const double face_area = area[a] + size[u] * (stretch[a] + (hi_corner_inside ? size[v] : 0.0));
        volume += size[a] * face_area / 3.0;
    }
    return volume;
}

// surface_figures, with the area summed only when `kArea`.
template <bool kArea>
SurfaceFigures figures(const Mesh& mesh, const Box& box, bool hi_corner_inside) {
    double surface = 0.0, six_v = 0.0;
    const auto triangle = [&](const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
        if constexpr (kArea) surface += 0.5 * glm::length(glm::cross(b - a, c - a));
        six_v += glm::dot(a - box.lo, glm::cross(b - box.lo, c - box.lo));
    };
    std::vector<std::pair<std::uint32_t, std::uint32_t>> open;
    walk_triangles(mesh, box, triangle, [&](std::uint32_t ia, std::uint32_t ib) { open.emplace_back(ia, ib); });
    const double volume = closed_volume(six_v, box, hi_corner_inside, [&](auto visit) {
        for (const auto& [ia, ib] : open) visit(glm::dvec3(mesh.positions[ia]), glm::dvec3(mesh.positions[ib]));
    });
    return {surface, volume};
}

}  // namespace

double enclosed_volume(const Mesh& mesh) { return divergence_sum(mesh, glm::dvec3(0.0)); }

EnclosedSide enclosed_side(const Mesh& mesh) {
    const double signed_volume = enclosed_volume(mesh);
    return {signed_volume < 0.0, std::abs(signed_volume)};
}

Box grid_box(const VolumeView& volume) {
    // In float, as the lattice places its points (reference/lattice.cpp), so a
    // vertex on a box face has exactly the face's coordinate.
    const glm::vec3 half_steps(float(2 * (volume.nx - 1)), float(2 * (volume.ny - 1)), float(2 * (volume.nz - 1)));
    return {glm::dvec3(volume.origin), glm::dvec3(volume.origin + volume.spacing * (0.5f * half_steps))};
}

double box_volume(const Box& box) {
    const glm::dvec3 size = box.hi - box.lo;
    return size.x * size.y * size.z;
}

double enclosed_volume(const Mesh& mesh, const Box& box, bool hi_corner_inside) {
    return figures<false>(mesh, box, hi_corner_inside).volume;
}

SurfaceFigures surface_figures(const Mesh& mesh, const Box& box, bool hi_corner_inside) {
    return figures<true>(mesh, box, hi_corner_inside);
}

double enclosed_volume(const Mesh& mesh, const VolumeView& volume, float iso) {
    volume.validate();
    const float corner = volume.at(volume.nx - 1, volume.ny - 1, volume.nz - 1);
    return enclosed_volume(mesh, grid_box(volume), corner < iso);
}

void SurfaceFiguresStream::add(const std::vector<glm::vec3>& positions, const std::uint32_t* indices,
                               std::size_t triangles, std::uint32_t shift) {
    for (std::size_t t = 0; t < triangles; ++t) {
        const std::uint32_t* i = &indices[3 * t];
        const glm::dvec3 p[3] = {glm::dvec3(positions[i[0]]), glm::dvec3(positions[i[1]]), glm::dvec3(positions[i[2]])};
        surface_ += 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
        six_v_ += glm::dot(p[0] - box_.lo, glm::cross(p[1] - box_.lo, p[2] - box_.lo));
        for (int c = 0; c < 3; ++c) {
            const int d = c == 2 ? 0 : c + 1;
            if (i[c] == i[d]) continue;
            const std::uint32_t a = i[c] + shift, b = i[d] + shift;
            if (on_one_face(p[c], p[d], box_)) {
                const HalfEdge h = half_edge(a, b);
                boxed_.push_back({h.edge, h.down, a < b ? p[c] : p[d], a < b ? p[d] : p[c]});
            } else {
                off_box_ += edge_hash(a, b);
            }
        }
    }
}

SurfaceFigures SurfaceFiguresStream::finish(bool hi_corner_inside) {
    if (off_box_ != 0) throw Error("mesh is open at an edge that does not lie on a face of the grid box: the mesh has a hole");
    std::sort(boxed_.begin(), boxed_.end(), [](const BoxEdge& x, const BoxEdge& y) {
        return x.edge < y.edge || (x.edge == y.edge && x.down < y.down);
    });
    const double volume = closed_volume(six_v_, box_, hi_corner_inside, [&](auto visit) {
        for (std::size_t r = 0, e; r < boxed_.size(); r = e) {
            long net = 0;  // lower -> upper runs minus upper -> lower runs
            for (e = r; e < boxed_.size() && boxed_[e].edge == boxed_[r].edge; ++e) net += boxed_[e].down ? -1 : 1;
            for (; net > 0; --net) visit(boxed_[r].lo, boxed_[r].hi);
            for (; net < 0; ++net) visit(boxed_[r].hi, boxed_[r].lo);
        }
    });
    return {surface_, volume};
}

}  // namespace vkiso::measure
