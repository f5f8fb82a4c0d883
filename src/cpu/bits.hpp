// PASS 0 (bits): the inside bit (value >= iso) of every lattice point a
// method reads, packed 64 to a word along x. Each row of bits has one zero
// word of padding at either end, so a neighbour's bit (x - 1 or x + 1) is one
// shift away: word pos >> 6, bit pos & 63, with pos = x + 64.
#pragma once

#include "lattice.hpp"
#include "memory.hpp"
#include <core/threads.hpp>

#include <cstdint>
#include <vector>

namespace vkiso::cpu {

// Per row of bits: whether any valid bit is 1 (kAnyIn) and whether any is 0
// (kAnyOut); a row with only one of them is uniform. kUnwritten: a uniform
// sample row whose words were not written (a resident extraction decides
// such rows from their range alone); its bits are a shared row's.
// kAnyNear: a sample row with a near bit (CCL's; a resident extraction's
// rows count as near throughout: its centres are decided by ranges).
inline constexpr std::uint8_t kAnyIn = 1, kAnyOut = 2, kSides = kAnyIn | kAnyOut, kUnwritten = 4, kAnyNear = 8;

struct BitRows {
    HugeVector<std::uint64_t> bits;
    std::vector<std::uint8_t> flags;
};

struct Bits {
    int nx = 0, ny = 0, nz = 0;
    int words = 0;  // per row, padding included

    BitRows sample;                        // ny * nz rows: samples (j, k)
    BitRows centre;                        // CCL: (ny - 1) * (nz - 1) rows of cell centres
    BitRows xface;                         // CCL: per cell row, the face centres at x = 0 and x = nx - 1
    BitRows yface;                         // CCL: 2 * (nz - 1) rows: faces y = 0, y = ny - 1, per cell k
    BitRows zface;                         // CCL: 2 * (ny - 1) rows: faces z = 0, z = nz - 1, per cell j
    HugeVector<std::uint64_t> near;        // CCL: per sample, |value - iso| small enough to doubt a centre
    std::vector<std::uint64_t> sample_valid, cell_valid, xface_valid;  // one row each: which x exist
    float lo = 0, hi = 0;  // the lowest and highest raw sample (where every sample passed)

    std::vector<std::uint64_t> zero_row, all_row;  // shared rows: no bit, and every bit (padding too)

    // Sample row r's inside bits and, for CCL, its near bits (an unwritten
    // row's samples all count as near: its centres are decided otherwise).
    const std::uint64_t* sample_row(std::size_t r) const {
        const std::uint8_t f = sample.flags[r];
        if (f & kUnwritten) return f & kAnyIn ? sample_valid.data() : zero_row.data();
        return &sample.bits[r * std::size_t(words)];
    }
    const std::uint64_t* near_row(std::size_t r) const {
        return sample.flags[r] & kUnwritten ? all_row.data() : &near[r * std::size_t(words)];
    }

    static int pos(int x) { return x + 64; }
    static bool bit(const std::uint64_t* row, int x) { return row[pos(x) >> 6] >> (pos(x) & 63) & 1u; }
};

// Fills the bits for `volume` (flushed samples against the flushed iso).
// `centres`: also the CCL centre and face bits, exact (mirrors
// Lattice::value), each computed only where its corners leave it in doubt.
// Also VolumeView::validate's per-sample check: returns false, with the bits
// unfinished, where a sample is not finite or beyond kMaxSample; otherwise
// lo and hi hold the samples' range, for validate's gradient bound.
bool compute_bits(const Lattice& lattice, bool centres, Pool& pool, Bits& out);

// The range of the raw samples behind each word of bits: for row r and data
// word w (1 .. words - 2), the lowest and highest of samples x = 64 (w - 1)
// .. 64 (w - 1) + 64 (the next word's first too, so a cell centre's corners
// along x lie in one word's range), clipped to the row. Iso-independent:
// made once per resident volume.
// Also, per tile of kTile x kTile rows (j, k), the range of its rows and of
// the rows one below and two above it in y and z: every sample and centre
// that a near point of one of its rows names lies in them.
struct WordRanges {
    static constexpr int kTile = 8;
    int words = 0;                  // data words per row (Bits::words - 2)
    int ny = 0, tiles_y = 0, tiles_z = 0;
    HugeVector<float> lo_hi;        // 2 per (row, word): [2 (r * words + w - 1)] = lo, then hi
    HugeVector<float> row_lo_hi;    // 2 per row: the range of the whole row
    std::vector<float> tile_lo_hi;  // 2 per tile ty + tiles_y tz
    float lo = 0, hi = 0;           // the lowest and highest sample
    const float* at(std::size_t row, int w) const { return &lo_hi[2 * (row * std::size_t(words) + std::size_t(w - 1))]; }
};

// Reads every sample once, for the ranges and VolumeView::validate's
// per-sample check (as compute_bits: false, the ranges unfinished, where a
// sample fails it; else lo and hi hold the samples' range).
bool compute_word_ranges(const Lattice& lattice, Pool& pool, WordRanges& out);

// The rows a resident extraction visits at one iso, so that its work
// follows the surface, not the grid: a tile whose range lies on one side
// of the iso (for CCL, beyond the centres' margin) has no entry in any of
// its rows, so only the rows of the other tiles ("live") are classified,
// and only the bits of the tiles beside them (the rows their near points
// name) are written.
struct RowSet {
    std::vector<std::uint8_t> tile;        // per tile: 2 live, 1 beside a live one, 0 neither
    std::vector<std::uint32_t> bit_tiles;  // the tiles marked 1 or 2
    std::vector<std::uint32_t> rows;       // the rows (j + ny k) of the live tiles, ascending
};
void select_rows(const WordRanges& ranges, const Lattice& lattice, bool centres, RowSet& out);

// compute_bits for a volume whose samples validate already checked, from
// its ranges, for the rows of `rows`' bit tiles only: a word whose range lies on one side of the iso is filled
// without reading a sample, and so is a CCL centre word whose corners'
// range lies beyond the iso's margin; the rest is computed exactly, so the
// bits that a live row reads equal compute_bits's.
void compute_bits_resident(const Lattice& lattice, const WordRanges& ranges, const RowSet& rows, bool centres, Pool& pool,
                           Bits& out);

}  // namespace vkiso::cpu
