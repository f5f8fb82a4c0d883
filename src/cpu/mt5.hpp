// MT5's tetrahedra at a grid point: its cell's split of 5, the split by the
// parity of i+j+k in the whole grid. Mirrors reference/mt5.cpp.
#pragma once

#include "owned_tets.hpp"

namespace vkiso::cpu {

template <>
struct OwnedTets<Method::mt5> {
    template <class Fn>
    [[gnu::always_inline]] static void each(const PointGrid& g, int i, int j, int k, Fn&& fn) {
        if (!g.has_cell(i, j, k)) return;
        if ((i + j + k + g.parity) & 1) for_constants<tables::kMt5TetsPerCell, tables::kMt5TetsPerCell>(fn);
        else for_constants<0, tables::kMt5TetsPerCell>(fn);
    }
};

}  // namespace vkiso::cpu
