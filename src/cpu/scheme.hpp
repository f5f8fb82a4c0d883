// What the fast path needs to know about a method, worked out at compile time
// from the generated tables: the lattice points near a grid point p (those
// its slots and tetrahedra, or its cube's corners, name: the generator's
// list, the one the shaders' near points use too), each with where its
// inside bit is kept, and every slot, tetrahedron and corner as indices into
// that list.
#pragma once

#include <vkiso/tables.hpp>
#include <vkiso/vkiso.hpp>

#include <array>
#include <cstdint>
#include <span>

namespace vkiso::cpu {

// Where a lattice point's inside bit lives. A point 2p + d is a sample (d all
// even), a cell centre (all odd) or, for CCL on the grid's outer faces, the
// centre of a face whose normal is the one even axis.
enum class Kind : std::uint8_t { sample, centre, xface, yface, zface };

struct Near {
    tables::Offset d;  // doubled offset from 2p
    Kind kind;
    // Offsets of the row and x index that hold the bit: a grid index on an
    // even axis (d / 2), a cell index on an odd one ((d - 1) / 2).
    int sx, sy, sz;
};

constexpr int floor_half(int d) { return (d - (d & 1)) / 2; }

constexpr Near make_near(tables::Offset d) {
    const bool ox = d.x & 1, oy = d.y & 1, oz = d.z & 1;
    const int n_odd = int(ox) + int(oy) + int(oz);
    Kind kind = Kind::sample;
    if (n_odd == 3) kind = Kind::centre;
    else if (n_odd == 2) kind = !ox ? Kind::xface : !oy ? Kind::yface : Kind::zface;
    else if (n_odd == 1) throw "an edge midpoint is no lattice point";
    return {d, kind, floor_half(d.x), floor_half(d.y), floor_half(d.z)};
}

// Lattice-id order (z, then y, then x), as the generator sorts them.
constexpr bool lattice_less(tables::Offset a, tables::Offset b) {
    if (a.z != b.z) return a.z < b.z;
    if (a.y != b.y) return a.y < b.y;
    return a.x < b.x;
}
constexpr bool same(tables::Offset a, tables::Offset b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

inline constexpr int kMaxNear = 32;

struct NearSet {
    std::array<Near, kMaxNear> point{};
    int count = 0;

    constexpr int index(tables::Offset d) const {
        for (int n = 0; n < count; ++n)
            if (same(point[n].d, d)) return n;
        throw "not a near point";
    }
};

// The generator's list of a method's near points (tables::kMethodNearPoints),
// with where each one's bit lives.
constexpr NearSet near_set(std::span<const tables::Offset> points) {
    NearSet set;
    if (points.size() > std::size_t(kMaxNear)) throw "more than 32 near points";
    for (const tables::Offset& d : points) {
        if (set.count > 0 && !lattice_less(set.point[set.count - 1].d, d)) throw "near points out of lattice-id order";
        const Near p = make_near(d);
        if (p.sx < -1 || p.sx > 1 || p.sy < -1 || p.sy > 1 || p.sz < -1 || p.sz > 1) throw "a near point too far";
        set.point[set.count++] = p;
    }
    return set;
}

// A method's slots and tetrahedra (none for a cube method), from the generated tables.
template <Method M>
struct Rules {
    static constexpr std::span<const tables::Slot> slots = tables::kMethodSlots[std::size_t(M)];
    static constexpr std::span<const tables::Tet> tets = tables::kMethodTets[std::size_t(M)];
};

// A method's tables as near-point indices.
template <Method M>
struct Scheme {
    // How the method triangulates what a point owns (tables::CellKind).
    static constexpr bool kCube = tables::kMethodKind[std::size_t(M)] == tables::CellKind::cube;
    static constexpr tables::CubeCases kCubeCases = tables::kMethodCubeCases[std::size_t(M)];  // kCube only
    static constexpr int kSlots = int(Rules<M>::slots.size());
    static constexpr int kTets = int(Rules<M>::tets.size());
    static constexpr NearSet kNear = near_set(tables::kMethodNearPoints[std::size_t(M)]);
    static constexpr int kNearCount = kNear.count;
    // Some near points lie between samples (cell or face centres).
    static constexpr bool kHalfPoints = [] {
        for (int n = 0; n < kNear.count; ++n)
            if (kNear.point[n].kind != Kind::sample) return true;
        return false;
    }();

    static constexpr std::array<int, kSlots> slot_points(bool b_end) {
        std::array<int, kSlots> out{};
        for (int s = 0; s < kSlots; ++s) out[s] = kNear.index(b_end ? Rules<M>::slots[s].b : Rules<M>::slots[s].a);
        return out;
    }
    static constexpr std::array<int, kSlots> kSlotA = slot_points(false);
    static constexpr std::array<int, kSlots> kSlotB = slot_points(true);
    static constexpr std::uint32_t even_only_mask() {
        std::uint32_t m = 0;
        for (int s = 0; s < kSlots; ++s)
            if (Rules<M>::slots[s].even_only) m |= 1u << s;
        return m;
    }
    static constexpr std::uint32_t kEvenOnly = even_only_mask();

    static constexpr std::array<std::array<int, 4>, (kTets ? kTets : 1)> tet_points() {
        std::array<std::array<int, 4>, (kTets ? kTets : 1)> out{};
        for (int t = 0; t < kTets; ++t)
            for (int v = 0; v < 4; ++v) out[t][v] = kNear.index(Rules<M>::tets[t].v[v]);
        return out;
    }
    static constexpr auto kTetPoint = tet_points();

    static constexpr std::array<int, 8> corner_points() {
        std::array<int, 8> out{};
        if constexpr (kCube)
            for (int c = 0; c < 8; ++c) out[c] = kNear.index({2 * (c & 1), 2 * (c >> 1 & 1), 2 * (c >> 2 & 1)});
        return out;
    }
    static constexpr std::array<int, 8> kCornerPoint = corner_points();
};

}  // namespace vkiso::cpu
