// The Centered Cubic Lattice: the grid's samples and the cells' centres,
// cut into tetrahedra around each face between two cells.
#include "generator.hpp"

namespace vkiso::generator {

namespace {

constexpr int kTetsPerFace = 4;

// Grid edges; the cell centre to its 8 corners; the centre to the next
// centre in +x, +y, +z; and on the grid's outer faces, the face centre to the
// face's 4 corners and to the one cell centre beside it (either side; only
// one exists at a time). 3 + 8 + 3 + 3*6 = 32 slots, one 32-bit mask.
std::vector<Slot> ccl_slots() {
    auto s = grid_edge_slots();
    const P centre{1, 1, 1};
    for (int c = 0; c < 8; ++c) s.push_back(slot(centre, corner(c)));
    for (int a = 0; a < 3; ++a) s.push_back(slot(centre, add(centre, axis(a, 2))));
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const P face = add(axis(u), axis(v));
        for (P c : {P{0, 0, 0}, axis(u, 2), add(axis(u, 2), axis(v, 2)), axis(v, 2)})
            s.push_back(slot(face, c));
        s.push_back(slot(face, add(face, axis(a))));
        s.push_back(slot(face, sub(face, axis(a))));
    }
    return s;
}

// The face of grid point p normal to axis a (spanning +u and +v) lies
// between the centre below it (cell p - e_a) and the centre above it (cell p).
// Each of the face's 4 edges with the two centres makes a tetrahedron. On the
// grid's outer faces the missing centre is replaced by the face centre, so the
// tetrahedra still fill the whole grid box. Variants: 0 interior, 1 low
// boundary (no centre below), 2 high boundary (no centre above).
std::vector<Tet> ccl_tets(const std::vector<Slot>& slots) {
    std::vector<Tet> tets;
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const P face = add(axis(u), axis(v));
        const P below = sub(face, axis(a)), above = add(face, axis(a));
        const P ring[4] = {{0, 0, 0}, axis(u, 2), add(axis(u, 2), axis(v, 2)), axis(v, 2)};
        for (int variant = 0; variant < 3; ++variant) {
            const P lo = variant == 1 ? face : below;
            const P hi = variant == 2 ? face : above;
            for (int e = 0; e < 4; ++e) tets.push_back(oriented({lo, hi, ring[e], ring[(e + 1) % 4]}));
        }
    }
    link_edges(tets, slots, 0);
    return tets;
}

Scheme ccl_scheme() {
    Scheme s{"Ccl", Kind::tetrahedra, ccl_slots(), {}, 3 * kTetsPerFace, kTetsPerFace, {}, {}};  // a point owns 3 faces, a run each
    s.tets = ccl_tets(s.slots);
    check(s.slots.size() <= 32, "CCL needs more than 32 slots");
    check(s.tets.size() == 3 * 3 * kTetsPerFace, "CCL has 3 axes x 3 variants x 4 tetrahedra");
    s.constants = {{"kCclTetsPerFace", "kCclTets: [axis][variant: interior, low, high][4]", kTetsPerFace}};
    return s;
}

[[maybe_unused]] const bool registered = register_scheme("ccl", ccl_scheme);

}  // namespace

}  // namespace vkiso::generator
