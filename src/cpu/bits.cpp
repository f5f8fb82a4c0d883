#include "bits.hpp"

#include "memory.hpp"
#include "threads.hpp"

#include <core/samples.hpp>

#include <atomic>
#include <bit>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vkiso::cpu {

namespace {

// A CCL centre is the flushed mean of flushed partial sums of its corners, so
// it can round to the other side of the iso when its corners are close to it.
// A corner is "near" when |x - iso| <= 2^-16 max(|x|, |iso|) + 2^-118. When
// all 8 corners are inside and none is near, the exact mean is above the iso
// by more than 2^-19 A + 2^-118 (A: the largest |corner|), while the float
// mean errs by at most 7 * 2^-24 A + 2^-125 (7 roundings of sums of at most
// 8 A, one of the mean, 8 flushes): it is inside too; likewise outside.
// Every other centre is computed exactly.
constexpr float kNearRelative = 0x1p-16f, kNearAbsolute = 0x1p-118f;

bool near_iso(float x, float iso) {
    return std::fabs(x - iso) <= std::fmax(std::fabs(x), std::fabs(iso)) * kNearRelative + kNearAbsolute;
}

void set_valid(std::vector<std::uint64_t>& row, int words, int from, int to) {  // bits [from, to)
    row.assign(std::size_t(words), 0);
    for (int x = from; x < to; ++x) row[std::size_t(Bits::pos(x) >> 6)] |= std::uint64_t(1) << (Bits::pos(x) & 63);
}

std::uint8_t row_flags(const std::uint64_t* bits, const std::uint64_t* valid, int words) {
    std::uint64_t any_in = 0, any_out = 0;
    for (int w = 1; w + 1 < words; ++w) {
        any_in |= bits[w] & valid[w];
        any_out |= ~bits[w] & valid[w];
    }
    return std::uint8_t((any_in ? kAnyIn : 0) | (any_out ? kAnyOut : 0));
}

// The inside (and, for CCL, near) bits of one row of nx samples, and the
// samples' lowest and highest raw values folded into lo and hi; false where
// one of them fails Volume::validate's per-sample check (|x| <= kMaxSample,
// which no NaN or infinity passes).
bool sample_row(const float* s, int nx, float iso, std::uint64_t* in, std::uint64_t* near, float& lo, float& hi) {
    int i = 0;
    bool ok = true;
#if defined(__SSE2__)
    const __m128 iso4 = _mm_set1_ps(iso);
    const __m128i exponent = _mm_set1_epi32(0x7f800000), sign = _mm_set1_epi32(int(0x80000000u));
    const __m128 zero_inside = _mm_castsi128_ps(_mm_set1_epi32(0.0f >= iso ? -1 : 0));
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 abs_iso = _mm_and_ps(iso4, abs_mask);
    const __m128 relative = _mm_set1_ps(kNearRelative), absolute = _mm_set1_ps(kNearAbsolute);
    const __m128 max_sample = _mm_set1_ps(kMaxSample);
    __m128 bad = _mm_setzero_ps(), lo4 = _mm_set1_ps(lo), hi4 = _mm_set1_ps(hi);
    for (; i + 4 <= nx; i += 4) {
        const __m128 x = _mm_loadu_ps(s + i);
        const __m128i xb = _mm_castps_si128(x);
        const __m128i e = _mm_and_si128(xb, exponent);
        bad = _mm_or_ps(bad, _mm_cmpnle_ps(_mm_and_ps(x, abs_mask), max_sample));  // NaN compares "not <="
        lo4 = _mm_min_ps(lo4, x);
        hi4 = _mm_max_ps(hi4, x);
        const __m128i tiny = _mm_cmpeq_epi32(e, _mm_setzero_si128());
        const __m128 tiny_ps = _mm_castsi128_ps(tiny);
        // flush_denormal(x) >= iso: a flushed x is a zero, inside when 0 >= iso.
        const __m128 inside = _mm_or_ps(_mm_and_ps(tiny_ps, zero_inside), _mm_andnot_ps(tiny_ps, _mm_cmpge_ps(x, iso4)));
        const int p = Bits::pos(i);
        in[p >> 6] |= std::uint64_t(unsigned(_mm_movemask_ps(inside))) << (p & 63);
        if (near) {
            const __m128 xf = _mm_castsi128_ps(_mm_and_si128(xb, _mm_or_si128(_mm_andnot_si128(tiny, _mm_set1_epi32(-1)), sign)));
            const __m128 d = _mm_and_ps(_mm_sub_ps(xf, iso4), abs_mask);
            const __m128 m = _mm_add_ps(_mm_mul_ps(_mm_max_ps(_mm_and_ps(xf, abs_mask), abs_iso), relative), absolute);
            near[p >> 6] |= std::uint64_t(unsigned(_mm_movemask_ps(_mm_cmple_ps(d, m)))) << (p & 63);
        }
    }
    ok = _mm_movemask_ps(bad) == 0;
    alignas(16) float l[4], h[4];
    _mm_store_ps(l, lo4);
    _mm_store_ps(h, hi4);
    for (int q = 0; q < 4; ++q) {
        lo = l[q] < lo ? l[q] : lo;
        hi = h[q] > hi ? h[q] : hi;
    }
#endif
    for (; i < nx; ++i) {
        ok = ok && std::fabs(s[i]) <= kMaxSample;
        lo = s[i] < lo ? s[i] : lo;
        hi = s[i] > hi ? s[i] : hi;
        const float x = flush_denormal(s[i]);
        const int p = Bits::pos(i);
        if (x >= iso) in[p >> 6] |= std::uint64_t(1) << (p & 63);
        if (near && near_iso(x, iso)) near[p >> 6] |= std::uint64_t(1) << (p & 63);
    }
    return ok;
}

std::size_t chunk_of(std::size_t rows) { return rows / 512 + 1; }

}  // namespace

bool compute_bits(const Lattice& lattice, bool centres, unsigned threads, Bits& out) {
    const int nx = lattice.n(0), ny = lattice.n(1), nz = lattice.n(2);
    const int words = (Bits::pos(nx - 1) >> 6) + 2;
    out.nx = nx;
    out.ny = ny;
    out.nz = nz;
    out.words = words;
    set_valid(out.sample_valid, words, 0, nx);
    set_valid(out.cell_valid, words, 0, nx - 1);
    set_valid(out.xface_valid, words, 0, 1);
    out.xface_valid[std::size_t(Bits::pos(nx - 1) >> 6)] |= std::uint64_t(1) << (Bits::pos(nx - 1) & 63);

    const std::size_t rows = std::size_t(ny) * nz, W = std::size_t(words);
    assign_huge(out.sample.bits, rows * W, std::uint64_t(0));
    out.sample.flags.assign(rows, 0);
    std::vector<std::uint64_t> near;
    if (centres) assign_huge(near, rows * W, std::uint64_t(0));
    std::atomic<bool> finite{true};
    const float iso = lattice.iso();
    std::vector<float> worker_lo(threads, INFINITY), worker_hi(threads, -INFINITY);
    // A float volume's rows are read in place; any other type's are
    // converted one row at a time (exactly: core/samples.hpp) into a row of
    // floats per worker, so no float copy of the volume is ever made.
    const bool in_place = lattice.type() == SampleType::f32;
    const VolumeView view{std::size_t(nx), std::size_t(ny), std::size_t(nz), {}, {}, lattice.type(), lattice.data()};
    parallel_for(rows, chunk_of(rows), threads, [&](std::size_t begin, std::size_t end, unsigned worker) {
        float lo = worker_lo[worker], hi = worker_hi[worker];
        bool ok = true;
        std::vector<float> row(in_place ? 0 : std::size_t(nx));
        for (std::size_t r = begin; r < end; ++r) {
            const int j = int(r % std::size_t(ny)), k = int(r / std::size_t(ny));
            const float* s = row.data();
            if (in_place) s = static_cast<const float*>(lattice.data()) + lattice.offset(0, j, k);
            else copy_as_float(view, lattice.offset(0, j, k), std::size_t(nx), row.data());
            std::uint64_t* in = &out.sample.bits[r * W];
            ok = sample_row(s, nx, iso, in, centres ? &near[r * W] : nullptr, lo, hi) && ok;
            out.sample.flags[r] = row_flags(in, out.sample_valid.data(), words);
        }
        if (!ok) finite.store(false, std::memory_order_relaxed);
        worker_lo[worker] = lo;
        worker_hi[worker] = hi;
    });
    out.lo = INFINITY;
    out.hi = -INFINITY;
    for (unsigned t = 0; t < threads; ++t) {
        out.lo = worker_lo[t] < out.lo ? worker_lo[t] : out.lo;
        out.hi = worker_hi[t] > out.hi ? worker_hi[t] : out.hi;
    }
    if (!finite.load() || !centres) return finite.load();

    // Cell centres: decided by their corners where none is near the iso.
    const std::size_t cells = std::size_t(ny - 1) * (nz - 1);
    assign_huge(out.centre.bits, cells * W, std::uint64_t(0));
    out.centre.flags.assign(cells, 0);
    parallel_for(cells, chunk_of(cells), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c) {
            const int j = int(c % std::size_t(ny - 1)), k = int(c / std::size_t(ny - 1));
            const std::size_t r[4] = {std::size_t(j + ny * k), std::size_t(j + 1 + ny * k), std::size_t(j + ny * (k + 1)),
                                      std::size_t(j + 1 + ny * (k + 1))};
            std::uint64_t* bits = &out.centre.bits[c * W];
            for (std::size_t w = 1; w + 1 < W; ++w) {
                std::uint64_t above = ~std::uint64_t(0), below = ~std::uint64_t(0);
                for (std::size_t q : r) {
                    const std::uint64_t* in = &out.sample.bits[q * W];
                    const std::uint64_t* nr = &near[q * W];
                    const std::uint64_t a0 = in[w] & ~nr[w], a1 = in[w + 1] & ~nr[w + 1];
                    const std::uint64_t b0 = ~in[w] & ~nr[w], b1 = ~in[w + 1] & ~nr[w + 1];
                    above &= a0 & (a0 >> 1 | a1 << 63);
                    below &= b0 & (b0 >> 1 | b1 << 63);
                }
                const std::uint64_t valid = out.cell_valid[w];
                std::uint64_t word = above & valid;
                for (std::uint64_t doubt = ~(above | below) & valid; doubt; doubt &= doubt - 1) {
                    const int b = std::countr_zero(doubt);
                    const int i = int(64 * (w - 1)) + b;
                    if (lattice.value(2 * i + 1, 2 * j + 1, 2 * k + 1) >= iso) word |= std::uint64_t(1) << b;
                }
                bits[w] = word;
            }
            out.centre.flags[c] = row_flags(bits, out.cell_valid.data(), words);
        }
    });

    // Face centres on the grid's outer faces: few, all computed exactly.
    auto face_row = [&](BitRows& rows_out, std::size_t row, const std::uint64_t* valid, auto value_at) {
        std::uint64_t* bits = &rows_out.bits[row * W];
        for (int w = 1; w + 1 < words; ++w)  // only the x that exist
            for (std::uint64_t left = valid[w]; left; left &= left - 1) {
                const int b = std::countr_zero(left);
                if (value_at(64 * (w - 1) + b) >= iso) bits[w] |= std::uint64_t(1) << b;
            }
        rows_out.flags[row] = row_flags(bits, valid, words);
    };
    const int top_x = 2 * (nx - 1), top_y = 2 * (ny - 1), top_z = 2 * (nz - 1);
    assign_huge(out.xface.bits, cells * W, std::uint64_t(0));
    out.xface.flags.assign(cells, 0);
    parallel_for(cells, chunk_of(cells), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c) {
            const int j = int(c % std::size_t(ny - 1)), k = int(c / std::size_t(ny - 1));
            face_row(out.xface, c, out.xface_valid.data(), [&](int x) { return lattice.value(x == 0 ? 0 : top_x, 2 * j + 1, 2 * k + 1); });
        }
    });
    out.yface.bits.assign(std::size_t(2 * (nz - 1)) * W, 0);
    out.yface.flags.assign(std::size_t(2 * (nz - 1)), 0);
    out.zface.bits.assign(std::size_t(2 * (ny - 1)) * W, 0);
    out.zface.flags.assign(std::size_t(2 * (ny - 1)), 0);
    const std::size_t face_rows = std::size_t(2 * (nz - 1) + 2 * (ny - 1));
    parallel_for(face_rows, 8, threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t f = begin; f < end; ++f) {
            if (f < std::size_t(2 * (nz - 1))) {
                const int side = int(f) / (nz - 1), k = int(f) % (nz - 1);
                face_row(out.yface, f, out.cell_valid.data(), [&](int x) { return lattice.value(2 * x + 1, side ? top_y : 0, 2 * k + 1); });
            } else {
                const std::size_t g = f - std::size_t(2 * (nz - 1));
                const int side = int(g) / (ny - 1), j = int(g) % (ny - 1);
                face_row(out.zface, g, out.cell_valid.data(), [&](int x) { return lattice.value(2 * x + 1, 2 * j + 1, side ? top_z : 0); });
            }
        }
    });
    return true;
}

}  // namespace vkiso::cpu
