// MT6's tetrahedra at a grid point: its cell's 6, the same in every cell.
// Mirrors reference/mt6.cpp.
#pragma once

#include "owned_tets.hpp"

namespace vkiso::cpu {

template <>
struct OwnedTets<Method::mt6> {
    template <class Fn>
    [[gnu::always_inline]] static void each(const PointGrid& g, int i, int j, int k, Fn&& fn) {
        if (g.has_cell(i, j, k)) for_constants<0, int(tables::kMt6Tets.size())>(fn);
    }
};

}  // namespace vkiso::cpu
