// What the fast path needs of a method that cuts tetrahedra
// (tables::CellKind::tetrahedra): which of its tetrahedra grid point (i, j, k)
// owns, in the reference's order (reference/<method>.cpp's <method>_tets).
// Each such method specializes OwnedTets in src/cpu/<method>.hpp, which
// the generated vkiso/cpu_methods.hpp includes for every one of them.
#pragma once

#include <vkiso/tables.hpp>
#include <vkiso/vkiso.hpp>

#include <type_traits>
#include <utility>

namespace vkiso::cpu {

// fn(std::integral_constant<int, First + t>{}) for t = 0 .. Count - 1, in
// order: table indices become constants, so each bit position and table row
// is folded at compile time instead of loaded per point.
template <int First, int Count, class Fn>
[[gnu::always_inline]] inline void for_constants(Fn&& fn) {
    [&]<int... T>(std::integer_sequence<int, T...>) __attribute__((always_inline)) {
        (fn(std::integral_constant<int, First + T>{}), ...);
    }(std::make_integer_sequence<int, Count>{});
}

// The grid as the ownership rules see it.
struct PointGrid {
    int n[3];    // grid points on x, y, z
    int parity;  // the parity of plane 0 in the whole grid (VolumeView::first_plane)
    bool has_cell(int i, int j, int k) const { return i < n[0] - 1 && j < n[1] - 1 && k < n[2] - 1; }
};

// OwnedTets<M>::each(grid, i, j, k, fn): fn(t) for each tetrahedron t of
// tables::kMethodTets[M] that point (i, j, k) owns, t a constant, in order.
template <Method M>
struct OwnedTets;

}  // namespace vkiso::cpu
