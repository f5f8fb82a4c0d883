// Marching Tetrahedra, five per cell: a central tetrahedron on the four
// corners of the cell's parity and one cut off at each other corner, the
// split alternating with the parity of i+j+k so that face diagonals match.
#include "generator.hpp"

namespace vkiso::generator {

namespace {

constexpr int kTetsPerCell = 5;

// The face diagonals that join grid points of even parity (the central
// tetrahedron's edges in every cell, whichever its parity), owned by their
// smaller endpoint, which is then even too.
std::vector<Slot> mt5_slots() {
    auto s = grid_edge_slots();
    for (P d : {P{2, 2, 0}, P{-2, 2, 0}, P{2, 0, 2}, P{-2, 0, 2}, P{0, 2, 2}, P{0, -2, 2}})
        s.push_back(slot({0, 0, 0}, d, true));
    return s;
}

// Group 0 is for cells with i+j+k even, group 1 for odd ones, so that in
// both the central tetrahedron sits on globally even grid points.
std::vector<Tet> mt5_tets(const std::vector<Slot>& slots) {
    std::vector<Tet> all;
    for (int parity = 0; parity < 2; ++parity) {
        std::vector<Tet> group;
        std::vector<P> central;
        for (int c = 0; c < 8; ++c)
            if ((__builtin_popcount(c) & 1) == parity) central.push_back(corner(c));
        group.push_back(oriented({central[0], central[1], central[2], central[3]}));
        for (int c = 0; c < 8; ++c)
            if ((__builtin_popcount(c) & 1) != parity)
                group.push_back(oriented({corner(c), corner(c ^ 1), corner(c ^ 2), corner(c ^ 4)}));
        link_edges(group, slots, parity);
        all.insert(all.end(), group.begin(), group.end());
    }
    return all;
}

Scheme mt5_scheme() {
    Scheme s{"Mt5", Kind::tetrahedra, mt5_slots(), {}, kTetsPerCell, kTetsPerCell, {}, {}};  // one split a cell
    s.tets = mt5_tets(s.slots);
    check(s.tets.size() == 2 * kTetsPerCell, "MT5 has two splits of 5 tetrahedra");
    s.constants = {{"kMt5TetsPerCell", "kMt5Tets: [cell parity][5]", kTetsPerCell}};
    return s;
}

[[maybe_unused]] const bool registered = register_scheme("mt5", mt5_scheme);

}  // namespace

}  // namespace vkiso::generator
