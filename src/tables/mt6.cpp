// Marching Tetrahedra, six per cell, all alike: around the body diagonal
// from corner 0 to corner 7, one per order in which the path 0 -> 7 takes
// the three axes.
#include "generator.hpp"

#include <algorithm>

namespace vkiso::generator {

namespace {

// The face diagonals parallel to (1,1,0), (1,0,1), (0,1,1) and the body
// diagonal (1,1,1), the same in every cell.
std::vector<Slot> mt6_slots() {
    auto s = grid_edge_slots();
    for (P d : {P{2, 2, 0}, P{2, 0, 2}, P{0, 2, 2}, P{2, 2, 2}}) s.push_back(slot({0, 0, 0}, d));
    return s;
}

std::vector<Tet> mt6_tets(const std::vector<Slot>& slots) {
    std::vector<Tet> tets;
    std::array<int, 3> order{0, 1, 2};
    do {
        const int e1 = 1 << order[0], e2 = 1 << order[1];
        tets.push_back(oriented({corner(0), corner(e1), corner(e1 | e2), corner(7)}));
    } while (std::next_permutation(order.begin(), order.end()));
    link_edges(tets, slots, 0);
    return tets;
}

Scheme mt6_scheme() {
    Scheme s{"Mt6", Kind::tetrahedra, mt6_slots(), {}, 0, 0, {}, {}};
    s.tets = mt6_tets(s.slots);
    s.tets_per_point = s.tets_per_run = int(s.tets.size());
    return s;
}

[[maybe_unused]] const bool registered = register_scheme("mt6", mt6_scheme);

}  // namespace

}  // namespace vkiso::generator
