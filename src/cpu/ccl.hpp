// CCL's tetrahedra at a grid point: 4 for each of the three faces whose
// lowest corner it is, the variant by whether the face is on the grid's
// outer box. Mirrors reference/ccl.cpp.
#pragma once

#include "owned_tets.hpp"

namespace vkiso::cpu {

template <>
struct OwnedTets<Method::ccl> {
    template <class Fn>
    [[gnu::always_inline]] static void each(const PointGrid& g, int i, int j, int k, Fn&& fn) {
        const int p[3] = {i, j, k};
        for_constants<0, 3>([&](auto a) {
            constexpr int u = (a + 1) % 3, v = (a + 2) % 3, per = tables::kCclTetsPerFace;
            if (p[u] >= g.n[u] - 1 || p[v] >= g.n[v] - 1) return;                 // no face here
            if (p[a] == 0) for_constants<(a * 3 + 1) * per, per>(fn);              // low outer face
            else if (p[a] == g.n[a] - 1) for_constants<(a * 3 + 2) * per, per>(fn);  // high outer face
            else for_constants<(a * 3) * per, per>(fn);
        });
    }
};

}  // namespace vkiso::cpu
