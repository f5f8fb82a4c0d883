// The fast CPU path's driver: PASS 0 (bits), PASS 1 (classify rows), one
// scan over rows, PASS 2 (generate). See cpu.hpp for what each pass does.
#include "cpu.hpp"

#include "bits.hpp"
#include "lattice.hpp"
#include "memory.hpp"
#include "scheme.hpp"
#include "threads.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace vkiso::cpu {

namespace {

// A grid point of a row where something happens: the slots it cuts (bit s:
// slot s) and the inside bits of its near points, with the row-local id of
// its first vertex.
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

// fn(std::integral_constant<int, First + t>{}) for t = 0 .. Count - 1, in
// order: table indices become constants, so each bit position and table row
// is folded at compile time instead of loaded per point.
template <int First, int Count, class Fn>
inline void for_constants(Fn&& fn) {
    [&]<int... T>(std::integer_sequence<int, T...>) { (fn(std::integral_constant<int, First + T>{}), ...); }(
        std::make_integer_sequence<int, Count>{});
}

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
            const int y = j + p.sy, z = k + p.sz;
            const BitRows* rows = nullptr;
            std::size_t row = 0;
            const std::uint64_t* v = b.cell_valid.data();
            const bool cell_y = y >= 0 && y < b.ny - 1, cell_z = z >= 0 && z < b.nz - 1;
            switch (p.kind) {
                case Kind::sample:
                    if (y >= 0 && y < b.ny && z >= 0 && z < b.nz) rows = &b.sample, row = std::size_t(y + b.ny * z);
                    v = b.sample_valid.data();
                    break;
                case Kind::centre:
                    if (cell_y && cell_z) rows = &b.centre, row = std::size_t(y + (b.ny - 1) * z);
                    break;
                case Kind::xface:
                    if (cell_y && cell_z) rows = &b.xface, row = std::size_t(y + (b.ny - 1) * z);
                    v = b.xface_valid.data();
                    break;
                case Kind::yface:
                    if ((y == 0 || y == b.ny - 1) && cell_z) rows = &b.yface, row = std::size_t((y == 0 ? 0 : 1) * (b.nz - 1) + z);
                    break;
                case Kind::zface:
                    if ((z == 0 || z == b.nz - 1) && cell_y) rows = &b.zface, row = std::size_t((z == 0 ? 0 : 1) * (b.ny - 1) + y);
                    break;
            }
            bits[n] = rows ? &rows->bits[row * W] : nullptr;
            valid[n] = v;
            if (rows) flags |= rows->flags[row];
        }
    }
};

// The bits of x + shift for the 64 x of data word w.
inline std::uint64_t shifted(const std::uint64_t* row, int w, int shift) {
    if (shift == 0) return row[w];
    if (shift > 0) return row[w] >> 1 | row[w + 1] << 63;
    return row[w] << 1 | row[w - 1] >> 63;
}

template <Method M>
class Engine {
    using S = Scheme<M>;
    static constexpr bool kCentres = M == Method::ccl;  // vertices on edges to centres

public:
    Engine(const Volume& volume, float iso, unsigned threads)
        : volume_(volume),
          iso_(iso),
          lattice_(volume, iso), threads_(thread_count(threads)), nx_(int(volume.nx)), ny_(int(volume.ny)), nz_(int(volume.nz)) {}

    Mesh run(PassSeconds* seconds) {
        using Clock = std::chrono::steady_clock;
        const auto t0 = Clock::now();
        // PASS 0 makes Volume::validate's sample checks; where one fails,
        // validate itself throws, with its own message.
        if (!compute_bits(lattice_, M == Method::ccl, threads_, bits_) || !gradients_bounded()) {
            volume_.validate();
            throw Error("cpu: PASS 0 refused a volume that Volume::validate accepts (internal error)");
        }
        const auto t1 = Clock::now();
        classify();
        const auto [vertices, triangles] = scan();
        const auto t2 = Clock::now();
        Mesh mesh;
        resize_huge_parallel(mesh.positions, vertices, threads_);
        resize_huge_parallel(mesh.normals, vertices, threads_);
        resize_huge_parallel(mesh.indices, 3 * triangles, threads_);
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

    // Volume::validate's last check, on the range PASS 0 found.
    bool gradients_bounded() const {
        const double range = double(bits_.hi) - double(bits_.lo);
        for (int a = 0; a < 3; ++a)
            if (!(range / double(volume_.spacing[a]) <= kMaxGradient)) return false;
        return true;
    }

    // Where a worker's rows put their entries: blocks that are never moved
    // or copied (a row has at most nx entries, so it fits in what is left
    // of a block or in a fresh one), left uninitialised until written.
    struct EntryBlocks {
        std::vector<std::unique_ptr<Entry[]>> blocks;
        Entry* at = nullptr;
        Entry* end = nullptr;

        Entry* room_for(std::size_t n) {
            if (std::size_t(end - at) < n) {
                const std::size_t size = std::max<std::size_t>(4 * n, std::size_t(1) << 20);
                blocks.emplace_back(new Entry[size]);  // default-initialised: not touched
                at = blocks.back().get();
                end = at + size;
                advise_huge_pages(at, size * sizeof(Entry));
            }
            return at;
        }
    };

    // PASS 1 (classify): the entries of every row, each worker writing into
    // its own blocks; a row's entries are consecutive.
    void classify() {
        const std::size_t n = rows();
        chunk_ = n / 1024 + 1;
        worker_entries_.clear();
        worker_entries_.resize(threads_);
        entries_.assign(n, nullptr);
        row_count_.assign(n, 0);
        row_vertices_.assign(n, 0);
        row_triangles_.assign(n, 0);
        parallel_for(n, chunk_, threads_, [&](std::size_t begin, std::size_t end, unsigned worker) {
            EntryBlocks& out = worker_entries_[worker];
            for (std::size_t r = begin; r < end; ++r) {
                Entry* first = out.room_for(std::size_t(nx_));
                entries_[r] = first;
                out.at = classify_row(int(r % std::size_t(ny_)), int(r / std::size_t(ny_)), r, first);
                row_count_[r] = std::uint32_t(out.at - first);
            }
        });
    }

    // Writes the row's entries from `out` on; returns their end.
    Entry* classify_row(int j, int k, std::size_t r, Entry* out) {
        const RowView<M> view(bits_, j, k);
        if (view.flags != (kAnyIn | kAnyOut)) return out;  // every near point on one side
        const int W = bits_.words;
        std::uint32_t vertices = 0, triangles = 0;
        for (int w = 1; w + 1 < W; ++w) {
            std::uint64_t any = 0, all = ~std::uint64_t(0);
            for (int n = 0; n < S::kNearCount; ++n) {
                if (!view.bits[n]) continue;
                const int sx = S::kNear.point[n].sx;
                const std::uint64_t bits = shifted(view.bits[n], w, sx), valid = shifted(view.valid[n], w, sx);
                any |= bits & valid;
                all &= bits | ~valid;
            }
            for (std::uint64_t mixed = any & ~all & bits_.sample_valid[std::size_t(w)]; mixed; mixed &= mixed - 1) {
                const int i = 64 * (w - 1) + std::countr_zero(mixed);
                std::uint32_t exists = 0, inside = 0;
                for_constants<0, S::kNearCount>([&](auto n) {
                    if (!view.bits[n]) return;
                    const int x = i + S::kNear.point[n].sx;
                    if (!Bits::bit(view.valid[n], x)) return;
                    exists |= 1u << n;
                    if (Bits::bit(view.bits[n], x)) inside |= 1u << n;
                });
                std::uint32_t cut = 0;
                const std::uint32_t slots = ((i + j + k) & 1) == 0 ? ~0u : ~S::kEvenOnly;
                for_constants<0, S::kSlots>([&](auto s) {
                    constexpr int a = S::kSlotA[std::size_t(s)], b = S::kSlotB[std::size_t(s)];
                    cut |= (exists >> a & exists >> b & (inside >> a ^ inside >> b) & 1u) << s;
                });
                cut &= slots;
                const std::uint32_t tris = triangle_count(i, j, k, inside);
                if (!cut && !tris) continue;
                *out++ = Entry{i, cut, inside, vertices};
                vertices += std::uint32_t(popcount32(cut));
                triangles += tris;
            }
        }
        row_vertices_[r] = vertices;
        row_triangles_[r] = triangles;
        return out;
    }

    bool has_cell(int i, int j, int k) const { return i < nx_ - 1 && j < ny_ - 1 && k < nz_ - 1; }

    static int mc_case(std::uint32_t inside) {
        int index = 0;
        for (int c = 0; c < 8; ++c)
            if (inside >> S::kCornerPoint[std::size_t(c)] & 1u) index |= 1 << c;
        return index;
    }
    template <int T>
    static int tet_case(std::uint32_t inside) {
        constexpr auto& v = S::kTetPoint[std::size_t(T)];
        return int((inside >> v[0] & 1u) | (inside >> v[1] & 1u) << 1 | (inside >> v[2] & 1u) << 2 | (inside >> v[3] & 1u) << 3);
    }

    // fn(t) for each tetrahedron t that point (i, j, k) owns, t a constant,
    // in order: mirrors mt5_tets, mt6_tets and ccl_tets.
    template <class Fn>
    void for_each_tet(int i, int j, int k, Fn&& fn) const {
        if constexpr (M == Method::mt5) {
            if (!has_cell(i, j, k)) return;
            if ((i + j + k) & 1) for_constants<tables::kMt5TetsPerCell, tables::kMt5TetsPerCell>(fn);
            else for_constants<0, tables::kMt5TetsPerCell>(fn);
        } else if constexpr (M == Method::mt6) {
            if (has_cell(i, j, k)) for_constants<0, int(tables::kMt6Tets.size())>(fn);
        } else if constexpr (M == Method::ccl) {
            const int p[3] = {i, j, k}, n[3] = {nx_, ny_, nz_};
            for_constants<0, 3>([&](auto a) {
                constexpr int u = (a + 1) % 3, v = (a + 2) % 3, per = tables::kCclTetsPerFace;
                if (p[u] >= n[u] - 1 || p[v] >= n[v] - 1) return;  // no face here
                if (p[a] == 0) for_constants<(a * 3 + 1) * per, per>(fn);  // low outer face
                else if (p[a] == n[a] - 1) for_constants<(a * 3 + 2) * per, per>(fn);  // high outer face
                else for_constants<(a * 3) * per, per>(fn);
            });
        }
    }

    std::uint32_t triangle_count(int i, int j, int k, std::uint32_t inside) const {
        if constexpr (S::kMc) {
            return has_cell(i, j, k) ? std::uint32_t(tables::kMcTriangleCount[std::size_t(mc_case(inside))]) : 0u;
        } else {
            std::uint32_t count = 0;
            for_each_tet(i, j, k, [&](auto t) { count += std::uint32_t(tables::kTetTriangleCount[std::size_t(tet_case<t>(inside))]); });
            return count;
        }
    }

    // The scan: each row's first vertex and first triangle.
    std::pair<std::size_t, std::size_t> scan() {
        const std::size_t n = rows();
        row_vertex_base_.assign(n, 0);
        row_triangle_base_.assign(n, 0);
        std::uint64_t v = 0, t = 0;
        for (std::size_t r = 0; r < n; ++r) {
            row_vertex_base_[r] = std::uint32_t(v);
            row_triangle_base_[r] = t;
            v += row_vertices_[r];
            t += row_triangles_[r];
            if (v > UINT32_MAX) throw Error("the mesh has more than 2^32 vertices; 32-bit indices cannot hold it");
        }
        return {std::size_t(v), std::size_t(t)};
    }

    // A near row's vertices, dense in x for PASS 2's lookups: the first
    // vertex id and the cut slots of every point with an entry, and which
    // row wrote them (a slice is reused without clearing).
    struct Dense {
        std::uint32_t first;
        std::uint32_t cut;
        std::uint32_t row;
    };
    static constexpr std::uint32_t kNoRow = UINT32_MAX;

    // The rows, as (oy + 1) + 3 (oz + 1), whose vertices a point's triangles
    // name: only those are laid out dense (mc and mt: 4 of the 9, CCL: 5).
    static constexpr std::uint32_t owner_rows() {
        std::uint32_t rows = 0;
        auto add = [&](const tables::EdgeRef& ref) { rows |= 1u << ((ref.owner.y + 1) + 3 * (ref.owner.z + 1)); };
        if constexpr (S::kMc)
            for (const tables::EdgeRef& ref : tables::kMcCubeEdges) add(ref);
        else
            for (const tables::Tet& t : Rules<M>::tets)
                for (const tables::EdgeRef& ref : t.edge) add(ref);
        return rows;
    }
    static constexpr std::uint32_t kOwnerRows = owner_rows();

    // The value and gradient of a lattice point that vertices end on. A
    // sample ends up to 6 edges (CCL: 14), a CCL centre 14, and each centre's
    // gradient sums 8 samples' gradients: each is computed once per visit,
    // not once per edge.
    struct EndLine {
        glm::vec3 g{0.0f};
        float f = 0;
        std::uint32_t row = kNoRow;  // the row (y + ny z, cells: y + (ny - 1) z) it holds
    };
    // Per worker: 16 rows of samples (and of cell centres), by (y & 3) +
    // 4 (z & 3). The ends of one row's vertices span at most 4 consecutive
    // rows in y and in z (CCL: cells j - 1 .. j + 1, samples j - 1 .. j + 2),
    // so they never evict each other, and the next row finds most of its ends
    // already there. A row stamp tells a stale line from a fresh one.
    struct Worker {
        std::vector<Dense> dense;                  // 9 slices of nx + 2, by (y % 3) + 3 (z % 3)
        std::array<std::uint32_t, 9> slice_row{};  // the row each slice holds in full
        std::vector<EndLine> samples, centres;
    };

    const EndLine& sample_end(int i, int j, int k, Worker& w) const {
        const std::uint32_t row = std::uint32_t(j) + std::uint32_t(ny_) * std::uint32_t(k);
        EndLine& line = w.samples[std::size_t((j & 3) + 4 * (k & 3)) * std::size_t(nx_) + std::size_t(i)];
        if (line.row != row) {
            line.f = lattice_.sample(i, j, k);
            line.g = lattice_.sample_gradient(i, j, k);
            line.row = row;
        }
        return line;
    }

    const EndLine& centre_end(int i, int j, int k, Worker& w) const {  // the centre of cell (i, j, k)
        const std::uint32_t row = std::uint32_t(j) + std::uint32_t(ny_ - 1) * std::uint32_t(k);
        EndLine& line = w.centres[std::size_t((j & 3) + 4 * (k & 3)) * std::size_t(nx_ - 1) + std::size_t(i)];
        if (line.row != row) {
            const int x = 2 * i + 1, y = 2 * j + 1, z = 2 * k + 1;
            line.f = lattice_.value(x, y, z);
            line.g = lattice_.gradient_with(x, y, z, [&](int a, int b, int c) { return sample_end(a, b, c, w).g; });
            line.row = row;
        }
        return line;
    }

    // Lattice::value and Lattice::gradient of (x, y, z), through the worker's lines.
    void end_value(int x, int y, int z, float& f, glm::vec3& g, Worker& w) const {
        const int odd = (x & 1) + (y & 1) + (z & 1);
        if (odd == 0 || odd == 3) {
            const EndLine& line = odd == 0 ? sample_end(x >> 1, y >> 1, z >> 1, w) : centre_end(x >> 1, y >> 1, z >> 1, w);
            f = line.f;
            g = line.g;
        } else {  // a face centre on the grid's outer faces: few
            f = lattice_.value(x, y, z);
            g = lattice_.gradient_with(x, y, z, [&](int a, int b, int c) { return sample_end(a, b, c, w).g; });
        }
    }

    // PASS 2 (generate): every row writes its vertices and triangles.
    void generate(Mesh& mesh) {
        const std::size_t n = rows();
        const std::size_t slice = std::size_t(nx_) + 2;  // x = -1 .. nx
        workers_.assign(threads_, {});
        parallel_for(n, chunk_, threads_, [&](std::size_t begin, std::size_t end, unsigned worker) {
            Worker& w = workers_[worker];
            if (w.dense.empty()) {
                w.dense.assign(9 * slice, Dense{0, 0, kNoRow});
                w.slice_row.fill(kNoRow);
                w.samples.resize(16 * std::size_t(nx_));
                if (kCentres) w.centres.resize(16 * std::size_t(nx_ - 1));
            }
            for (std::size_t r = begin; r < end; ++r)
                generate_row(int(r % std::size_t(ny_)), int(r / std::size_t(ny_)), r, mesh, w, slice);
        });
    }

    void generate_row(int j, int k, std::size_t r, Mesh& mesh, Worker& w, std::size_t slice) {
        const Entry* entries = entries_[r];
        const std::uint32_t count = row_count_[r];
        if (!count) return;
        Dense* near[9] = {};
        for (int oz = -1; oz <= 1; ++oz)
            for (int oy = -1; oy <= 1; ++oy) {
                const int y = j + oy, z = k + oz;
                if (!(kOwnerRows >> ((oy + 1) + 3 * (oz + 1)) & 1u) || y < 0 || y >= ny_ || z < 0 || z >= nz_) continue;
                const int at = y % 3 + 3 * (z % 3);
                Dense* d = w.dense.data() + std::size_t(at) * slice + 1;  // d[x], x >= -1
                near[(oy + 1) + 3 * (oz + 1)] = d;
                const std::uint32_t q = std::uint32_t(y) + std::uint32_t(ny_) * std::uint32_t(z);
                if (w.slice_row[std::size_t(at)] == q) continue;  // laid out for an earlier row
                w.slice_row[std::size_t(at)] = q;
                const std::uint32_t base = row_vertex_base_[q];
                for (const Entry *e = entries_[q], *e_end = e + row_count_[q]; e != e_end; ++e)
                    d[e->i] = Dense{base + e->vertex, e->cut, q};
            }
        const std::uint32_t row32 = std::uint32_t(r);  // row ids wrap alike in the stamps and here
        glm::vec3* positions = mesh.positions.data();
        glm::vec3* normals = mesh.normals.data();
        std::uint32_t* out = mesh.indices.data() + 3 * row_triangle_base_[r];
        for (std::uint32_t e = 0; e < count; ++e) {
            const Entry& p = entries[e];
            const int i = p.i;
            std::size_t v = std::size_t(row_vertex_base_[r]) + p.vertex;
            for (std::uint32_t left = p.cut; left; left &= left - 1) {
                const tables::Slot& s = Rules<M>::slots[std::size_t(std::countr_zero(left))];
                const int ax = 2 * i + s.a.x, ay = 2 * j + s.a.y, az = 2 * k + s.a.z;
                const int bx = 2 * i + s.b.x, by = 2 * j + s.b.y, bz = 2 * k + s.b.z;
                lattice_.interpolate_with(ax, ay, az, bx, by, bz, positions[v], normals[v],
                                          [&](int x, int y, int z, float& f, glm::vec3& g) { end_value(x, y, z, f, g, w); });
                ++v;
            }
            auto vertex = [&](const tables::EdgeRef& ref) {
                const Dense& d = near[(ref.owner.y + 1) + 3 * (ref.owner.z + 1)][i + ref.owner.x];
                // The row that should have written it: r + owner.y + ny * owner.z.
                const std::uint32_t want = row32 + std::uint32_t(ref.owner.y) + std::uint32_t(ny_) * std::uint32_t(ref.owner.z);
                if (d.row != want || !(d.cut >> ref.slot & 1u))
                    throw Error("cpu: a triangle names a vertex that was not emitted (internal error)");
                return d.first + std::uint32_t(popcount32(d.cut & ((1u << ref.slot) - 1u)));
            };
            if constexpr (S::kMc) {
                if (!has_cell(i, j, k)) continue;
                const int c = mc_case(p.inside);
                for (int q = 0; q < 3 * tables::kMcTriangleCount[std::size_t(c)]; ++q)
                    *out++ = vertex(tables::kMcCubeEdges[std::size_t(tables::kMcTriangleEdges[std::size_t(c)][std::size_t(q)])]);
            } else {
                for_each_tet(i, j, k, [&](auto t) {
                    const int c = tet_case<t>(p.inside);
                    constexpr const tables::Tet& tet = Rules<M>::tets[std::size_t(t)];
                    for (int x = 0; x < 3 * tables::kTetTriangleCount[std::size_t(c)]; ++x)
                        *out++ = vertex(tet.edge[std::size_t(tables::kTetTriangleEdges[std::size_t(c)][std::size_t(x)])]);
                });
            }
        }
    }

    const Volume& volume_;
    float iso_;
    Lattice lattice_;
    unsigned threads_;
    int nx_, ny_, nz_;
    Bits bits_;
    std::size_t chunk_ = 1;
    std::vector<EntryBlocks> worker_entries_;
    std::vector<std::uint32_t> row_count_, row_vertices_, row_triangles_, row_vertex_base_;
    std::vector<std::uint64_t> row_triangle_base_;
    std::vector<const Entry*> entries_;
    std::vector<Worker> workers_;  // PASS 2's per-worker state
};

}  // namespace

Mesh extract(const Volume& volume, float iso, Method method, unsigned threads) {
    return extract(volume, iso, method, threads, nullptr);
}

Mesh extract(const Volume& volume, float iso, Method method, unsigned threads, PassSeconds* seconds) {
    const auto start = std::chrono::steady_clock::now();
    // The library's one set of input checks (shape, finite samples, the
    // bounds that keep the arithmetic finite), shared with every device:
    // the shape here, the samples in PASS 0 (which reads them anyway), with
    // Volume::validate's messages and its order (a bad sample before a bad iso).
    volume.validate_shape();
    try {
        validate_iso(iso);
    } catch (const Error&) {
        volume.validate();
        throw;
    }
    if (seconds) *seconds = {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0, 0};
    switch (method) {
        case Method::mc: return Engine<Method::mc>(volume, iso, threads).run(seconds);
        case Method::mt5: return Engine<Method::mt5>(volume, iso, threads).run(seconds);
        case Method::mt6: return Engine<Method::mt6>(volume, iso, threads).run(seconds);
        case Method::ccl: return Engine<Method::ccl>(volume, iso, threads).run(seconds);
    }
    throw Error("invalid method");
}

}  // namespace vkiso::cpu
