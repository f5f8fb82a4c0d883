// The fast CPU path's driver: PASS 0 (bits), PASS 1 (classify rows), one
// scan over rows, PASS 2 (generate). See cpu.hpp for what each pass does.
#include "cpu.hpp"

#include "bits.hpp"
#include "lattice.hpp"
#include "mc33.hpp"
#include "memory.hpp"
#include "owned_tets.hpp"
#include "scheme.hpp"
#include <core/threads.hpp>

#include <vkiso/cpu_methods.hpp>  // src/cpu/<method>.hpp for each tetrahedral method

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <type_traits>
#include <utility>
#include <vector>

namespace vkiso::cpu {

namespace {

// A grid point of a row where something happens: the slots it cuts (bit s:
// slot s) and the inside bits of its near points, with the row-local id of
// its first vertex. Kept for a few rows at a time only (PASS 2 classifies a
// row again where PASS 1 only counted): 16 bytes a point for the whole
// surface are a third of the mesh's size on the ch2 head.
struct Entry {
    int i;
    std::uint32_t cut;
    std::uint32_t inside;
    std::uint32_t vertex;
};

// std::popcount compiles to a library call without -mpopcnt (no -march here).
inline int popcount32(std::uint32_t x) {
    x = x - (x >> 1 & 0x55555555u);
    x = (x & 0x33333333u) + (x >> 2 & 0x33333333u);
    return int(((x + (x >> 4)) & 0x0f0f0f0fu) * 0x01010101u >> 24);
}

inline int popcount64(std::uint64_t x) { return popcount32(std::uint32_t(x)) + popcount32(std::uint32_t(x >> 32)); }

// Where each near point's bits are kept for one row (j, k): its row of bits
// (null where no such point exists in this row) and which x exist.
template <Method M>
struct RowView {
    using S = Scheme<M>;
    const std::uint64_t* bits[S::kNearCount];
    const std::uint64_t* valid[S::kNearCount];
    std::uint8_t flags = 0;  // kAnyIn | kAnyOut over every near point of the row

    RowView(const Bits& b, int j, int k) {
        const std::size_t W = std::size_t(b.words);
        for (int n = 0; n < S::kNearCount; ++n) {
            const Near& p = S::kNear.point[n];
            std::size_t row = 0;
            const BitRows* rows = rows_of(b, p.kind, j + p.sy, k + p.sz, row);
            valid[n] = p.kind == Kind::sample ? b.sample_valid.data() : p.kind == Kind::xface ? b.xface_valid.data() : b.cell_valid.data();
            if (!rows) {
                bits[n] = nullptr;
                continue;
            }
            // A sample row through sample_row: a resident extraction leaves uniform rows unwritten.
            bits[n] = p.kind == Kind::sample ? b.sample_row(row) : &rows->bits[row * W];
            flags |= rows->flags[row] & kSides;
        }
    }

    // The rows of `kind` that hold near row (y, z)'s bits, with its index
    // in them in `row`; null where the grid has no such row.
    [[gnu::always_inline]] static const BitRows* rows_of(const Bits& b, Kind kind, int y, int z, std::size_t& row) {
        const bool cell_y = y >= 0 && y < b.ny - 1, cell_z = z >= 0 && z < b.nz - 1;
        switch (kind) {
            case Kind::sample:
                if (y < 0 || y >= b.ny || z < 0 || z >= b.nz) return nullptr;
                row = std::size_t(y + b.ny * z);
                return &b.sample;
            case Kind::centre:
            case Kind::xface:
                if (!cell_y || !cell_z) return nullptr;
                row = std::size_t(y + (b.ny - 1) * z);
                return kind == Kind::centre ? &b.centre : &b.xface;
            case Kind::yface:
                if ((y != 0 && y != b.ny - 1) || !cell_z) return nullptr;
                row = std::size_t((y == 0 ? 0 : 1) * (b.nz - 1) + z);
                return &b.yface;
            case Kind::zface:
                if ((z != 0 && z != b.nz - 1) || !cell_y) return nullptr;
                row = std::size_t((z == 0 ? 0 : 1) * (b.ny - 1) + y);
                return &b.zface;
        }
        return nullptr;
    }
};

// The bits of x + shift for the 64 x of data word w.
inline std::uint64_t shifted(const std::uint64_t* row, int w, int shift) {
    if (shift == 0) return row[w];
    if (shift > 0) return row[w] >> 1 | row[w + 1] << 63;
    return row[w] << 1 | row[w - 1] >> 63;
}

// A near row's vertices, dense in x for PASS 2's lookups: the first
// vertex id and the cut slots of every point with an entry, and which
// row wrote them (a slice is reused without clearing; all zero: none).
struct Dense {
    std::uint32_t first;
    std::uint32_t cut;
    std::uint32_t row;
};
static constexpr std::uint32_t kNoRow = UINT32_MAX;

// The value and gradient of a lattice point that vertices end on. A
// sample ends up to 6 edges (CCL: 14), a CCL centre 14, and each centre's
// gradient sums 8 samples' gradients: each is computed once per visit,
// not once per edge.
struct EndLine {
    glm::vec3 g;
    float f;
    std::uint32_t stamp;  // 1 + the row (y + ny z, cells: y + (ny - 1) z) it holds; 0: none, so zero pages are empty lines
};
// PASS 2 walks slabs of kSlab rows in y through every z (k outer, j
// inner): each worker keeps the lines of the rows its slab reaches in
// four planes, by (y - y0 + 1) + (slab + 3) (z & 3), y0 the slab's
// first j. One row's vertex ends span 4 consecutive rows in y and in z
// (CCL: cells j - 1 .. j + 1, samples j - 1 .. j + 2), so a line stays
// until every row of the slab that needs it is done: each sample's and
// centre's value and gradient is computed once per slab, not once per
// edge. A row stamp tells a stale line from a fresh one.
struct Worker {
    int y0 = 0;                                // the slab's first j
    ZeroVector<Dense> dense;                   // (slab + 2) * 3 slices of nx + 2, by (y - y0 + 1) + (slab + 2) (z % 3)
    std::vector<std::uint32_t> slice_row;      // the row each slice holds in full
    std::vector<Entry> entries;                // PASS 1: one row's; PASS 2: each slice's row's, nx per slice
    ZeroVector<EndLine> samples, centres;      // (slab + 3) * 4 rows of nx (centres: nx - 1)
    EndLine spare;                             // a line outside the slab (never, by the spans above)
};


// What PASS 1 and the scan know of a row, side by side (one array, so one
// fresh huge page instead of three).
struct RowInfo {
    std::uint32_t count;         // its entries
    std::uint32_t vertex_base;   // PASS 1: its vertex count; the scan: its first vertex
    std::uint64_t triangle_base; // PASS 1: its triangle count; the scan: its first triangle
};

// Everything an extraction writes besides the mesh: a cold extraction
// makes its own, a resident volume keeps one for all of its extractions
// (no fresh pages, so no page faults, after the first).
struct Workspace {
    Bits bits;
    HugeVector<RowInfo> rows;
    std::vector<Worker> workers;  // PASS 1's and PASS 2's per-worker state
    // A resident extraction's: the rows it visits; those whose counts the
    // next one clears (every other row's stay zero, so no pass touches
    // every row): its rows with entries, in row order; and those by slab.
    // Its PASS 1 keeps each row's entries for PASS 2 (per worker, and where
    // each row's are), instead of classifying the row again: at most the
    // surface's points, and a resident volume is for speed.
    RowSet row_set;
    std::vector<std::uint32_t> filled, with_entries, by_slab, slab_first;
    // Each worker's on a cache line of its own: two workers' vectors side
    // by side shared one, and every row's resize stalled on the other's.
    struct alignas(64) Kept {
        HugeVector<Entry> entries;
    };
    std::vector<Kept> kept;
    struct KeptAt {
        unsigned worker;
        std::size_t first;
    };
    HugeVector<KeptAt> kept_at;

    // What its arrays hold (their capacities), for Extractor's trim.
    std::size_t bytes() const {
        std::size_t n = 0;
        const auto add = [&n](const auto& v) { n += v.capacity() * sizeof(v[0]); };
        for (const BitRows* b : {&bits.sample, &bits.centre, &bits.xface, &bits.yface, &bits.zface}) add(b->bits), add(b->flags);
        add(bits.near);
        add(rows);
        for (const Worker& w : workers) add(w.dense), add(w.slice_row), add(w.entries), add(w.samples), add(w.centres);
        for (const Kept& k : kept) add(k.entries);
        add(kept_at);
        return n;
    }
};

template <Method M>
class Engine {
    using S = Scheme<M>;
    static constexpr bool kCentres = S::kHalfPoints;  // vertices on edges to centres

public:
    // `ranges`: the volume's, where it is resident (validated already).
    // `block`: the volume is a box of a larger grid (extract_block).
    Engine(const VolumeView& volume, float iso, Pool& pool, Workspace& workspace, const WordRanges* ranges = nullptr,
           Block* block = nullptr)
        : volume_(volume),
          iso_(iso),
          lattice_(volume, iso, block ? block->first : glm::ivec3(0, 0, int(volume.first_plane))),
          pool_(pool),
          threads_(pool.size()),
          nx_(int(volume.nx)),
          ny_(int(volume.ny)),
          nz_(int(volume.nz)),
          parity_(block ? (block->first.x + block->first.y + block->first.z) & 1 : int(volume.first_plane & 1)),
          ranges_(ranges),
          block_(block),
          workspace_(workspace),
          bits_(workspace.bits),
          rows_(workspace.rows),
          workers_(workspace.workers) {}

    Mesh run(PassSeconds* seconds, std::vector<PlaneOffset>* planes, std::uint64_t mesh_limit = 0) {
        using Clock = std::chrono::steady_clock;
        const auto t0 = Clock::now();
        // PASS 0 makes VolumeView::validate's sample checks; where one fails,
        // validate itself throws, with its own message.
        if (ranges_) {
            select_rows(*ranges_, lattice_, kCentres, workspace_.row_set);
            compute_bits_resident(lattice_, *ranges_, workspace_.row_set, kCentres, pool_, bits_);
        } else if (!compute_bits(lattice_, kCentres, pool_, bits_) || !gradients_bounded()) {
            volume_.validate();
            throw Error("cpu: PASS 0 refused a volume that VolumeView::validate accepts (internal error)");
        }
        if (block_) block_->lo = bits_.lo, block_->hi = bits_.hi;
        const auto t1 = Clock::now();
        classify();
        const auto [vertices, triangles] = scan();
        vertex_total_ = vertices, triangle_total_ = triangles;
        const auto plane_counts = [&] {  // each plane's first row's first vertex and triangle
            std::vector<PlaneOffset> counts(std::size_t(nz_) + 1);
            for (std::size_t k = 0; k < std::size_t(nz_); ++k) counts[k] = {rows_[k * ny_].vertex_base, rows_[k * ny_].triangle_base};
            counts.back() = {vertices, triangles};
            return counts;
        };
        if (mesh_limit && mesh_bytes(vertices, triangles) > mesh_limit)
            throw MeshOverLimit("the mesh of " + std::to_string(mesh_bytes(vertices, triangles)) + " bytes passes its limit of " +
                                    std::to_string(mesh_limit),
                                plane_counts());
        if (planes) *planes = plane_counts();
        const auto t2 = Clock::now();
        Mesh mesh;
        // The mesh's arrays sized side by side, the largest (indices) first:
        // each resize faults in its fresh pages and value-initialises them,
        // at memory speed, which one thread alone would do for the whole mesh.
        parallel_for(3, 1, pool_, [&](std::size_t begin, std::size_t end) {
            for (std::size_t a = begin; a < end; ++a) {
                if (a == 0) resize_huge(mesh.indices, 3 * triangles);
                else resize_huge(a == 1 ? mesh.positions : mesh.normals, vertices);
            }
        });
        if (block_) {
            // Every slot is written by PASS 2's rows, so no clearing is needed.
            block_->vertex_points.resize(vertices);
            block_->triangle_points.resize(triangles);
        }
        slab_ = slab_rows();
        generate(mesh);
        if (seconds) {
            seconds->bits += std::chrono::duration<double>(t1 - t0).count();
            seconds->classify = std::chrono::duration<double>(t2 - t1).count();
            seconds->generate = std::chrono::duration<double>(Clock::now() - t2).count();
        }
        return mesh;
    }

private:
    std::size_t rows() const { return std::size_t(ny_) * nz_; }

    // PASS 2's slab height: its worker's lines (4 planes of slab + 3 rows)
    // within about 256 KiB, so they stay in cache, but at least 8 rows, and
    // at least 4 slabs per worker, so the workers share the work evenly. A
    // slab's edge rows are made again by the next slab (their lines and
    // their classification): CCL on rows of 512 had slabs of one row, each
    // line made 4 times, each row classified 4 times, and took 1.7x as long.
    // A resident volume's rings are its own pages already, not fresh ones
    // to fault in, so it affords 1 MiB (fewer lines made twice).
    int slab_rows() const {
        const std::size_t budget = ranges_ ? std::size_t(1) << 20 : std::size_t(256) << 10;
        const std::size_t fit = budget / (4 * sizeof(EndLine) * std::size_t(nx_) * (kCentres ? 2 : 1));
        const int by_cache = std::max(8, int(std::min<std::size_t>(fit, 64)) - 3);
        const int by_balance = ny_ / int(4 * threads_);
        return std::max(1, std::min(by_cache, by_balance));
    }

    // VolumeView::validate's last check, on the range PASS 0 found.
    bool gradients_bounded() const {
        const double range = double(bits_.hi) - double(bits_.lo);
        for (int a = 0; a < 3; ++a)
            if (!(range / double(volume_.spacing[a]) <= kMaxGradient)) return false;
        return true;
    }

    // PASS 1 (classify): every row's counts, its entries written into its
    // worker's one row of them and left there (PASS 2 makes them again).
    void classify() {
        const std::size_t n = rows();
        chunk_ = n / 1024 + 1;
        workers_.resize(threads_);
        for (Worker& w : workers_)
            if (w.entries.size() < std::size_t(nx_)) w.entries.resize(std::size_t(nx_));
        if (ranges_) {
            // Only the live rows, the last extraction's counts cleared first.
            if (rows_.size() != n) rows_.assign(n, RowInfo{0, 0, 0});
            for (std::uint32_t r : workspace_.filled) rows_[r] = {0, 0, 0};
            if (workspace_.kept_at.size() != n) workspace_.kept_at.resize(n);
            workspace_.kept.resize(threads_);
            for (Workspace::Kept& kept : workspace_.kept) kept.entries.clear();
            const std::vector<std::uint32_t>& live = workspace_.row_set.rows;
            // Until the scan has kept those with entries, every live row may
            // hold counts (so an error on the way leaves none uncleared).
            workspace_.filled.assign(live.begin(), live.end());
            parallel_for(live.size(), live.size() / 256 + 1, pool_, [&](std::size_t begin, std::size_t end, unsigned worker) {
                HugeVector<Entry>& kept = workspace_.kept[worker].entries;
                for (std::size_t l = begin; l < end; ++l) {
                    const std::size_t r = live[l], at = kept.size();
                    kept.resize(at + std::size_t(nx_));  // room for the row's entries, unwritten
                    const RowCounts c = classify_row(int(r % std::size_t(ny_)), int(r / std::size_t(ny_)), kept.data() + at);
                    kept.resize(at + c.entries);
                    rows_[r] = {c.entries, c.vertices, c.triangles};
                    workspace_.kept_at[r] = {worker, at};
                }
            });
            return;
        }
        // Every row's three are written below, so none is cleared first.
        rows_.resize(n);
        parallel_for(n, chunk_, pool_, [&](std::size_t begin, std::size_t end, unsigned worker) {
            Entry* scratch = workers_[worker].entries.data();
            for (std::size_t r = begin; r < end; ++r) {
                const int j = int(r % std::size_t(ny_)), k = int(r / std::size_t(ny_));
                // Most rows of a sparse surface, here, not past a call: a
                // returned RowCounts of zeros stalled on its store to the stack.
                if (uniform_rows(j, k)) {
                    rows_[r] = {0, 0, 0};
                    continue;
                }
                // mc33's cells may cut where their corners' bits alone do not say.
                const RowCounts c = M == Method::mc33 ? classify_row(j, k, scratch) : count_row(j, k);
                rows_[r] = {c.entries, c.vertices, c.triangles};
            }
        });
    }

    // The distinct rows (kind, sy, sz) that a row's near points lie in.
    struct NearRow {
        Kind kind;
        int sy, sz;
    };
    static constexpr auto near_rows() {
        std::array<NearRow, 32> rows{};
        int n = 0;
        for (int p = 0; p < S::kNearCount; ++p) {
            const Near& q = S::kNear.point[p];
            bool seen = false;
            for (int r = 0; r < n; ++r) seen = seen || (rows[r].kind == q.kind && rows[r].sy == q.sy && rows[r].sz == q.sz);
            if (!seen) rows[n++] = {q.kind, q.sy, q.sz};
        }
        return std::pair{rows, n};
    }
    static constexpr auto kNearRows = near_rows();

    // Whether the points near row (j, k) all lie on one side, read from
    // their rows' flags alone (RowView's flags, without its pointers):
    // most rows of a sparse surface, skipped before any per-point look.
    [[gnu::always_inline]] bool uniform_rows(int j, int k) const {
        std::uint8_t flags = 0;
        for_constants<0, kNearRows.second>([&](auto q) {
            constexpr NearRow near = kNearRows.first[q];
            std::size_t row = 0;
            if (const BitRows* rows = RowView<M>::rows_of(bits_, near.kind, j + near.sy, k + near.sz, row)) flags |= rows->flags[row];
        });
        return (flags & kSides) != kSides;
    }

    // Each near point's bits and existence for data word w's 64 points of
    // the row, shifted once, so a point's masks are register shifts; returns
    // the points whose near points do not all lie on one side.
    [[gnu::always_inline]] std::uint64_t near_words(const RowView<M>& view, int w, std::uint64_t (&in)[S::kNearCount],
                                                    std::uint64_t (&exists)[S::kNearCount]) const {
        std::uint64_t any = 0, all = ~std::uint64_t(0);
        for (int n = 0; n < S::kNearCount; ++n) {
            if (!view.bits[n]) {
                in[n] = exists[n] = 0;
                continue;
            }
            const int sx = S::kNear.point[n].sx;
            exists[n] = shifted(view.valid[n], w, sx);
            in[n] = shifted(view.bits[n], w, sx) & exists[n];
            any |= in[n];
            all &= in[n] | ~exists[n];
        }
        return any & ~all & bits_.sample_valid[std::size_t(w)];
    }

    struct RowCounts {
        std::uint32_t entries = 0, vertices = 0, triangles = 0;
    };
    // Writes the row's entries from `out` on (at most nx); returns its counts.
    RowCounts classify_row(int j, int k, Entry* out) const {
        if (uniform_rows(j, k)) return {};
        const RowView<M> view(bits_, j, k);
        if (view.flags != (kAnyIn | kAnyOut)) return {};  // every near point on one side
        const int W = bits_.words;
        const Entry* first = out;
        std::uint32_t vertices = 0, triangles = 0;
        for (int w = 1; w + 1 < W; ++w) {
            std::uint64_t in_w[S::kNearCount], exists_w[S::kNearCount];
            for (std::uint64_t mixed = near_words(view, w, in_w, exists_w); mixed; mixed &= mixed - 1) {
                const int b = std::countr_zero(mixed);
                const int i = 64 * (w - 1) + b;
                std::uint32_t exists = 0, inside = 0;
                for_constants<0, S::kNearCount>([&](auto n) {
                    exists |= std::uint32_t(exists_w[n] >> b & 1u) << n;
                    inside |= std::uint32_t(in_w[n] >> b & 1u) << n;
                });
                // Cut: both ends exist and lie on opposite sides.
                std::uint32_t cut = slot_ends(inside, 0) ^ slot_ends(inside, 1);
                if (exists != kAllNear) cut &= slot_ends(exists, 0) & slot_ends(exists, 1);
                if ((i + j + k + parity_) & 1) cut &= ~S::kEvenOnly;
                std::uint32_t tris = triangle_count(i, j, k, inside);
                if constexpr (M == Method::mc33) {
                    // A cell mc33 may cut otherwise: its table cell from its
                    // values, kept above the corners' bits (+1), and its
                    // interior vertex as slot 3 (reference/mc33.cpp).
                    if (has_cell(i, j, k))
                        if (const int cell = mc33_cut::cell_of(lattice_, lattice_.iso(), i, j, k, cube_case(inside)); cell >= 0) {
                            if (mc33::table_has_centre(cell)) cut |= 1u << S::kSlots;
                            tris = std::uint32_t(mc33::table_triangle_count(cell));
                            inside |= std::uint32_t(cell + 1) << 8;
                        }
                }
                if (!cut && !tris) continue;
                *out++ = Entry{i, cut, inside, vertices};
                vertices += std::uint32_t(popcount32(cut));
                triangles += tris;
            }
        }
        return {std::uint32_t(out - first), vertices, triangles};
    }

    // classify_row's counts without its entries, 64 points at a time (PASS
    // 1 keeps only the counts): a slot is cut where its ends exist and lie
    // on opposite sides, in word operations; a tetrahedron has one triangle
    // where an odd number of its corners is inside and two where two are
    // (kTetTriangleCount), so its counts are word operations too; a cube's
    // case is read per mixed cell. Not for mc33 (its cells' values decide).
    // For a row that uniform_rows did not skip (PASS 1 asks it first).
    RowCounts count_row(int j, int k) const {
        const RowView<M> view(bits_, j, k);
        if (view.flags != (kAnyIn | kAnyOut)) return {};
        const int W = bits_.words;
        // The points of odd i + j + k (mt5's parity and the even-only slots;
        // a word's first x is a multiple of 64, so even).
        const std::uint64_t odd = (j + k + parity_) & 1 ? kEvenBits : ~kEvenBits;
        const bool cell_row = j < ny_ - 1 && k < nz_ - 1;
        // The tetrahedra each kind of point of the row owns (OwnedTets reads
        // i only as 0, nx - 1, below nx - 1, and its parity).
        std::uint64_t owned_first = 0, owned_last = 0, owned_odd = 0, owned_even = 0;
        if constexpr (!S::kCube) {
            const auto owned = [&](int i) {
                std::uint64_t set = 0;
                for_each_tet(i, j, k, [&](auto t) { set |= std::uint64_t(1) << t; });
                return set;
            };
            owned_first = owned(0), owned_last = owned(nx_ - 1);
            owned_odd = owned((j + k + parity_) & 1 ? 2 : 1), owned_even = owned((j + k + parity_) & 1 ? 1 : 2);
        }
        RowCounts counts;
        for (int w = 1; w + 1 < W; ++w) {
            std::uint64_t in_w[S::kNearCount], exists_w[S::kNearCount];
            const std::uint64_t mixed = near_words(view, w, in_w, exists_w);
            if (!mixed) continue;
            std::uint64_t with_entry = 0;
            for_constants<0, S::kSlots>([&](auto slot) {
                std::uint64_t cut = (in_w[S::kSlotA[slot]] ^ in_w[S::kSlotB[slot]]) & exists_w[S::kSlotA[slot]] &
                                    exists_w[S::kSlotB[slot]] & mixed;
                if constexpr (S::kEvenOnly >> slot & 1u) cut &= ~odd;
                counts.vertices += std::uint32_t(popcount64(cut));
                with_entry |= cut;
            });
            if constexpr (S::kCube) {
                const std::uint64_t cells = cell_row ? mixed & bits_.cell_valid[std::size_t(w)] : 0;
                for (std::uint64_t left = cells; left; left &= left - 1) {
                    const int b = std::countr_zero(left);
                    int index = 0;
                    for_constants<0, 8>([&](auto c) { index |= int(in_w[S::kCornerPoint[c]] >> b & 1u) << c; });
                    const int tris = S::kCubeCases.triangle_count[std::size_t(index)];
                    counts.triangles += std::uint32_t(tris);
                    if (tris) with_entry |= std::uint64_t(1) << b;
                }
            } else {
                // The row's first and last points, and the rest, among the mixed ones.
                const std::uint64_t first = w == 1 ? mixed & 1u : 0u;
                const std::uint64_t last = Bits::pos(nx_ - 1) >> 6 == w ? mixed & std::uint64_t(1) << (Bits::pos(nx_ - 1) & 63) : 0u;
                const std::uint64_t inner = mixed & ~first & ~last;
                for_constants<0, S::kTets>([&](auto t) {
                    const auto has = [&](std::uint64_t set) { return set >> t & 1u ? ~std::uint64_t(0) : 0u; };
                    const std::uint64_t own = (first & has(owned_first)) | (last & has(owned_last)) |
                                              (inner & odd & has(owned_odd)) | (inner & ~odd & has(owned_even));
                    const std::uint64_t v0 = in_w[S::kTetPoint[t][0]], v1 = in_w[S::kTetPoint[t][1]];
                    const std::uint64_t v2 = in_w[S::kTetPoint[t][2]], v3 = in_w[S::kTetPoint[t][3]];
                    const std::uint64_t odd_inside = v0 ^ v1 ^ v2 ^ v3;
                    const std::uint64_t one = odd_inside & own;
                    const std::uint64_t two = ~odd_inside & (v0 | v1 | v2 | v3) & ~(v0 & v1 & v2 & v3) & own;
                    counts.triangles += std::uint32_t(popcount64(one) + 2 * popcount64(two));
                    with_entry |= one | two;
                });
            }
            counts.entries += std::uint32_t(popcount64(with_entry));
        }
        return counts;
    }
    static constexpr std::uint64_t kEvenBits = 0x5555555555555555u;
    // count_row's rule for a tetrahedron's triangles, checked against the table.
    static_assert([] {
        for (int c = 0; c < 16; ++c) {
            const int inside = (c & 1) + (c >> 1 & 1) + (c >> 2 & 1) + (c >> 3 & 1);
            if (tables::kTetTriangleCount[std::size_t(c)] != (inside & 1 ? 1 : inside == 2 ? 2 : 0)) return false;
        }
        return true;
    }());

    // kSlotEnds[end][byte][v]: the slots whose end `end` (0: a, 1: b) is one
    // of the near points set in v, byte `byte` of a near-point mask; so a
    // mask of near points becomes a mask of slots in 4 lookups.
    static constexpr int kNearBytes = (S::kNearCount + 7) / 8;
    using SlotEndTable = std::array<std::array<std::array<std::uint32_t, 256>, kNearBytes>, 2>;
    static constexpr SlotEndTable slot_end_table() {
        SlotEndTable t{};
        for (int s = 0; s < S::kSlots; ++s)
            for (int end = 0; end < 2; ++end) {
                const int n = end ? S::kSlotB[std::size_t(s)] : S::kSlotA[std::size_t(s)];
                for (int v = 0; v < 256; ++v)
                    if (v >> (n & 7) & 1) t[std::size_t(end)][std::size_t(n >> 3)][std::size_t(v)] |= 1u << s;
            }
        return t;
    }
    static constexpr SlotEndTable kSlotEnds = slot_end_table();
    static constexpr std::uint32_t kAllNear = S::kNearCount == 32 ? ~0u : (1u << S::kNearCount) - 1u;

    static std::uint32_t slot_ends(std::uint32_t near, int end) {
        std::uint32_t slots = 0;
        for_constants<0, kNearBytes>([&](auto b) { slots |= kSlotEnds[std::size_t(end)][b][near >> (8 * b) & 255u]; });
        return slots;
    }

    bool has_cell(int i, int j, int k) const { return i < nx_ - 1 && j < ny_ - 1 && k < nz_ - 1; }

    // CellKind::cube: the cell's case, bit c for corner c inside.
    static int cube_case(std::uint32_t inside) {
        int index = 0;  // (unrolled, with no branch: a random field's corners are unpredictable)
        for_constants<0, 8>([&](auto c) { index |= int(inside >> S::kCornerPoint[std::size_t(c)] & 1u) << c; });
        return index;
    }
    template <int T>
    static int tet_case(std::uint32_t inside) {
        constexpr auto& v = S::kTetPoint[std::size_t(T)];
        return int((inside >> v[0] & 1u) | (inside >> v[1] & 1u) << 1 | (inside >> v[2] & 1u) << 2 | (inside >> v[3] & 1u) << 3);
    }

    // CellKind::tetrahedra: fn(t) for each tetrahedron t that point (i, j,
    // k) owns, t a constant, in order: the method's OwnedTets
    // (src/cpu/<method>.hpp), which mirrors reference/<method>.cpp.
    template <class Fn>
    [[gnu::always_inline]] void for_each_tet(int i, int j, int k, Fn&& fn) const {
        OwnedTets<M>::each(PointGrid{{nx_, ny_, nz_}, parity_}, i, j, k, fn);
    }

    std::uint32_t triangle_count(int i, int j, int k, std::uint32_t inside) const {
        if constexpr (S::kCube) {
            return has_cell(i, j, k) ? std::uint32_t(S::kCubeCases.triangle_count[std::size_t(cube_case(inside))]) : 0u;
        } else {
            std::uint32_t count = 0;
            for_each_tet(i, j, k, [&](auto t) { count += std::uint32_t(tables::kTetTriangleCount[std::size_t(tet_case<t>(inside))]); });
            return count;
        }
    }

    // The scan, in place (fewer fresh pages): each row's counts become its
    // first vertex and first triangle.
    // A resident extraction scans its live rows only (the others have no
    // entry) and keeps those with entries, for PASS 2.
    std::pair<std::size_t, std::size_t> scan() {
        std::uint64_t v = 0, t = 0;
        // Row r's counts become its first vertex and first triangle.
        const auto place = [&](std::size_t r) {
            const std::uint32_t vertices = rows_[r].vertex_base;
            const std::uint64_t triangles = rows_[r].triangle_base;
            rows_[r].vertex_base = std::uint32_t(v);
            rows_[r].triangle_base = t;
            v += vertices;
            t += triangles;
            if (v > UINT32_MAX) throw Error("the mesh has more than 2^32 vertices; 32-bit indices cannot hold it");
        };
        if (ranges_) {
            std::vector<std::uint32_t>& filled = workspace_.with_entries;
            filled.clear();
            for (const std::uint32_t r : workspace_.row_set.rows) {
                if (!rows_[r].count) continue;
                filled.push_back(r);
                place(r);
            }
            workspace_.filled.swap(filled);
        } else {
            for (std::size_t r = 0; r < rows(); ++r) place(r);
        }
        return {std::size_t(v), std::size_t(t)};
    }

    // The rows, as (oy + 1) + 3 (oz + 1), whose vertices a point's triangles
    // name: only those are laid out dense (mc and mt: 4 of the 9, CCL: 5).
    static constexpr std::uint32_t owner_rows() {
        std::uint32_t rows = 0;
        auto add = [&](const tables::EdgeRef& ref) { rows |= 1u << ((ref.owner.y + 1) + 3 * (ref.owner.z + 1)); };
        if constexpr (S::kCube)
            for (const tables::EdgeRef& ref : S::kCubeCases.cube_edges) add(ref);
        else
            for (const tables::Tet& t : Rules<M>::tets)
                for (const tables::EdgeRef& ref : t.edge) add(ref);
        return rows;
    }
    static constexpr std::uint32_t kOwnerRows = owner_rows();
    static constexpr std::uint32_t kLaidOutRows = kOwnerRows | 1u << 4;  // and the row's own, for its entries

    Entry* kept_entries(std::uint32_t q) const {
        const Workspace::KeptAt& at = workspace_.kept_at[q];
        return workspace_.kept[at.worker].entries.data() + at.first;
    }

    // Where row y's lines are in the worker's rings, or -1 outside its slab.
    int ring_row(int y, int z, const Worker& w) const {
        const int at = y - w.y0 + 1;
        return unsigned(at) < unsigned(slab_ + 3) ? at + (slab_ + 3) * (z & 3) : -1;
    }

    // The stamp test inline, the computation apart: most lookups hit.
    [[gnu::always_inline]] const EndLine& sample_end(int i, int j, int k, Worker& w) const {
        const std::uint32_t stamp = std::uint32_t(j) + std::uint32_t(ny_) * std::uint32_t(k) + 1u;
        const int at = ring_row(j, k, w);
        EndLine& line = at < 0 ? (w.spare = EndLine{}) : w.samples[std::size_t(at) * std::size_t(nx_) + std::size_t(i)];
        if (line.stamp != stamp) fill_sample(line, stamp, i, j, k);
        return line;
    }
    [[gnu::noinline]] void fill_sample(EndLine& line, std::uint32_t stamp, int i, int j, int k) const {
        line.f = lattice_.sample(i, j, k);
        line.g = lattice_.sample_gradient(i, j, k);
        line.stamp = stamp;
    }

    [[gnu::always_inline]] const EndLine& centre_end(int i, int j, int k, Worker& w) const {  // the centre of cell (i, j, k)
        const std::uint32_t stamp = std::uint32_t(j) + std::uint32_t(ny_ - 1) * std::uint32_t(k) + 1u;
        const int at = ring_row(j, k, w);
        EndLine& line = at < 0 ? (w.spare = EndLine{}) : w.centres[std::size_t(at) * std::size_t(nx_ - 1) + std::size_t(i)];
        if (line.stamp != stamp) fill_centre(line, stamp, i, j, k, w);
        return line;
    }
    // Lattice::value and Lattice::gradient of the centre, written out: the
    // 8 corners in the same order (x fastest), the sums from their first
    // term (lattice_math.h).
    [[gnu::noinline]] void fill_centre(EndLine& line, std::uint32_t stamp, int i, int j, int k, Worker& w) const {
        float f = 0.0f;
        glm::vec3 g(0.0f);
        for_constants<0, 8>([&](auto c) {
            const int a = i + (c & 1), b = j + (c >> 1 & 1), d = k + (c >> 2 & 1);
            if constexpr (c == 0) {
                f = lattice_.sample(a, b, d);
                g = sample_end(a, b, d, w).g;
            } else {
                f = lattice::add_to_mean(f, lattice_.sample(a, b, d));
                g = g + sample_end(a, b, d, w).g;
            }
        });
        constexpr int kCentre = 3;  // odd coordinates
        line.f = lattice::mean_of(f, lattice::support_weight(kCentre));
        line.g = lattice::gradient_mean(g, lattice::support_weight(kCentre));
        line.stamp = stamp;
    }

    // Lattice::value and Lattice::gradient of 2 (i, j, k) + (DX, DY, DZ),
    // through the worker's lines; the offset is a constant, so is its kind.
    template <int DX, int DY, int DZ>
    [[gnu::always_inline]] void end_value(int i, int j, int k, float& f, glm::vec3& g, Worker& w) const {
        constexpr int odd = (DX & 1) + (DY & 1) + (DZ & 1);
        const int x = 2 * i + DX, y = 2 * j + DY, z = 2 * k + DZ;
        if constexpr (odd == 0 || odd == 3) {
            const EndLine& line = odd == 0 ? sample_end(x >> 1, y >> 1, z >> 1, w) : centre_end(x >> 1, y >> 1, z >> 1, w);
            f = line.f;
            g = line.g;
        } else {  // a face centre on the grid's outer faces: few
            f = lattice_.value(x, y, z);
            g = lattice_.gradient_with(x, y, z, [&](int a, int b, int c) { return sample_end(a, b, c, w).g; });
        }
    }

    // PASS 2 (generate): every row writes its vertices and triangles at
    // its own offsets, so the rows may go in any order: slab by slab.
    void generate(Mesh& mesh) {
        const std::size_t slice = std::size_t(nx_) + 2;  // x = -1 .. nx
        const std::size_t slabs = (std::size_t(ny_) + std::size_t(slab_) - 1) / std::size_t(slab_);
        workers_.resize(threads_);
        std::vector<std::uint8_t> ready(threads_, 0);  // each worker's stamps cleared on its first slab of this extraction
        if (ranges_) {
            // The rows with entries by slab, each slab's in row order (k, then j), as below.
            std::vector<std::uint32_t>& first = workspace_.slab_first;
            std::vector<std::uint32_t>& order = workspace_.by_slab;
            first.assign(slabs + 1, 0);
            for (const std::uint32_t r : workspace_.filled) ++first[(r % std::uint32_t(ny_)) / std::uint32_t(slab_) + 1];
            for (std::size_t b = 0; b < slabs; ++b) first[b + 1] += first[b];
            order.resize(workspace_.filled.size());
            std::vector<std::uint32_t> at(first.begin(), first.end() - 1);
            for (const std::uint32_t r : workspace_.filled) order[at[(r % std::uint32_t(ny_)) / std::uint32_t(slab_)]++] = r;
        }
        parallel_for(slabs, 1, pool_, [&](std::size_t begin, std::size_t end, unsigned worker) {
            Worker& w = workers_[worker];
            if (!ready[worker]) {
                ready[worker] = 1;
                // Zeros, read as "none": a fresh ring is untouched zero pages, so
                // a sparse surface faults in only the few pages it uses.
                zero_fill(w.dense, std::size_t(slab_ + 2) * 3 * slice);
                w.slice_row.assign(std::size_t(slab_ + 2) * 3, kNoRow);
                w.entries.resize(std::size_t(slab_ + 2) * 3 * std::size_t(nx_));
                // A line holds a lattice point's value and gradient, which no
                // iso changes, and its stamp names the point: a resident
                // volume's rings stay valid from one extraction to the next
                // while their shape does.
                const std::size_t lines = std::size_t(slab_ + 3) * 4 * std::size_t(nx_);
                if (!ranges_ || w.samples.size() != lines) zero_fill(w.samples, lines);
                const std::size_t centre_lines = std::size_t(slab_ + 3) * 4 * std::size_t(nx_ - 1);
                if (kCentres && (!ranges_ || w.centres.size() != centre_lines)) zero_fill(w.centres, centre_lines);
            }
            for (std::size_t b = begin; b < end; ++b) {
                w.y0 = int(b) * slab_;
                if (ranges_) {
                    for (std::uint32_t q = workspace_.slab_first[b]; q < workspace_.slab_first[b + 1]; ++q) {
                        const std::uint32_t r = workspace_.by_slab[q];
                        generate_row(int(r % std::uint32_t(ny_)), int(r / std::uint32_t(ny_)), r, mesh, w, slice);
                    }
                    continue;
                }
                const int y1 = std::min(ny_, w.y0 + slab_);
                for (int k = 0; k < nz_; ++k)
                    for (int j = w.y0; j < y1; ++j)
                        generate_row(j, k, std::size_t(j) + std::size_t(ny_) * std::size_t(k), mesh, w, slice);
            }
        });
    }

    void generate_row(int j, int k, std::size_t r, Mesh& mesh, Worker& w, std::size_t slice) {
        const std::uint32_t count = rows_[r].count;
        if (!count) return;
        Dense* near[9] = {};
        const Entry* entries = nullptr;
        for (int oz = -1; oz <= 1; ++oz)
            for (int oy = -1; oy <= 1; ++oy) {
                const int y = j + oy, z = k + oz;
                if (!(kLaidOutRows >> ((oy + 1) + 3 * (oz + 1)) & 1u) || y < 0 || y >= ny_ || z < 0 || z >= nz_) continue;
                const std::size_t at = std::size_t((y - w.y0 + 1) + (slab_ + 2) * (z % 3));  // y - y0 + 1 in 0 .. slab + 1
                Dense* d = w.dense.data() + at * slice + 1;  // d[x], x >= -1
                const std::uint32_t q = std::uint32_t(y) + std::uint32_t(ny_) * std::uint32_t(z);
                const std::uint32_t n = rows_[q].count;
                // A resident extraction's PASS 1 kept the row's entries.
                Entry* row_entries = ranges_ && n ? kept_entries(q) : w.entries.data() + at * std::size_t(nx_);
                near[(oy + 1) + 3 * (oz + 1)] = d;
                if (oy == 0 && oz == 0) entries = row_entries;
                if (w.slice_row[at] == q) continue;  // laid out for an earlier row
                w.slice_row[at] = q;
                // Else PASS 1's classification again, where it found entries (it kept only their count).
                if (n && !ranges_) {
                    // PASS 1 counted the row with count_row: the counts must agree, or
                    // the row would write past its share of the mesh.
                    const RowCounts c = classify_row(y, z, row_entries);
                    const RowInfo next = q + 1 < rows() ? rows_[q + 1] : RowInfo{0, std::uint32_t(vertex_total_), triangle_total_};
                    if (c.entries != n || c.vertices != next.vertex_base - rows_[q].vertex_base ||
                        c.triangles != next.triangle_base - rows_[q].triangle_base)
                        throw Error("cpu: PASS 2 classified a row unlike PASS 1 (internal error)");
                }
                const std::uint32_t base = rows_[q].vertex_base;
                for (const Entry *e = row_entries, *e_end = e + n; e != e_end; ++e) d[e->i] = Dense{base + e->vertex, e->cut, q};
            }
        const std::uint32_t row32 = std::uint32_t(r);  // row ids wrap alike in the stamps and here
        glm::vec3* positions = mesh.positions.data();
        glm::vec3* normals = mesh.normals.data();
        std::uint32_t* const first_out = mesh.indices.data();
        Pending pending{0, std::size_t(rows_[r].triangle_base)};  // (an empty run before the row's first point)
        std::uint32_t* out = first_out + 3 * rows_[r].triangle_base;
        for (std::uint32_t e = 0; e < count; ++e) {
            const Entry& p = entries[e];
            const int i = p.i;
            std::size_t v = std::size_t(rows_[r].vertex_base) + p.vertex;
            if (block_) {
                // A point's vertices and triangles are contiguous runs, from
                // v and from out on; the triangles' run ends where the next
                // point's starts (the body below leaves by `continue` too).
                record_triangles(pending, std::size_t(out - first_out) / 3);
                pending = {std::uint32_t(std::size_t(i) + std::size_t(nx_) * r), std::size_t(out - first_out) / 3};
                std::fill_n(block_->vertex_points.begin() + std::ptrdiff_t(v), popcount32(p.cut), pending.point);
            }
            for_constants<0, S::kSlots>([&](auto slot) __attribute__((always_inline)) {  // in slot order, as the reference
                if (!(p.cut >> slot & 1u)) return;
                constexpr tables::Slot s = Rules<M>::slots[std::size_t(slot)];
                float fa, fb;
                glm::vec3 ga, gb;
                end_value<s.a.x, s.a.y, s.a.z>(i, j, k, fa, ga, w);
                end_value<s.b.x, s.b.y, s.b.z>(i, j, k, fb, gb, w);
                lattice_.interpolate_between(2 * i + s.a.x, 2 * j + s.a.y, 2 * k + s.a.z, 2 * i + s.b.x, 2 * j + s.b.y,
                                             2 * k + s.b.z, fa, ga, fb, gb, positions[v], normals[v]);
                ++v;
            });
            if constexpr (M == Method::mc33)
                if (p.cut >> S::kSlots & 1u) mc33_cut::centre(lattice_, Rules<M>::slots, i, j, k, lattice_.iso(), positions[v], normals[v]);
            auto vertex = [&](const tables::EdgeRef& ref) __attribute__((always_inline)) {
                const Dense& d = near[(ref.owner.y + 1) + 3 * (ref.owner.z + 1)][i + ref.owner.x];
                // The row that should have written it: r + owner.y + ny * owner.z.
                const std::uint32_t want = row32 + std::uint32_t(ref.owner.y) + std::uint32_t(ny_) * std::uint32_t(ref.owner.z);
                if (d.row != want || !(d.cut >> ref.slot & 1u))
                    throw Error("cpu: a triangle names a vertex that was not emitted (internal error)");
                return d.first + slots_below(d.cut, ref.slot);
            };
            if constexpr (S::kCube) {
                if (!has_cell(i, j, k)) continue;
                if constexpr (M == Method::mc33)
                    if (const int cell = int(p.inside >> 8) - 1; cell >= 0) {
                        for (int x = 0; x < 3 * mc33::table_triangle_count(cell); ++x)
                            *out++ = vertex(tables::unpack_ref(mc33::table_vertex_ref(cell, x)));
                        continue;
                    }
                // Each edge the case's triangles name is looked up once (its
                // row and slot constants), then its corners are copied: a
                // cell's triangles share edges.
                const CubeCell& cell = kCubeCells[std::size_t(cube_case(p.inside))];
                std::uint32_t at[12];
                for_constants<0, 12>([&](auto e) __attribute__((always_inline)) {
                    if (cell.edges >> e & 1u) at[e] = vertex(S::kCubeCases.cube_edges[std::size_t(e)]);
                });
                for (int q = 0; q < cell.corners; ++q) out[q] = at[cell.edge[std::size_t(q)]];
                out += cell.corners;
            } else {
                // As for a cube: each edge the case names looked up once, its
                // place in the tetrahedron a constant, so its row and slot are.
                for_each_tet(i, j, k, [&](auto t) __attribute__((always_inline)) {
                    const int c = tet_case<t>(p.inside);
                    const int corners = 3 * tables::kTetTriangleCount[std::size_t(c)];
                    if (!corners) return;
                    const std::uint32_t used = kTetEdges[std::size_t(c)];
                    std::uint32_t at[6];
                    // (The tetrahedron named, not captured: GCC 12 crashed on a
                    // captured constexpr reference under -fsanitize=undefined.)
                    for_constants<0, 6>([&](auto e) __attribute__((always_inline)) {
                        if (used >> e & 1u) at[e] = vertex(Rules<M>::tets[std::size_t(decltype(t)::value)].edge[std::size_t(e)]);
                    });
                    for (int x = 0; x < corners; ++x) out[x] = at[tables::kTetTriangleEdges[std::size_t(c)][std::size_t(x)]];
                    out += corners;
                });
            }
        }
        if (block_) record_triangles(pending, std::size_t(out - first_out) / 3);
    }

    // The vertices of slots below `slot` in `cut`: a vertex's offset from
    // its point's first. A table where slots fit a byte (every method
    // but CCL): popcount is a library call without -mpopcnt.
    static constexpr std::array<std::uint8_t, 256> kByteCounts = [] {
        std::array<std::uint8_t, 256> n{};
        for (int v = 1; v < 256; ++v) n[std::size_t(v)] = std::uint8_t(n[std::size_t(v >> 1)] + (v & 1));
        return n;
    }();
    static std::uint32_t slots_below(std::uint32_t cut, int slot) {
        const std::uint32_t below = cut & ((1u << slot) - 1u);
        if constexpr (S::kSlots <= 8) return kByteCounts[below];
        else return std::uint32_t(popcount32(below));
    }

    // A cube case's triangles as the table gives them (corners: 3 per
    // triangle, each an edge), with the edges they name (bit e: edge e).
    struct CubeCell {
        std::uint16_t edges = 0;
        std::uint8_t corners = 0;
        std::array<std::uint8_t, 15> edge{};
    };
    static constexpr std::array<CubeCell, 256> cube_cells() {
        std::array<CubeCell, 256> cells{};
        if constexpr (S::kCube)
            for (std::size_t c = 0; c < 256; ++c) {
                cells[c].corners = std::uint8_t(3 * S::kCubeCases.triangle_count[c]);
                for (int q = 0; q < cells[c].corners; ++q) {
                    const int e = S::kCubeCases.triangle_edges[c][std::size_t(q)];
                    cells[c].edge[std::size_t(q)] = std::uint8_t(e);
                    cells[c].edges = std::uint16_t(cells[c].edges | 1u << e);
                }
            }
        return cells;
    }
    static constexpr std::array<CubeCell, 256> kCubeCells = cube_cells();
    // A tetrahedron case's edges that its triangles name (bit e: edge e).
    static constexpr std::array<std::uint8_t, 16> kTetEdges = [] {
        std::array<std::uint8_t, 16> edges{};
        for (std::size_t c = 0; c < 16; ++c)
            for (int x = 0; x < 3 * tables::kTetTriangleCount[c]; ++x)
                edges[c] = std::uint8_t(edges[c] | 1u << tables::kTetTriangleEdges[c][std::size_t(x)]);
        return edges;
    }();

    // A point whose triangles run from triangle `from` to where the next
    // point's start (extract_block's owners).
    struct Pending {
        std::uint32_t point;
        std::size_t from;
    };
    void record_triangles(const Pending& p, std::size_t end) {
        std::fill(block_->triangle_points.begin() + std::ptrdiff_t(p.from), block_->triangle_points.begin() + std::ptrdiff_t(end), p.point);
    }

    VolumeView volume_;
    float iso_;
    Lattice lattice_;
    Pool& pool_;
    unsigned threads_;
    int nx_, ny_, nz_;
    int parity_;  // the parity of plane 0 in the whole grid (VolumeView::first_plane): mt5 alternates by it
    const WordRanges* ranges_;
    Block* block_;  // null but for extract_block
    Workspace& workspace_;
    Bits& bits_;
    std::size_t chunk_ = 1;
    int slab_ = 1;  // PASS 2's rows in y per slab
    std::size_t vertex_total_ = 0, triangle_total_ = 0;  // the scan's
    HugeVector<RowInfo>& rows_;
    std::vector<Worker>& workers_;  // PASS 1's and PASS 2's per-worker state
};

Mesh run_engine(const VolumeView& volume, float iso, Method method, Pool& pool, PassSeconds* seconds, Workspace& workspace,
               const WordRanges* ranges, std::vector<PlaneOffset>* planes, Block* block = nullptr, std::uint64_t mesh_limit = 0) {
    switch (method) {  // every method of methods.txt (tables.hpp's list)
#define VKISO_RUN(m) \
    case Method::m: return Engine<Method::m>(volume, iso, pool, workspace, ranges, block).run(seconds, planes, mesh_limit);
        VKISO_METHODS(VKISO_RUN)
#undef VKISO_RUN
    }
    throw Error("invalid method");
}

}  // namespace

// The library's one set of input checks (shape, finite samples, the
// bounds that keep the arithmetic finite), shared with every device: the
// shape here, the samples in PASS 0 (which reads them anyway), with
// VolumeView::validate's messages and its order (a bad sample before a bad iso).
static void check_before_pass0(const VolumeView& volume, float iso) {
    volume.validate_shape();
    try {
        validate_iso(iso);
    } catch (const Error&) {
        volume.validate();
        throw;
    }
}

Mesh extract(const VolumeView& volume, float iso, Method method, unsigned threads) {
    return extract(volume, iso, method, threads, nullptr);
}

Mesh extract(const VolumeView& volume, float iso, Method method, unsigned threads, PassSeconds* seconds,
             std::vector<PlaneOffset>* planes, std::uint64_t mesh_limit) {
    return Extractor(threads).extract(volume, iso, method, seconds, planes, mesh_limit);
}

struct Extractor::State {
    Pool pool;  // one set of threads for every pass
    Workspace workspace;
    std::mutex busy;  // extractions take turns with the workspace
    std::size_t keep_bytes;
    State(unsigned threads, std::size_t keep) : pool(thread_count(threads)), keep_bytes(keep) {}
};

Extractor::Extractor(unsigned threads, std::size_t keep_bytes) : state_(std::make_unique<State>(threads, keep_bytes)) {}
Extractor::~Extractor() = default;
Extractor::Extractor(Extractor&&) noexcept = default;
Extractor& Extractor::operator=(Extractor&&) noexcept = default;

Mesh Extractor::extract(const VolumeView& volume, float iso, Method method, PassSeconds* seconds,
                        std::vector<PlaneOffset>* planes, std::uint64_t mesh_limit) {
    const auto start = std::chrono::steady_clock::now();
    check_before_pass0(volume, iso);
    if (seconds) *seconds = {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0, 0};
    const std::lock_guard<std::mutex> lock(state_->busy);
    // Let go of the arrays after a large grid's extraction, or after one
    // that threw (whatever it left half-written is rebuilt anyway).
    struct Trim {
        State& state;
        bool done = false;
        ~Trim() {
            if (!done || state.workspace.bytes() > state.keep_bytes) state.workspace = Workspace{};
        }
    } trim{*state_};
    Mesh mesh = run_engine(volume, iso, method, state_->pool, seconds, state_->workspace, nullptr, planes, nullptr, mesh_limit);
    trim.done = true;
    return mesh;
}

std::size_t Extractor::kept_bytes() const { return state_->workspace.bytes(); }

Mesh extract_block(const VolumeView& volume, float iso, Method method, unsigned threads, Block& block) {
    check_before_pass0(volume, iso);
    if (volume.size() > UINT32_MAX) throw Error("extract_block: a box of more than 2^32 samples (its owners are 32-bit)");
    Workspace workspace;
    Pool pool(thread_count(threads));
    return run_engine(volume, iso, method, pool, nullptr, workspace, nullptr, nullptr, &block);
}

struct ResidentVolume::State {
    VolumeView view;
    WordRanges ranges;
    Workspace workspace;
    std::unique_ptr<Pool> pool;  // its threads, for all of its extractions at one thread count
    std::mutex busy;  // one extraction at a time uses the workspace
};

ResidentVolume::ResidentVolume(const VolumeView& volume, unsigned threads) : state_(std::make_unique<State>()) {
    // VolumeView::validate's checks in the one read of the samples that
    // makes the ranges, as extract() makes them in PASS 0 (a separate
    // validate was a second, single-threaded read: half the cost); where
    // one fails, validate itself throws, with its own message.
    volume.validate_shape();
    state_->view = volume;
    state_->pool = std::make_unique<Pool>(thread_count(threads));
    const WordRanges& ranges = state_->ranges;
    bool bounded = compute_word_ranges(Lattice(volume, 0.0f), *state_->pool, state_->ranges);
    for (int a = 0; a < 3 && bounded; ++a)
        bounded = (double(ranges.hi) - double(ranges.lo)) / double(volume.spacing[a]) <= kMaxGradient;
    if (!bounded) {
        volume.validate();
        throw Error("cpu: the resident volume's checks refused a volume that VolumeView::validate accepts (internal error)");
    }
}

ResidentVolume::~ResidentVolume() = default;
ResidentVolume::ResidentVolume(ResidentVolume&&) noexcept = default;
ResidentVolume& ResidentVolume::operator=(ResidentVolume&&) noexcept = default;

const VolumeView& ResidentVolume::view() const { return state_->view; }

Mesh ResidentVolume::extract(float iso, Method method, unsigned threads, PassSeconds* seconds) const {
    const auto start = std::chrono::steady_clock::now();
    validate_iso(iso);
    const std::lock_guard<std::mutex> lock(state_->busy);
    if (seconds) *seconds = {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0, 0};
    if (state_->pool->size() != thread_count(threads)) state_->pool = std::make_unique<Pool>(thread_count(threads));
    return run_engine(state_->view, iso, method, *state_->pool, seconds, state_->workspace, &state_->ranges, nullptr);
}

}  // namespace vkiso::cpu
