// The volume enclosed with the iso-surface, as the paper computes it for the
// tetrahedral methods (§3.3): "There are three cases for a tetrahedron: 1. The
// whole tetrahedron is outside of the iso-surface – does not affect the total
// volume computation. 2. The whole tetrahedron is inside – the whole
// tetrahedron contributes to the total volume. 3. The tetrahedron is
// intersected with the iso-surface – we have to compute the part of the
// tetrahedron which is inside of the iso-surface."
//
// "Inside" is the object's inside, value < iso. The cut part of a tetrahedron
// is the polyhedron bounded by the method's own triangles in it (the same
// table, the same diagonal of a cut quad) and the inside parts of its four
// faces, whose cut points come from Lattice::interpolate on the same lattice
// edges as the mesh's vertices: bit for bit the mesh's positions. Its volume
// is summed by the divergence theorem about one of its corners. A face shared
// by two tetrahedra is split the same way in both (its fan starts at the
// point with the smallest lattice key), so over the whole grid the faces
// cancel and the total equals the volume the mesh bounds, closed against the
// grid box where it leaves it.
#include "reference.hpp"
#include "walk.hpp"

#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <string>
#include <tuple>

namespace vkiso::reference {

namespace {

// A point of the inside polyhedron: a tetrahedron corner or a cut point, with
// a key that names it the same way in every tetrahedron that sees it.
struct PolyPoint {
    glm::dvec3 p;
    std::tuple<int, int, int, int, int, int> key;
};

std::tuple<int, int, int, int, int, int> key_of(Point a, Point b) {
    const auto ka = std::make_tuple(a.x, a.y, a.z), kb = std::make_tuple(b.x, b.y, b.z);
    const auto& lo = ka < kb ? ka : kb;
    const auto& hi = ka < kb ? kb : ka;
    return std::tuple_cat(lo, hi);
}

double det6(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& o) {
    return glm::dot(a - o, glm::cross(b - o, c - o));
}

class TetVolume {
public:
    TetVolume(const Lattice& lattice, std::span<const tables::Slot> slots) : lattice_(lattice), slots_(slots) {}

    // Six times the volume of { value < iso } in tetrahedron `tet` at (i, j, k).
    double six_volume(int i, int j, int k, const tables::Tet& tet) const {
        Point q[4];
        bool in[4];
        int n_in = 0, index = 0;
        for (int v = 0; v < 4; ++v) {
            q[v] = {2 * i + tet.v[v].x, 2 * j + tet.v[v].y, 2 * k + tet.v[v].z};
            in[v] = !lattice_.inside(q[v]);  // the paper's bit 1 is value >= iso: outside the object
            n_in += in[v];
            if (!in[v]) index |= 1 << v;
        }
        if (n_in == 0) return 0.0;
        glm::dvec3 x[4];
        for (int v = 0; v < 4; ++v) x[v] = glm::dvec3(lattice_.position(q[v]));
        const double whole = det6(x[1], x[2], x[3], x[0]);
        if (n_in == 4) return std::abs(whole);

        // Cut points on the tetrahedron's edges, on the mesh's own lattice edges.
        PolyPoint cut[6];
        for (int e = 0; e < 6; ++e) {
            const int v0 = tables::kTetEdgeVertices[e][0], v1 = tables::kTetEdgeVertices[e][1];
            if (in[v0] == in[v1]) continue;
            const tables::EdgeRef& ref = tet.edge[e];
            const tables::Slot& slot = slots_[ref.slot];
            const int ox = 2 * (i + ref.owner.x), oy = 2 * (j + ref.owner.y), oz = 2 * (k + ref.owner.z);
            const Point a{ox + slot.a.x, oy + slot.a.y, oz + slot.a.z}, b{ox + slot.b.x, oy + slot.b.y, oz + slot.b.z};
            glm::vec3 position, normal;
            lattice_.interpolate(a, b, position, normal);
            cut[e] = {glm::dvec3(position), key_of(a, b)};
        }
        auto edge_of = [](int a, int b) {
            for (int e = 0; e < 6; ++e)
                if ((tables::kTetEdgeVertices[e][0] == a && tables::kTetEdgeVertices[e][1] == b) ||
                    (tables::kTetEdgeVertices[e][0] == b && tables::kTetEdgeVertices[e][1] == a))
                    return e;
            return -1;
        };

        const glm::dvec3& o = x[0];
        double six_v = 0.0;
        // The method's triangles face toward increasing values: out of the region.
        for (int t = 0; t < tables::kTetTriangleCount[index]; ++t) {
            const auto& edges = tables::kTetTriangleEdges[index];
            six_v += det6(cut[edges[3 * t]].p, cut[edges[3 * t + 1]].p, cut[edges[3 * t + 2]].p, o);
        }
        // The faces, wound outward for a positively oriented tetrahedron
        // (reversed otherwise), each clipped to its inside part.
        static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
        const bool positive = whole > 0.0;
        for (const auto& f : kFaces) {
            const int cycle[3] = {f[0], positive ? f[1] : f[2], positive ? f[2] : f[1]};
            PolyPoint poly[4];
            int n = 0;
            for (int s = 0; s < 3; ++s) {
                const int a = cycle[s], b = cycle[(s + 1) % 3];
                if (in[a]) poly[n++] = {x[a], key_of(q[a], q[a])};
                if (in[a] != in[b]) poly[n++] = cut[edge_of(a, b)];
            }
            if (n < 3) continue;
            int start = 0;
            for (int s = 1; s < n; ++s)
                if (poly[s].key < poly[start].key) start = s;
            for (int s = 1; s + 1 < n; ++s)
                six_v += det6(poly[start].p, poly[(start + s) % n].p, poly[(start + s + 1) % n].p, o);
        }
        return six_v;
    }

private:
    const Lattice& lattice_;
    std::span<const tables::Slot> slots_;
};

}  // namespace

double tetrahedral_volume(const VolumeView& volume, float iso, Method method) {
    volume.validate();
    if (!std::isfinite(iso)) throw Error("iso value must be finite");
    const TetsOf tets_of = reference::tets_of(method);
    if (!tets_of) throw Error("tetrahedral volume: " + std::string(method_name(method)) + " cuts cubes, not tetrahedra; use the volume the mesh bounds");
    const std::span<const tables::Slot> slots = tables::kMethodSlots[std::size_t(method)];
    const Lattice lattice(volume, iso);
    const Walk walk(lattice);
    const TetVolume cut(lattice, slots);
    Tets tets;
    double total = 0.0;
    for (int k = 0; k < walk.nz(); ++k) {
        double slab = 0.0;  // per z-slab partial sums keep the rounding small
        for (int j = 0; j < walk.ny(); ++j)
            for (int i = 0; i < walk.nx(); ++i) {
                tets.clear();
                tets_of(walk, i, j, k, tets);
                for (const tables::Tet* tet : tets) slab += cut.six_volume(i, j, k, *tet);
            }
        total += slab;
    }
    return total / 6.0;
}

}  // namespace vkiso::reference
