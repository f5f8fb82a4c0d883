#include "bits.hpp"

#include "memory.hpp"
#include "threads.hpp"

#include <core/samples.hpp>

#include <atomic>
#include <bit>
#include <cfloat>
#include <cmath>
#include <utility>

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

// The t with flush_denormal(x) >= iso <=> x >= t for every finite x (iso
// flushed): iso itself, except at a zero iso, where the negative denormals
// flush to -0 and so are inside: there t is the denormal nearest -FLT_MIN.
float inside_threshold(float iso) { return iso == 0.0f ? -std::nextafter(FLT_MIN, 0.0f) : iso; }

// The bits of valid x in data word w of a row of nx.
std::uint64_t word_valid(int nx, int w) {
    const int count = std::min(64, nx - 64 * (w - 1));
    return count >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << count) - 1;
}

// Data word w's inside (and, for CCL, near) bits from its count <= 64
// samples s, the samples' lowest and highest raw values folded into lo and
// hi, and whether one is NaN into `nan`.
template <bool kNear>
[[gnu::always_inline]] inline std::uint64_t sample_word(const float* s, int count, float iso, float t, std::uint64_t& near,
                                                        float& lo, float& hi, bool& nan) {
    std::uint64_t word = 0, nr = 0;
    int i = 0;
#if defined(__SSE2__)
    const __m128 t4 = _mm_set1_ps(t);
    __m128 lo4 = _mm_set1_ps(lo), hi4 = _mm_set1_ps(hi), unordered = _mm_setzero_ps();
    [[maybe_unused]] const __m128 iso4 = _mm_set1_ps(iso), abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    [[maybe_unused]] const __m128 abs_iso = _mm_and_ps(iso4, abs_mask);
    [[maybe_unused]] const __m128 relative = _mm_set1_ps(kNearRelative), absolute = _mm_set1_ps(kNearAbsolute);
    [[maybe_unused]] const __m128i exponent = _mm_set1_epi32(0x7f800000), sign = _mm_set1_epi32(int(0x80000000u));
    for (; i + 4 <= count; i += 4) {
        const __m128 x = _mm_loadu_ps(s + i);
        unordered = _mm_or_ps(unordered, _mm_cmpunord_ps(x, x));
        lo4 = _mm_min_ps(lo4, x);
        hi4 = _mm_max_ps(hi4, x);
        word |= std::uint64_t(unsigned(_mm_movemask_ps(_mm_cmpge_ps(x, t4)))) << i;
        if constexpr (kNear) {
            const __m128i xb = _mm_castps_si128(x);
            const __m128i tiny = _mm_cmpeq_epi32(_mm_and_si128(xb, exponent), _mm_setzero_si128());
            const __m128 xf = _mm_castsi128_ps(_mm_and_si128(xb, _mm_or_si128(_mm_andnot_si128(tiny, _mm_set1_epi32(-1)), sign)));
            const __m128 d = _mm_and_ps(_mm_sub_ps(xf, iso4), abs_mask);
            const __m128 m = _mm_add_ps(_mm_mul_ps(_mm_max_ps(_mm_and_ps(xf, abs_mask), abs_iso), relative), absolute);
            nr |= std::uint64_t(unsigned(_mm_movemask_ps(_mm_cmple_ps(d, m)))) << i;
        }
    }
    nan = nan || _mm_movemask_ps(unordered) != 0;
    alignas(16) float l[4], h[4];
    _mm_store_ps(l, lo4);
    _mm_store_ps(h, hi4);
    for (int q = 0; q < 4; ++q) {
        lo = l[q] < lo ? l[q] : lo;
        hi = h[q] > hi ? h[q] : hi;
    }
#endif
    for (; i < count; ++i) {
        nan = nan || std::isnan(s[i]);
        lo = s[i] < lo ? s[i] : lo;
        hi = s[i] > hi ? s[i] : hi;
        if (s[i] >= t) word |= std::uint64_t(1) << i;
        if constexpr (kNear)
            if (near_iso(flush_denormal(s[i]), iso)) nr |= std::uint64_t(1) << i;
    }
    if constexpr (kNear) near = nr;
    return word;
}

// No sample beyond this band around the iso is near it (near_iso): for
// |x| <= 2 |iso|, |x - iso| > |iso| 2^-15 + 2^-100 passes the near bound
// max(|x|, |iso|) 2^-16 + 2^-118; for larger |x|, |x - iso| > |x| / 2 does
// (x > 2^-101 there, by the absolute term), and a denormal's flush to 0
// moves it by less than the absolute term. Rounded outward.
std::pair<float, float> near_band(float iso) {
    const double m = std::abs(double(iso)) * 0x1p-15 + 0x1p-100;
    return {std::nextafter(float(double(iso) - m), -INFINITY), std::nextafter(float(double(iso) + m), INFINITY)};
}

// One row of nx samples: every word of its bits (padding included) and its
// flags (t: inside_threshold(iso)); lo and hi as sample_word's, and false
// where a sample fails Volume::validate's per-sample check (|x| <=
// kMaxSample). With `near` (CCL), also the near bits: read again only in
// the words whose range meets near_band (band), the others have none.
bool sample_row(const float* s, int nx, int words, float iso, float t, std::pair<float, float> band, std::uint64_t* in,
                std::uint64_t* near, std::uint8_t& flags, float& lo, float& hi) {
    bool nan = false;
    std::uint64_t any_in = 0, any_out = 0;
    float row_lo = INFINITY, row_hi = -INFINITY;
    in[0] = in[words - 1] = 0;
    if (near) near[0] = near[words - 1] = 0;
    for (int w = 1; w + 1 < words; ++w) {
        const int x0 = 64 * (w - 1), count = std::min(64, nx - x0);
        const std::uint64_t valid = word_valid(nx, w);
        std::uint64_t nr = 0;
        float word_lo = INFINITY, word_hi = -INFINITY;
        const std::uint64_t word = sample_word<false>(s + x0, count, iso, t, nr, word_lo, word_hi, nan);
        if (near) {
            if (word_lo <= band.second && word_hi >= band.first) {
                float l = INFINITY, h = -INFINITY;
                sample_word<true>(s + x0, count, iso, t, nr, l, h, nan);
            }
            near[w] = nr;
        }
        in[w] = word;
        any_in |= word;
        any_out |= ~word & valid;
        row_lo = word_lo < row_lo ? word_lo : row_lo;
        row_hi = word_hi > row_hi ? word_hi : row_hi;
    }
    flags = std::uint8_t((any_in ? kAnyIn : 0) | (any_out ? kAnyOut : 0));
    lo = row_lo < lo ? row_lo : lo;
    hi = row_hi > hi ? row_hi : hi;
    return !nan && row_lo >= -kMaxSample && row_hi <= kMaxSample;
}

// The margin of the GPU's SELECT (select_margin in src/gpu/extractor.cpp):
// a CCL centre is a rounded mean, which may pass its largest corner by a
// few ulps, so corners decide a centre only when their range clears
// [low, high].
std::pair<float, float> centre_margin(float iso) {
    const double m = std::abs(double(iso)) * 0x1p-16 + 0x1p-100;
    return {std::nextafter(float(double(iso) - m), -INFINITY), std::nextafter(float(double(iso) + m), INFINITY)};
}

std::size_t chunk_of(std::size_t rows) { return rows / 512 + 1; }

}  // namespace

namespace {

// The shape of the bits and their row arrays, sized (not cleared: every
// pass writes each word it owns).
void prepare(const Lattice& lattice, bool centres, Bits& out) {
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
    out.sample.bits.resize(rows * W);
    out.sample.flags.resize(rows);
    out.zero_row.assign(W, 0);
    out.all_row.assign(W, ~std::uint64_t(0));
    if (centres) out.near.resize(rows * W);
}

// A float volume's rows are read in place; any other type's are converted
// (exactly: core/samples.hpp) into a row of floats per worker, so no float
// copy of the volume is ever made.
struct RowReader {
    const Lattice& lattice;
    bool in_place;
    VolumeView view;
    std::vector<float> row;

    explicit RowReader(const Lattice& l)
        : lattice(l),
          in_place(l.type() == SampleType::f32),
          view{std::size_t(l.n(0)), std::size_t(l.n(1)), std::size_t(l.n(2)), {}, {}, l.type(), l.data()},
          row(in_place ? 0 : std::size_t(l.n(0))) {}

    // Samples x0 .. x0 + count - 1 of row (j, k).
    const float* read(int j, int k, int x0 = 0, int count = -1) {
        if (in_place) return static_cast<const float*>(lattice.data()) + lattice.offset(x0, j, k);
        if (count < 0) count = lattice.n(0) - x0;
        copy_as_float(view, lattice.offset(x0, j, k), std::size_t(count), row.data());
        return row.data();
    }
};

// CCL's centre and face bits, once the sample (and near) bits are in. With
// `ranges`, a centre word whose corners' range clears the iso's margin is
// filled without a look at its bits.
void centre_bits(const Lattice& lattice, const WordRanges* ranges, unsigned threads, Bits& out) {
    const int nx = out.nx, ny = out.ny, nz = out.nz, words = out.words;
    const std::size_t W = std::size_t(words);
    const float iso = lattice.iso();
    const auto [iso_low, iso_high] = centre_margin(iso);
    // Cell centres: decided by their corners where none is near the iso.
    const std::size_t cells = std::size_t(ny - 1) * (nz - 1);
    out.centre.bits.resize(cells * W);
    out.centre.flags.resize(cells);
    parallel_for(cells, chunk_of(cells), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c) {
            const int j = int(c % std::size_t(ny - 1)), k = int(c / std::size_t(ny - 1));
            const std::size_t r[4] = {std::size_t(j + ny * k), std::size_t(j + 1 + ny * k), std::size_t(j + ny * (k + 1)),
                                      std::size_t(j + 1 + ny * (k + 1))};
            std::uint64_t* bits = &out.centre.bits[c * W];
            bits[0] = bits[W - 1] = 0;
            for (std::size_t w = 1; w + 1 < W; ++w) {
                const std::uint64_t valid = out.cell_valid[w];
                if (ranges) {
                    float lo = INFINITY, hi = -INFINITY;
                    for (std::size_t q : r) {
                        const float* range = ranges->at(q, int(w));
                        lo = range[0] < lo ? range[0] : lo;
                        hi = range[1] > hi ? range[1] : hi;
                    }
                    if (lo > iso_high || hi < iso_low) {
                        bits[w] = lo > iso_high ? valid : 0;
                        continue;
                    }
                }
                std::uint64_t above = ~std::uint64_t(0), below = ~std::uint64_t(0);
                for (std::size_t q : r) {
                    const std::uint64_t* in = out.sample_row(q);
                    const std::uint64_t* nr = out.near_row(q);
                    const std::uint64_t a0 = in[w] & ~nr[w], a1 = in[w + 1] & ~nr[w + 1];
                    const std::uint64_t b0 = ~in[w] & ~nr[w], b1 = ~in[w + 1] & ~nr[w + 1];
                    above &= a0 & (a0 >> 1 | a1 << 63);
                    below &= b0 & (b0 >> 1 | b1 << 63);
                }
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
        for (std::size_t w = 0; w < W; ++w) bits[w] = 0;
        for (int w = 1; w + 1 < words; ++w)  // only the x that exist
            for (std::uint64_t left = valid[w]; left; left &= left - 1) {
                const int b = std::countr_zero(left);
                if (value_at(64 * (w - 1) + b) >= iso) bits[w] |= std::uint64_t(1) << b;
            }
        rows_out.flags[row] = row_flags(bits, valid, words);
    };
    const int top_x = 2 * (nx - 1), top_y = 2 * (ny - 1), top_z = 2 * (nz - 1);
    out.xface.bits.resize(cells * W);
    out.xface.flags.resize(cells);
    parallel_for(cells, chunk_of(cells), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c) {
            const int j = int(c % std::size_t(ny - 1)), k = int(c / std::size_t(ny - 1));
            const std::size_t r[4] = {std::size_t(j + ny * k), std::size_t(j + 1 + ny * k), std::size_t(j + ny * (k + 1)),
                                      std::size_t(j + 1 + ny * (k + 1))};
            // The mean of 4 corners errs less than that of 8, so the
            // centres' rules decide it too: by the corners' range where
            // resident, else where no corner is near the iso. Only the
            // rest is computed (each a read of 4 rows at the grid's x ends).
            face_row(out.xface, c, out.xface_valid.data(), [&](int x) {
                const int w = Bits::pos(x) >> 6, b = Bits::pos(x) & 63;
                if (ranges) {
                    float lo = INFINITY, hi = -INFINITY;
                    for (std::size_t q : r) {
                        const float* range = ranges->at(q, w);
                        lo = range[0] < lo ? range[0] : lo;
                        hi = range[1] > hi ? range[1] : hi;
                    }
                    if (lo > iso_high) return INFINITY;
                    if (hi < iso_low) return -INFINITY;
                }
                bool all_in = true, all_out = true;
                for (std::size_t q : r) {
                    const bool in = out.sample_row(q)[w] >> b & 1u, near = out.near_row(q)[w] >> b & 1u;
                    all_in = all_in && in && !near;
                    all_out = all_out && !in && !near;
                }
                if (all_in) return INFINITY;
                if (all_out) return -INFINITY;
                return lattice.value(x == 0 ? 0 : top_x, 2 * j + 1, 2 * k + 1);
            });
        }
    });
    out.yface.bits.resize(std::size_t(2 * (nz - 1)) * W);
    out.yface.flags.resize(std::size_t(2 * (nz - 1)));
    out.zface.bits.resize(std::size_t(2 * (ny - 1)) * W);
    out.zface.flags.resize(std::size_t(2 * (ny - 1)));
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
}

}  // namespace

bool compute_bits(const Lattice& lattice, bool centres, unsigned threads, Bits& out) {
    prepare(lattice, centres, out);
    const int nx = out.nx, ny = out.ny, words = out.words;
    const std::size_t rows = std::size_t(ny) * out.nz, W = std::size_t(words);
    std::atomic<bool> finite{true};
    const float iso = lattice.iso(), t = inside_threshold(iso);
    const std::pair<float, float> band = near_band(iso);
    std::vector<float> worker_lo(threads, INFINITY), worker_hi(threads, -INFINITY);
    parallel_for(rows, chunk_of(rows), threads, [&](std::size_t begin, std::size_t end, unsigned worker) {
        float lo = worker_lo[worker], hi = worker_hi[worker];
        bool ok = true;
        RowReader reader(lattice);
        for (std::size_t r = begin; r < end; ++r) {
            const float* s = reader.read(int(r % std::size_t(ny)), int(r / std::size_t(ny)));
            std::uint64_t* in = &out.sample.bits[r * W];
            ok = sample_row(s, nx, words, iso, t, band, in, centres ? &out.near[r * W] : nullptr, out.sample.flags[r], lo, hi) && ok;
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
    if (!finite.load()) return false;
    if (centres) centre_bits(lattice, nullptr, threads, out);
    return true;
}

void compute_word_ranges(const Lattice& lattice, unsigned threads, WordRanges& out) {
    const int nx = lattice.n(0), ny = lattice.n(1);
    const int words = ((Bits::pos(nx - 1) >> 6) + 2) - 2;
    const std::size_t rows = std::size_t(ny) * lattice.n(2);
    out.words = words;
    out.lo_hi.resize(2 * rows * std::size_t(words));
    out.row_lo_hi.resize(2 * rows);
    parallel_for(rows, chunk_of(rows), threads, [&](std::size_t begin, std::size_t end) {
        RowReader reader(lattice);
        for (std::size_t r = begin; r < end; ++r) {
            const float* s = reader.read(int(r % std::size_t(ny)), int(r / std::size_t(ny)));
            float row_lo = INFINITY, row_hi = -INFINITY;
            for (int w = 1; w <= words; ++w) {
                const int x0 = 64 * (w - 1), x1 = std::min(x0 + 65, nx);
                float lo = INFINITY, hi = -INFINITY;
                for (int x = x0; x < x1; ++x) {
                    lo = s[x] < lo ? s[x] : lo;
                    hi = s[x] > hi ? s[x] : hi;
                }
                float* range = &out.lo_hi[2 * (r * std::size_t(words) + std::size_t(w - 1))];
                range[0] = lo;
                range[1] = hi;
                row_lo = lo < row_lo ? lo : row_lo;
                row_hi = hi > row_hi ? hi : row_hi;
            }
            out.row_lo_hi[2 * r] = row_lo;
            out.row_lo_hi[2 * r + 1] = row_hi;
        }
    });
}

void compute_bits_resident(const Lattice& lattice, const WordRanges& ranges, bool centres, unsigned threads, Bits& out) {
    prepare(lattice, centres, out);
    const int nx = out.nx, ny = out.ny, words = out.words;
    const std::size_t rows = std::size_t(ny) * out.nz, W = std::size_t(words);
    const float iso = lattice.iso(), t = inside_threshold(iso);
    parallel_for(rows, chunk_of(rows), threads, [&](std::size_t begin, std::size_t end) {
        RowReader reader(lattice);
        for (std::size_t r = begin; r < end; ++r) {
            // A row on one side of the iso: its flags alone, no word written.
            const float row_lo = ranges.row_lo_hi[2 * r], row_hi = ranges.row_lo_hi[2 * r + 1];
            if (row_lo >= t || row_hi < t) {
                out.sample.flags[r] = std::uint8_t((row_lo >= t ? kAnyIn : kAnyOut) | kUnwritten);
                continue;
            }
            const int j = int(r % std::size_t(ny)), k = int(r / std::size_t(ny));
            std::uint64_t* in = &out.sample.bits[r * W];
            std::uint64_t* near = centres ? &out.near[r * W] : nullptr;
            in[0] = in[W - 1] = 0;
            if (near) near[0] = near[W - 1] = 0;
            std::uint64_t any_in = 0, any_out = 0;
            for (int w = 1; w + 1 < words; ++w) {
                const float* range = ranges.at(r, w);
                const std::uint64_t valid = word_valid(nx, w);
                std::uint64_t word, nr = ~std::uint64_t(0);  // a filled word's samples all count as near: its centres are decided otherwise
                if (range[0] >= t) word = valid;
                else if (range[1] < t) word = 0;
                else {
                    const int x0 = 64 * (w - 1), count = std::min(64, nx - x0);
                    float lo = INFINITY, hi = -INFINITY;
                    bool nan = false;
                    const float* s = reader.read(j, k, x0, count);
                    word = centres ? sample_word<true>(s, count, iso, t, nr, lo, hi, nan) : sample_word<false>(s, count, iso, t, nr, lo, hi, nan);
                }
                in[w] = word;
                if (near) near[w] = nr;
                any_in |= word;
                any_out |= ~word & valid;
            }
            out.sample.flags[r] = std::uint8_t((any_in ? kAnyIn : 0) | (any_out ? kAnyOut : 0));
        }
    });
    if (centres) centre_bits(lattice, &ranges, threads, out);
}

}  // namespace vkiso::cpu
