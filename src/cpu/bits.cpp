#include "bits.hpp"

#include "memory.hpp"
#include <core/threads.hpp>

#include <core/samples.hpp>

#include <atomic>
#include <bit>
#include <cfloat>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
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

// One sample folded into the running range, and whether it is NaN.
[[gnu::always_inline]] inline void fold_sample(float v, float& lo, float& hi, bool& nan) {
    nan = nan || std::isnan(v);
    lo = v < lo ? v : lo;
    hi = v > hi ? v : hi;
}

#if defined(__SSE2__)
// Four lanes' running range, and whether a lane saw a NaN, folded into the
// scalar ones (the same values as a scalar pass where no sample is NaN).
[[gnu::always_inline]] inline void fold_lanes(__m128 lo4, __m128 hi4, __m128 unordered, float& lo, float& hi, bool& nan) {
    nan = nan || _mm_movemask_ps(unordered) != 0;
    alignas(16) float l[4], h[4];
    _mm_store_ps(l, lo4);
    _mm_store_ps(h, hi4);
    for (int q = 0; q < 4; ++q) {
        lo = l[q] < lo ? l[q] : lo;
        hi = h[q] > hi ? h[q] : hi;
    }
}
#endif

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
    fold_lanes(lo4, hi4, unordered, lo, hi, nan);
#endif
    for (; i < count; ++i) {
        fold_sample(s[i], lo, hi, nan);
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
    std::uint64_t any_in = 0, any_out = 0, any_near = 0;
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
            any_near |= nr;
        }
        in[w] = word;
        any_in |= word;
        any_out |= ~word & valid;
        row_lo = word_lo < row_lo ? word_lo : row_lo;
        row_hi = word_hi > row_hi ? word_hi : row_hi;
    }
    flags = std::uint8_t((any_in ? kAnyIn : 0) | (any_out ? kAnyOut : 0) | (any_near ? kAnyNear : 0));
    lo = row_lo < lo ? row_lo : lo;
    hi = row_hi > hi ? row_hi : hi;
    return !nan && row_lo >= -kMaxSample && row_hi <= kMaxSample;
}

// sample_row for a u8 row without near bits, on the bytes themselves: a
// byte v is inside (float(v) >= t) exactly when v >= `least`, the smallest
// such byte (256: none), and its float is exact, so the bits, flags and
// range are sample_row's. Sixteen bytes at a time; no byte can fail the
// per-sample check.
void sample_row_u8(const std::uint8_t* s, int nx, int words, int least, std::uint64_t* in, std::uint8_t& flags, float& lo,
                   float& hi) {
    std::uint64_t any_in = 0, any_out = 0;
    int row_lo = 255, row_hi = 0;
    in[0] = in[words - 1] = 0;
#if defined(__SSE2__)
    const __m128i c16 = _mm_set1_epi8(char(std::min(least, 255)));
    __m128i lo16 = _mm_set1_epi8(char(255)), hi16 = _mm_setzero_si128();
#endif
    for (int w = 1; w + 1 < words; ++w) {
        const int x0 = 64 * (w - 1), count = std::min(64, nx - x0);
        const std::uint64_t valid = word_valid(nx, w);
        const std::uint8_t* b = s + x0;
        std::uint64_t word = 0;
        int i = 0;
#if defined(__SSE2__)
        for (; i + 16 <= count; i += 16) {
            const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + i));
            lo16 = _mm_min_epu8(lo16, x);
            hi16 = _mm_max_epu8(hi16, x);
            word |= std::uint64_t(unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(x, c16), x)))) << i;
        }
        if (least > 255) word = 0;
#endif
        for (; i < count; ++i) {
            row_lo = std::min<int>(row_lo, b[i]), row_hi = std::max<int>(row_hi, b[i]);
            if (b[i] >= least) word |= std::uint64_t(1) << i;
        }
        in[w] = word;
        any_in |= word;
        any_out |= ~word & valid;
    }
#if defined(__SSE2__)
    alignas(16) std::uint8_t l[16], h[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(l), lo16);
    _mm_store_si128(reinterpret_cast<__m128i*>(h), hi16);
    for (int k = 0; k < 16; ++k) row_lo = std::min<int>(row_lo, l[k]), row_hi = std::max<int>(row_hi, h[k]);
#endif
    flags = std::uint8_t((any_in ? kAnyIn : 0) | (any_out ? kAnyOut : 0));
    lo = float(row_lo) < lo ? float(row_lo) : lo;
    hi = float(row_hi) > hi ? float(row_hi) : hi;
}

// The smallest byte v with float(v) >= t; 256 where none is.
int least_inside_byte(float t) {
    if (!(t > 0.0f)) return 0;
    if (t > 255.0f) return 256;
    return int(std::ceil(t));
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

// CCL's centre and face bits, once the sample (and near) bits are in, a cell
// row (or an outer face's row) at a time. With `ranges`, a word whose
// corners' range clears the iso's margin is filled without a look at its
// bits.
class CentreBits {
public:
    CentreBits(const Lattice& lattice, const WordRanges* ranges, Bits& out)
        : lattice_(lattice), ranges_(ranges), out_(out), W_(std::size_t(out.words)), iso_(lattice.iso()) {
        std::tie(iso_low_, iso_high_) = centre_margin(iso_);
        const std::size_t cells = std::size_t(out.ny - 1) * (out.nz - 1);
        out.centre.bits.resize(cells * W_);
        out.centre.flags.resize(cells);
        out.xface.bits.resize(cells * W_);
        out.xface.flags.resize(cells);
        out.yface.bits.resize(std::size_t(2 * (out.nz - 1)) * W_);
        out.yface.flags.resize(std::size_t(2 * (out.nz - 1)));
        out.zface.bits.resize(std::size_t(2 * (out.ny - 1)) * W_);
        out.zface.flags.resize(std::size_t(2 * (out.ny - 1)));
    }

    std::size_t cells() const { return std::size_t(out_.ny - 1) * (out_.nz - 1); }
    std::size_t face_rows() const { return std::size_t(2 * (out_.nz - 1) + 2 * (out_.ny - 1)); }

    // Cell row c's centres and the face centres at its x ends.
    void cell_row(std::size_t c) {
        const int ny = out_.ny;
        const int j = int(c % std::size_t(ny - 1)), k = int(c / std::size_t(ny - 1));
        const std::size_t r[4] = {std::size_t(j + ny * k), std::size_t(j + 1 + ny * k), std::size_t(j + ny * (k + 1)),
                                  std::size_t(j + 1 + ny * (k + 1))};
        // Cell centres: decided by their corners where none is near the iso.
        std::uint64_t* bits = &out_.centre.bits[c * W_];
        // All of a row at once where its corners' rows lie on one side, none
        // near (most rows of a sparse surface): its x-end faces too.
        std::uint8_t corners = 0;
        for (std::size_t q : r) corners |= out_.sample.flags[q] & (kSides | kAnyNear);
        if (corners == kAnyIn || corners == kAnyOut) {
            std::uint64_t* faces = &out_.xface.bits[c * W_];
            for (std::size_t w = 0; w < W_; ++w) {
                bits[w] = corners == kAnyIn ? out_.cell_valid[w] : 0;
                faces[w] = corners == kAnyIn ? out_.xface_valid[w] : 0;
            }
            out_.centre.flags[c] = row_flags(bits, out_.cell_valid.data(), out_.words);
            out_.xface.flags[c] = row_flags(faces, out_.xface_valid.data(), out_.words);
            return;
        }
        bits[0] = bits[W_ - 1] = 0;
        for (std::size_t w = 1; w + 1 < W_; ++w) {
            const std::uint64_t valid = out_.cell_valid[w];
            if (const int side = decide(r, int(w))) {
                bits[w] = side > 0 ? valid : 0;
                continue;
            }
            std::uint64_t above = ~std::uint64_t(0), below = ~std::uint64_t(0);
            for (std::size_t q : r) {
                const std::uint64_t* in = out_.sample_row(q);
                const std::uint64_t* nr = out_.near_row(q);
                const std::uint64_t a0 = in[w] & ~nr[w], a1 = in[w + 1] & ~nr[w + 1];
                const std::uint64_t b0 = ~in[w] & ~nr[w], b1 = ~in[w + 1] & ~nr[w + 1];
                above &= a0 & (a0 >> 1 | a1 << 63);
                below &= b0 & (b0 >> 1 | b1 << 63);
            }
            std::uint64_t word = above & valid;
            for (std::uint64_t doubt = ~(above | below) & valid; doubt; doubt &= doubt - 1) {
                const int b = std::countr_zero(doubt);
                const int i = int(64 * (w - 1)) + b;
                if (lattice::is_inside(lattice_.value(2 * i + 1, 2 * j + 1, 2 * k + 1), iso_)) word |= std::uint64_t(1) << b;
            }
            bits[w] = word;
        }
        out_.centre.flags[c] = row_flags(bits, out_.cell_valid.data(), out_.words);

        // The mean of 4 corners errs less than that of 8, so the centres'
        // rules decide the x-end faces too: by the corners' range where
        // resident, else where no corner is near the iso. Only the rest is
        // computed (each a read of 4 rows at the grid's x ends).
        const int top_x = 2 * (out_.nx - 1);
        face_row(out_.xface, c, out_.xface_valid.data(), [&](int w) { return decide(r, w); }, [&](int x) {
            const int w = Bits::pos(x) >> 6, b = Bits::pos(x) & 63;
            bool all_in = true, all_out = true;
            for (std::size_t q : r) {
                const bool in = out_.sample_row(q)[w] >> b & 1u, near = out_.near_row(q)[w] >> b & 1u;
                all_in = all_in && in && !near;
                all_out = all_out && !in && !near;
            }
            if (all_in) return INFINITY;
            if (all_out) return -INFINITY;
            return lattice_.value(x == 0 ? 0 : top_x, 2 * j + 1, 2 * k + 1);
        });
    }

    // Face centres on the grid's y and z faces: few, computed exactly where
    // their corners' range does not decide them.
    void outer_row(std::size_t f) {
        const int ny = out_.ny, nz = out_.nz;
        const int top_y = 2 * (ny - 1), top_z = 2 * (nz - 1);
        if (f < std::size_t(2 * (nz - 1))) {
            const int side = int(f) / (nz - 1), k = int(f) % (nz - 1), y = side ? ny - 1 : 0;
            const std::size_t r[2] = {std::size_t(y + ny * k), std::size_t(y + ny * (k + 1))};
            face_row(out_.yface, f, out_.cell_valid.data(), [&](int w) { return decide(r, w); },
                     [&](int x) { return lattice_.value(2 * x + 1, side ? top_y : 0, 2 * k + 1); });
        } else {
            const std::size_t g = f - std::size_t(2 * (nz - 1));
            const int side = int(g) / (ny - 1), j = int(g) % (ny - 1), z = side ? nz - 1 : 0;
            const std::size_t r[2] = {std::size_t(j + ny * z), std::size_t(j + 1 + ny * z)};
            face_row(out_.zface, g, out_.cell_valid.data(), [&](int w) { return decide(r, w); },
                     [&](int x) { return lattice_.value(2 * x + 1, 2 * j + 1, side ? top_z : 0); });
        }
    }

private:
    // Whether the corners in sample rows `r`, data word w, all lie above
    // the iso's margin (1) or below it (-1), by their range; 0: not known.
    template <std::size_t N>
    int decide(const std::size_t (&r)[N], int w) const {
        if (!ranges_) return 0;
        float lo = INFINITY, hi = -INFINITY;
        for (std::size_t q : r) {
            const float* range = ranges_->at(q, w);
            lo = range[0] < lo ? range[0] : lo;
            hi = range[1] > hi ? range[1] : hi;
        }
        return lo > iso_high_ ? 1 : hi < iso_low_ ? -1 : 0;
    }

    template <class Decide, class Value>
    void face_row(BitRows& rows_out, std::size_t row, const std::uint64_t* valid, Decide decide_word, Value value_at) {
        std::uint64_t* bits = &rows_out.bits[row * W_];
        for (std::size_t w = 0; w < W_; ++w) bits[w] = 0;
        for (int w = 1; w + 1 < out_.words; ++w) {  // only the x that exist
            if (!valid[w]) continue;
            if (const int side = decide_word(w)) {
                bits[w] = side > 0 ? valid[w] : 0;
                continue;
            }
            for (std::uint64_t left = valid[w]; left; left &= left - 1) {
                const int b = std::countr_zero(left);
                if (lattice::is_inside(value_at(64 * (w - 1) + b), iso_)) bits[w] |= std::uint64_t(1) << b;
            }
        }
        rows_out.flags[row] = row_flags(bits, valid, out_.words);
    }

    const Lattice& lattice_;
    const WordRanges* ranges_;
    Bits& out_;
    std::size_t W_;
    float iso_, iso_low_ = 0, iso_high_ = 0;
};

void centre_bits(const Lattice& lattice, Pool& pool, Bits& out) {
    CentreBits centres(lattice, nullptr, out);
    parallel_for(centres.cells(), chunk_of(centres.cells()), pool, [&](std::size_t begin, std::size_t end) {
        for (std::size_t c = begin; c < end; ++c) centres.cell_row(c);
    });
    parallel_for(centres.face_rows(), 8, pool, [&](std::size_t begin, std::size_t end) {
        for (std::size_t f = begin; f < end; ++f) centres.outer_row(f);
    });
}

// Tile ty + tiles_y tz's rows: [j0, j1) x [k0, k1).
struct TileRows {
    int j0, j1, k0, k1;
};
TileRows tile_rows(const WordRanges& ranges, int ny, int nz, std::size_t tile) {
    constexpr int T = WordRanges::kTile;
    const int ty = int(tile % std::size_t(ranges.tiles_y)), tz = int(tile / std::size_t(ranges.tiles_y));
    return {T * ty, std::min(ny, T * ty + T), T * tz, std::min(nz, T * tz + T)};
}

}  // namespace

bool compute_bits(const Lattice& lattice, bool centres, Pool& pool, Bits& out) {
    prepare(lattice, centres, out);
    const int nx = out.nx, ny = out.ny, words = out.words;
    const std::size_t rows = std::size_t(ny) * out.nz, W = std::size_t(words);
    const unsigned threads = pool.size();
    std::atomic<bool> finite{true};
    const float iso = lattice.iso(), t = inside_threshold(iso);
    const std::pair<float, float> band = near_band(iso);
    std::vector<float> worker_lo(threads, INFINITY), worker_hi(threads, -INFINITY);
    // A u8 volume's rows (a scan's usual type) are read as bytes, unconverted.
    const bool bytes = lattice.type() == SampleType::u8 && !centres;
    const int least = least_inside_byte(t);
    parallel_for(rows, chunk_of(rows), pool, [&](std::size_t begin, std::size_t end, unsigned worker) {
        float lo = worker_lo[worker], hi = worker_hi[worker];
        bool ok = true;
        RowReader reader(lattice);
        for (std::size_t r = begin; r < end; ++r) {
            const int j = int(r % std::size_t(ny)), k = int(r / std::size_t(ny));
            std::uint64_t* in = &out.sample.bits[r * W];
            if (bytes) {
                sample_row_u8(static_cast<const std::uint8_t*>(lattice.data()) + lattice.offset(0, j, k), nx, words, least, in,
                              out.sample.flags[r], lo, hi);
                continue;
            }
            const float* s = reader.read(j, k);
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
    if (centres) centre_bits(lattice, pool, out);
    return true;
}

namespace {

// Data word w's range (x0 .. x1 - 1, at most 65 samples) as four-lane
// min/max, the same values as a scalar pass where no sample is NaN;
// whether one is, into `nan`.
void word_range(const float* s, int x0, int x1, float& lo, float& hi, bool& nan) {
    int x = x0;
#if defined(__SSE2__)
    if (x1 - x0 >= 4) {
        __m128 lo4 = _mm_loadu_ps(s + x), hi4 = lo4, unordered = _mm_cmpunord_ps(lo4, lo4);
        for (x += 4; x + 4 <= x1; x += 4) {
            const __m128 v = _mm_loadu_ps(s + x);
            unordered = _mm_or_ps(unordered, _mm_cmpunord_ps(v, v));
            lo4 = _mm_min_ps(lo4, v);
            hi4 = _mm_max_ps(hi4, v);
        }
        fold_lanes(lo4, hi4, unordered, lo, hi, nan);
    }
#endif
    for (; x < x1; ++x) fold_sample(s[x], lo, hi, nan);
}

}  // namespace

bool compute_word_ranges(const Lattice& lattice, Pool& pool, WordRanges& out) {
    const int nx = lattice.n(0), ny = lattice.n(1), nz = lattice.n(2);
    const int words = ((Bits::pos(nx - 1) >> 6) + 2) - 2;
    const std::size_t rows = std::size_t(ny) * nz;
    out.words = words;
    out.ny = ny;
    out.lo_hi.resize(2 * rows * std::size_t(words));
    out.row_lo_hi.resize(2 * rows);
    std::atomic<bool> checked{true};
    parallel_for(rows, chunk_of(rows), pool, [&](std::size_t begin, std::size_t end) {
        RowReader reader(lattice);
        bool nan = false, within = true;
        for (std::size_t r = begin; r < end; ++r) {
            const float* s = reader.read(int(r % std::size_t(ny)), int(r / std::size_t(ny)));
            float row_lo = INFINITY, row_hi = -INFINITY;
            for (int w = 1; w <= words; ++w) {
                const int x0 = 64 * (w - 1), x1 = std::min(x0 + 65, nx);
                float lo = INFINITY, hi = -INFINITY;
                word_range(s, x0, x1, lo, hi, nan);
                float* range = &out.lo_hi[2 * (r * std::size_t(words) + std::size_t(w - 1))];
                range[0] = lo;
                range[1] = hi;
                row_lo = lo < row_lo ? lo : row_lo;
                row_hi = hi > row_hi ? hi : row_hi;
            }
            out.row_lo_hi[2 * r] = row_lo;
            out.row_lo_hi[2 * r + 1] = row_hi;
            within = within && row_lo >= -kMaxSample && row_hi <= kMaxSample;
        }
        if (nan || !within) checked.store(false, std::memory_order_relaxed);
    });
    if (!checked.load()) return false;
    out.lo = INFINITY;
    out.hi = -INFINITY;
    for (std::size_t r = 0; r < rows; ++r) {
        out.lo = out.row_lo_hi[2 * r] < out.lo ? out.row_lo_hi[2 * r] : out.lo;
        out.hi = out.row_lo_hi[2 * r + 1] > out.hi ? out.row_lo_hi[2 * r + 1] : out.hi;
    }
    // Each tile's range with its rows' neighbours: one below, two above
    // (a row's near centres are cells j - 1 .. j + 1, corners j - 1 .. j + 2).
    constexpr int T = WordRanges::kTile;
    out.tiles_y = (ny + T - 1) / T;
    out.tiles_z = (nz + T - 1) / T;
    out.tile_lo_hi.assign(2 * std::size_t(out.tiles_y) * std::size_t(out.tiles_z), 0.0f);
    parallel_for(std::size_t(out.tiles_y) * std::size_t(out.tiles_z), 16, pool, [&](std::size_t begin, std::size_t end) {
        for (std::size_t tile = begin; tile < end; ++tile) {
            const TileRows t = tile_rows(out, ny, nz, tile);
            float lo = INFINITY, hi = -INFINITY;
            for (int k = std::max(0, t.k0 - 1); k < std::min(nz, t.k1 + 2); ++k)
                for (int j = std::max(0, t.j0 - 1); j < std::min(ny, t.j1 + 2); ++j) {
                    const float* range = &out.row_lo_hi[2 * (std::size_t(j) + std::size_t(ny) * std::size_t(k))];
                    lo = range[0] < lo ? range[0] : lo;
                    hi = range[1] > hi ? range[1] : hi;
                }
            out.tile_lo_hi[2 * tile] = lo;
            out.tile_lo_hi[2 * tile + 1] = hi;
        }
    });
    return true;
}

void select_rows(const WordRanges& ranges, const Lattice& lattice, bool centres, RowSet& out) {
    const int ny = lattice.n(1), nz = lattice.n(2), ty_n = ranges.tiles_y, tz_n = ranges.tiles_z;
    const float iso = lattice.iso(), t = inside_threshold(iso);
    const auto [iso_low, iso_high] = centre_margin(iso);
    const std::size_t tiles = std::size_t(ty_n) * std::size_t(tz_n);
    out.tile.assign(tiles, 0);
    out.bit_tiles.clear();
    out.rows.clear();
    // Live: the tile's range straddles the iso (CCL: meets its margin, where
    // a centre is a rounded mean the corners do not decide).
    std::vector<std::uint32_t> live;
    for (std::size_t tile = 0; tile < tiles; ++tile) {
        const float lo = ranges.tile_lo_hi[2 * tile], hi = ranges.tile_lo_hi[2 * tile + 1];
        const bool one_side = centres ? lo > iso_high || hi < iso_low : lo >= t || hi < t;
        if (one_side) continue;
        live.push_back(std::uint32_t(tile));
        const int ty = int(tile % std::size_t(ty_n)), tz = int(tile / std::size_t(ty_n));
        for (int z = std::max(0, tz - 1); z <= std::min(tz_n - 1, tz + 1); ++z)
            for (int y = std::max(0, ty - 1); y <= std::min(ty_n - 1, ty + 1); ++y) {
                std::uint8_t& mark = out.tile[std::size_t(y) + std::size_t(ty_n) * std::size_t(z)];
                if (!mark) out.bit_tiles.push_back(std::uint32_t(std::size_t(y) + std::size_t(ty_n) * std::size_t(z)));
                mark = std::max<std::uint8_t>(mark, 1);
            }
    }
    for (std::uint32_t tile : live) out.tile[tile] = 2;
    // The live rows in row order (k, then j): live lists tiles by tz, then ty.
    for (std::size_t first = 0; first < live.size();) {
        const std::size_t tz = live[first] / std::size_t(ty_n);
        std::size_t last = first;
        while (last < live.size() && live[last] / std::size_t(ty_n) == tz) ++last;
        const TileRows z_rows = tile_rows(ranges, ny, nz, live[first]);
        for (int k = z_rows.k0; k < z_rows.k1; ++k)
            for (std::size_t l = first; l < last; ++l) {
                const TileRows rows = tile_rows(ranges, ny, nz, live[l]);
                for (int j = rows.j0; j < rows.j1; ++j) out.rows.push_back(std::uint32_t(std::size_t(j) + std::size_t(ny) * std::size_t(k)));
            }
        first = last;
    }
}

namespace {

// One row of sample bits from a resident volume's word ranges: a row all on
// one side of the iso keeps its flags alone and no word; a word all on one
// side is filled from its range; only the words that straddle read samples.
void sample_row_resident(const WordRanges& ranges, bool centres, float iso, std::size_t r, RowReader& reader, Bits& out) {
    const int nx = out.nx, ny = out.ny, words = out.words;
    const std::size_t W = std::size_t(words);
    const float t = inside_threshold(iso);
    const float row_lo = ranges.row_lo_hi[2 * r], row_hi = ranges.row_lo_hi[2 * r + 1];
    if (row_lo >= t || row_hi < t) {
        out.sample.flags[r] = std::uint8_t((row_lo >= t ? kAnyIn : kAnyOut) | kUnwritten | (centres ? kAnyNear : 0));
        return;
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
    out.sample.flags[r] = std::uint8_t((any_in ? kAnyIn : 0) | (any_out ? kAnyOut : 0) | (centres ? kAnyNear : 0));
}

// The centre bits of a resident extraction: the cell rows of the bit tiles
// whose corners' rows are all written (every cell a live row names is one:
// its corners lie within one tile of it), then the outer faces.
void centre_bits_resident(const Lattice& lattice, const WordRanges& ranges, const RowSet& row_set, Pool& pool, Bits& out) {
    const int ny = out.ny, nz = out.nz;
    CentreBits centre(lattice, &ranges, out);
    constexpr int T = WordRanges::kTile;
    auto written = [&](int j, int k) {
        return row_set.tile[std::size_t(j / T) + std::size_t(ranges.tiles_y) * std::size_t(k / T)] != 0;
    };
    const std::vector<std::uint32_t>& tiles = row_set.bit_tiles;
    parallel_for(tiles.size(), 1, pool, [&](std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
            const TileRows rows = tile_rows(ranges, ny, nz, tiles[b]);
            for (int k = rows.k0; k < std::min(rows.k1, nz - 1); ++k)
                for (int j = rows.j0; j < std::min(rows.j1, ny - 1); ++j)
                    if (written(j + 1, k) && written(j, k + 1) && written(j + 1, k + 1))
                        centre.cell_row(std::size_t(j) + std::size_t(ny - 1) * std::size_t(k));
        }
    });
    parallel_for(centre.face_rows(), 64, pool, [&](std::size_t begin, std::size_t end) {
        for (std::size_t f = begin; f < end; ++f) centre.outer_row(f);
    });
}

}  // namespace

void compute_bits_resident(const Lattice& lattice, const WordRanges& ranges, const RowSet& row_set, bool centres, Pool& pool,
                           Bits& out) {
    prepare(lattice, centres, out);
    const int ny = out.ny, nz = out.nz;
    const float iso = lattice.iso();
    const std::vector<std::uint32_t>& tiles = row_set.bit_tiles;
    parallel_for(tiles.size(), 1, pool, [&](std::size_t begin, std::size_t end) {
        RowReader reader(lattice);
        for (std::size_t b = begin; b < end; ++b) {
            const TileRows rows = tile_rows(ranges, ny, nz, tiles[b]);
            for (int k = rows.k0; k < rows.k1; ++k)
                for (int j = rows.j0; j < rows.j1; ++j)
                    sample_row_resident(ranges, centres, iso, std::size_t(j) + std::size_t(ny) * std::size_t(k), reader, out);
        }
    });
    if (centres) centre_bits_resident(lattice, ranges, row_set, pool, out);
}

}  // namespace vkiso::cpu
