#include "labels.hpp"

#include <core/samples.hpp>
#include <core/threads.hpp>
#include <lattice_math.h>
#include <tables/label_cells.hpp>

#include <algorithm>
#include <atomic>
#include <cstring>

namespace vkiso::cpu {

namespace {

using Rank = std::uint32_t;
constexpr std::uint32_t kNextSlab = 0x80000000u;  // an index in the next slab's numbering
constexpr int kNoLabel = -1;

// One label's share of one slab.
struct Part {
    std::vector<glm::vec3> positions, normals;
    std::vector<std::uint32_t> indices;  // kNextSlab marks the next slab's vertices
    std::uint32_t next_vertices = 0;     // counter for the next slab's first plane
};

struct Grid {
    const VolumeView& v;
    std::vector<Rank> rank;     // per point
    std::vector<int> selected;  // per rank: the output slot, or kNoLabel
    std::size_t nx, ny, nz;
    bool shared_faces;

    std::size_t id(std::size_t i, std::size_t j, std::size_t k) const { return i + nx * (j + ny * k); }

    // The gradient of label r's indicator at sample (i, j, k), as
    // reference::Lattice computes it on the indicator volume.
    glm::vec3 gradient(Rank r, std::size_t i, std::size_t j, std::size_t k) const {
        const std::size_t n[3] = {nx, ny, nz}, c[3] = {i, j, k};
        glm::vec3 g;
        for (int a = 0; a < 3; ++a) {
            std::size_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
            if (c[a] > 0) --lo[a];
            if (c[a] + 1 < n[a]) ++hi[a];
            const float step = lattice::derivative_step(v.spacing[a], hi[a] - lo[a] == 2);
            const float flo = rank[id(lo[0], lo[1], lo[2])] == r ? 1.0f : 0.0f;
            const float fhi = rank[id(hi[0], hi[1], hi[2])] == r ? 1.0f : 0.0f;
            g[a] = lattice::derivative(flo, fhi, step);
        }
        return g;
    }
};

// PASS 0: ranks of the samples among `values` (ascending, every value present).
void rank_samples(Grid& g, std::span<const float> values, Pool& pool) {
    g.rank.resize(g.v.size());
    const std::size_t plane = g.nx * g.ny;
    parallel_for(g.nz, 1, pool, [&](std::size_t k0, std::size_t k1) {
        float last = 0.0f;
        Rank last_rank = Rank(std::lower_bound(values.begin(), values.end(), last) - values.begin());
        bool have = false;
        for (std::size_t p = k0 * plane; p < k1 * plane; ++p) {
            const float x = read_sample(g.v, p);
            if (!have || !(x == last)) {
                last = x;
                last_rank = Rank(std::lower_bound(values.begin(), values.end(), x) - values.begin());
                have = true;
            }
            g.rank[p] = last_rank;
        }
    });
}

// A slab's work: cell planes [c0, c1); it owns the vertices of point planes
// [c0, c1), and the last slab also those of the grid's last plane.
class Slab {
public:
    Slab(const Grid& g, std::size_t c0, std::size_t c1, bool last, Part* parts, LabelCounts& counts)
        : g_(g), c0_(c0), c1_(c1), last_(last), parts_(parts), counts_(counts),
          cur_(g.nx * g.ny * 6), next_(g.nx * g.ny * 6) {}

    void run() {
        emit_plane(c0_, cur_, true);
        for (std::size_t k = c0_; k < c1_; ++k) {
            emit_plane(k + 1, next_, k + 1 < c1_ || last_);
            cells(k);
            std::swap(cur_, next_);
        }
    }

private:
    // The vertices of point plane k: each cut x, y and z edge at its points,
    // for the label at either end. Their indices go to `slots`, two a slot
    // (the label of the edge's lower end, then of its upper end).
    void emit_plane(std::size_t k, std::vector<std::uint32_t>& slots, bool own) {
        const std::size_t nx = g_.nx, ny = g_.ny, nz = g_.nz;
        const int fp = int(g_.v.first_plane);
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) {
                const std::size_t p = g_.id(i, j, k);
                const Rank ra = g_.rank[p];
                for (int s = 0; s < 3; ++s) {
                    const std::size_t bi = i + (s == 0), bj = j + (s == 1), bk = k + (s == 2);
                    if (bi >= nx || bj >= ny || bk >= nz) continue;
                    const Rank rb = g_.rank[g_.id(bi, bj, bk)];
                    if (ra == rb) continue;
                    for (int end = 0; end < 2; ++end) {
                        const Rank r = end == 0 ? ra : rb;
                        const int l = g_.selected[r];
                        if (l == kNoLabel) continue;
                        Part& part = parts_[l];
                        std::uint32_t& slot = slots[6 * (i + nx * j) + 2 * std::size_t(s) + std::size_t(end)];
                        if (!own) {
                            slot = kNextSlab | part.next_vertices++;
                            continue;
                        }
                        slot = std::uint32_t(part.positions.size());
                        const float fa = end == 0 ? 1.0f : 0.0f, fb = 1.0f - fa;
                        const float t = lattice::crossing(0.5f, fa, fb);
                        const glm::ivec3 ca(2 * int(i), 2 * int(j), 2 * (int(k) + fp));
                        const glm::ivec3 d(s == 0 ? 2 : 0, s == 1 ? 2 : 0, s == 2 ? 2 : 0);
                        part.positions.push_back(lattice::along_edge(lattice::point_position(g_.v.origin, g_.v.spacing, ca),
                                                                     lattice::point_position(g_.v.origin, g_.v.spacing, ca + d), t));
                        const glm::vec3 n = lattice::along_edge(g_.gradient(r, i, j, k), g_.gradient(r, bi, bj, bk), t);
                        part.normals.push_back(lattice::vertex_normal(n, d, fb > fa));
                    }
                }
            }
    }

    // The triangles of cell plane k, cell by cell, label by label.
    void cells(std::size_t k) {
        const std::size_t nx = g_.nx, ny = g_.ny;
        const std::size_t plane = nx * ny;
        for (std::size_t j = 0; j + 1 < ny; ++j)
            for (std::size_t i = 0; i + 1 < nx; ++i) {
                const std::size_t p = g_.id(i, j, k);
                Rank v[8];
                v[0] = g_.rank[p], v[1] = g_.rank[p + 1], v[2] = g_.rank[p + nx], v[3] = g_.rank[p + nx + 1];
                v[4] = g_.rank[p + plane], v[5] = g_.rank[p + plane + 1], v[6] = g_.rank[p + plane + nx],
                v[7] = g_.rank[p + plane + nx + 1];
                if (v[0] == v[1] && v[0] == v[2] && v[0] == v[3] && v[0] == v[4] && v[0] == v[5] && v[0] == v[6] &&
                    v[0] == v[7])
                    continue;
                Rank distinct[8];
                int n = 0;
                for (int c = 0; c < 8; ++c)
                    if (std::find(distinct, distinct + n, v[c]) == distinct + n) distinct[n++] = v[c];
                if (n == 2) ++counts_.cells_two_values;
                else ++counts_.cells_three_values;
                for (int d = 0; d < n; ++d) {
                    const Rank r = distinct[d];
                    const int l = g_.selected[r];
                    if (l == kNoLabel) continue;
                    const label_cells::Decision decision = label_cells::decide(v, r, g_.shared_faces);
                    if (decision.cut == label_cells::Cut::loops) ++counts_.label_cells_loops;
                    const label_cells::Triangles t = label_cells::triangles(decision);
                    if (t.lower_face_edge) ++counts_.label_cells_lower_face;
                    std::vector<std::uint32_t>& out = parts_[l].indices;
                    for (int e = 0; e < 3 * t.count; ++e) {
                        const tables::EdgeRef& ref = tables::kMcCubeEdges[t.edges[std::size_t(e)]];
                        const std::size_t oi = i + std::size_t(ref.owner.x), oj = j + std::size_t(ref.owner.y);
                        const std::vector<std::uint32_t>& slots = ref.owner.z ? next_ : cur_;
                        const int end = g_.rank[g_.id(oi, oj, k + std::size_t(ref.owner.z))] == r ? 0 : 1;
                        out.push_back(slots[6 * (oi + nx * oj) + 2 * std::size_t(ref.slot) + std::size_t(end)]);
                    }
                }
            }
    }

    const Grid& g_;
    std::size_t c0_, c1_;
    bool last_;
    Part* parts_;
    LabelCounts& counts_;
    std::vector<std::uint32_t> cur_, next_;
};

}  // namespace

std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float> values, std::span<const float> labels,
                                 bool shared_faces, unsigned threads, LabelCounts* counts) {
    Pool pool(thread_count(threads));
    Grid g{volume, {}, {}, volume.nx, volume.ny, volume.nz, shared_faces};
    rank_samples(g, values, pool);
    g.selected.assign(values.size(), kNoLabel);
    for (std::size_t l = 0; l < labels.size(); ++l) {
        const auto it = std::lower_bound(values.begin(), values.end(), labels[l]);
        if (it == values.end() || !(*it == labels[l])) throw Error("extract_labels: label not in the volume");
        g.selected[std::size_t(it - values.begin())] = int(l);
    }

    // PASS 1: slabs of cell planes, a few per thread so the work balances.
    const std::size_t cell_planes = g.nz - 1;
    const std::size_t slabs = std::min<std::size_t>(cell_planes, 4 * std::size_t(pool.size()));
    const std::size_t n_labels = labels.size();
    std::vector<Part> parts(slabs * n_labels);
    std::vector<LabelCounts> slab_counts(slabs);
    parallel_for(slabs, 1, pool, [&](std::size_t s0, std::size_t s1) {
        for (std::size_t s = s0; s < s1; ++s) {
            const std::size_t c0 = cell_planes * s / slabs, c1 = cell_planes * (s + 1) / slabs;
            Slab(g, c0, c1, s + 1 == slabs, &parts[s * n_labels], slab_counts[s]).run();
        }
    });
    if (counts) {
        *counts = {};
        for (const LabelCounts& c : slab_counts) {
            counts->cells_two_values += c.cells_two_values;
            counts->cells_three_values += c.cells_three_values;
            counts->label_cells_loops += c.label_cells_loops;
            counts->label_cells_lower_face += c.label_cells_lower_face;
        }
    }
    g.rank = {};

    // PASS 2: each label's slabs in order.
    std::vector<Mesh> meshes(n_labels);
    parallel_for(n_labels, 1, pool, [&](std::size_t l0, std::size_t l1) {
        for (std::size_t l = l0; l < l1; ++l) {
            std::vector<std::uint64_t> first(slabs + 1, 0);
            std::size_t n_indices = 0;
            for (std::size_t s = 0; s < slabs; ++s) {
                first[s + 1] = first[s] + parts[s * n_labels + l].positions.size();
                n_indices += parts[s * n_labels + l].indices.size();
            }
            if (first[slabs] > UINT32_MAX)
                throw Error("the mesh has more than 2^32 vertices; 32-bit indices cannot hold it");
            Mesh& mesh = meshes[l];
            mesh.positions.reserve(first[slabs]);
            mesh.normals.reserve(first[slabs]);
            mesh.indices.reserve(n_indices);
            for (std::size_t s = 0; s < slabs; ++s) {
                Part& part = parts[s * n_labels + l];
                mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
                mesh.normals.insert(mesh.normals.end(), part.normals.begin(), part.normals.end());
                const std::uint32_t own = std::uint32_t(first[s]);
                const std::uint32_t next = std::uint32_t(first[std::min(s + 1, slabs)]);
                for (const std::uint32_t x : part.indices)
                    mesh.indices.push_back(x & kNextSlab ? next + (x & ~kNextSlab) : own + x);
                part = Part{};
            }
        }
    });
    return meshes;
}

}  // namespace vkiso::cpu
