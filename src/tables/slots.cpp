// Slots: the lattice edges a method can cut, each owned by one grid point,
// and which slot of which neighbour holds a given lattice edge.
#include "generator.hpp"

namespace vkiso::generator {

Slot slot(P a, P b, bool even_only) {
    if (lattice_less(b, a)) std::swap(a, b);
    return {a, b, even_only};
}

std::vector<Slot> grid_edge_slots() {
    return {slot({0, 0, 0}, {2, 0, 0}), slot({0, 0, 0}, {0, 2, 0}), slot({0, 0, 0}, {0, 0, 2})};
}

EdgeRef find_edge(const std::vector<Slot>& slots, P a, P b, int parity) {
    if (lattice_less(b, a)) std::swap(a, b);
    std::vector<EdgeRef> found;
    for (int oz = -1; oz <= 1; ++oz)
        for (int oy = -1; oy <= 1; ++oy)
            for (int ox = -1; ox <= 1; ++ox) {
                const P o{ox, oy, oz};
                const bool even = ((parity + ox + oy + oz) & 1) == 0;
                for (int s = 0; s < int(slots.size()); ++s) {
                    if (slots[s].even_only && !even) continue;
                    if (add(scale(o, 2), slots[s].a) == a && add(scale(o, 2), slots[s].b) == b)
                        found.push_back({o, s});
                }
            }
    check(found.size() == 1, "a lattice edge is not owned by exactly one slot");
    return found[0];
}

}  // namespace vkiso::generator
