// Mesh operations that do not depend on how the mesh was made.
//
// drop_degenerate collapses edges, one at a time, rather than welding every
// pair of vertices that coincide: two sheets of surface that touch at a
// lattice point (a sample equal to the iso) have vertices there that are not
// joined by an edge, and welding them would glue the sheets into edges of
// three or more triangles. An edge whose ends coincide is collapsed only when
// the link condition holds (Dey, Edelsbrunner et al., "Topology preserving
// edge contraction", 1999): the vertices adjacent to both ends are exactly
// the two opposite the edge, and those two are not joined to both ends by
// triangles (a tetrahedron). That keeps a 2-manifold a 2-manifold, and a
// closed one closed; a boundary is handled by a virtual vertex joined to
// every boundary vertex, so a collapse never pinches the boundary either.
#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

namespace vkiso {

namespace {
// Coincidence is exact equality of the position bits: vertices put on the same
// lattice point by samples equal to the iso come out bit-identical.
std::array<std::uint32_t, 3> key_of(const glm::vec3& p) {
    std::array<std::uint32_t, 3> k;
    const glm::vec3 q = p + glm::vec3(0.0f);  // turn -0 into +0 so both spellings merge
    std::memcpy(k.data(), &q.x, 12);
    return k;
}

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint32_t kOmega = kNone - 1;  // the virtual vertex beyond the boundary

class Collapser {
public:
    explicit Collapser(const Mesh& mesh) : idx_(mesh.indices), alive_(mesh.triangle_count(), 1) {
        idx_.resize(3 * mesh.triangle_count());
        for (std::size_t t = 0; t < alive_.size(); ++t) {
            const std::uint32_t* c = &idx_[3 * t];
            if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) alive_[t] = 0;  // already collapsed
        }
    }

    // The live triangles around each vertex that may take part in a collapse.
    void watch(const std::vector<std::uint32_t>& vertices, std::size_t vertex_count) {
        slot_.assign(vertex_count, kNone);
        for (std::uint32_t v : vertices)
            if (slot_[v] == kNone) slot_[v] = std::uint32_t(star_.size()), star_.emplace_back();
        for (std::uint32_t t = 0; t < alive_.size(); ++t)
            if (alive_[t])
                for (int c = 0; c < 3; ++c)
                    if (slot_[idx_[3 * t + c]] != kNone) star_[slot_[idx_[3 * t + c]]].push_back(t);
    }

    // Merges b into a when the link condition holds; a keeps its index.
    bool collapse(std::uint32_t a, std::uint32_t b) {
        std::vector<std::uint32_t>& sa = live_star(a);
        std::vector<std::uint32_t>& sb = live_star(b);
        std::uint32_t shared[2], n_shared = 0, opposite[2];
        for (std::uint32_t t : sa)
            if (has(t, b)) {
                if (n_shared == 2) return false;  // an edge of three or more triangles
                opposite[n_shared] = third(t, a, b);
                shared[n_shared++] = t;
            }
        if (n_shared == 0 || (n_shared == 2 && opposite[0] == opposite[1])) return false;
        bool boundary_a = false, boundary_b = false;
        if (!fan(a, sa, fan_a_, boundary_a) || !fan(b, sb, fan_b_, boundary_b)) return false;
        // The vertices adjacent to both ends, and the edge's own link.
        std::vector<std::uint32_t>& common = common_;
        std::vector<std::uint32_t>& link = link_;
        common.clear();
        for (const auto& neighbour : fan_a_)
            if (neighbour.first != b && uses(fan_b_, neighbour.first) > 0) common.push_back(neighbour.first);
        if (boundary_a && boundary_b) common.push_back(kOmega);
        link.assign(opposite, opposite + n_shared);
        if (n_shared == 1) link.push_back(kOmega);
        std::sort(link.begin(), link.end());  // common is sorted: fan_a_ is, and kOmega is the largest
        if (common != link) return false;
        // No edge in both ends' links: the tetrahedron, or a lone triangle.
        if (n_shared == 2 && triangle_with(sa, opposite[0], opposite[1]) && triangle_with(sb, opposite[0], opposite[1]))
            return false;
        if (n_shared == 1 && uses(fan_a_, opposite[0]) == 1 && uses(fan_b_, opposite[0]) == 1) return false;
        for (std::uint32_t s = 0; s < n_shared; ++s) alive_[shared[s]] = 0;
        for (std::uint32_t t : sb)
            if (alive_[t]) {
                for (int c = 0; c < 3; ++c)
                    if (idx_[3 * t + c] == b) idx_[3 * t + c] = a;
                sa.push_back(t);
            }
        sb.clear();
        return true;
    }

    std::vector<std::uint32_t> idx_;
    std::vector<char> alive_;

private:
    bool has(std::uint32_t t, std::uint32_t v) const {
        return idx_[3 * t] == v || idx_[3 * t + 1] == v || idx_[3 * t + 2] == v;
    }
    std::uint32_t third(std::uint32_t t, std::uint32_t a, std::uint32_t b) const {
        for (int c = 0; c < 3; ++c)
            if (idx_[3 * t + c] != a && idx_[3 * t + c] != b) return idx_[3 * t + c];
        return kNone;
    }
    bool triangle_with(const std::vector<std::uint32_t>& star, std::uint32_t x, std::uint32_t y) const {
        return std::any_of(star.begin(), star.end(), [&](std::uint32_t t) { return has(t, x) && has(t, y); });
    }
    // How many triangles of a fan use the edge to u (the fan is sorted by neighbour).
    static int uses(const std::vector<std::pair<std::uint32_t, int>>& fan, std::uint32_t u) {
        const auto it = std::lower_bound(fan.begin(), fan.end(), u, [](const auto& e, std::uint32_t x) { return e.first < x; });
        return it != fan.end() && it->first == u ? it->second : 0;
    }
    std::vector<std::uint32_t>& live_star(std::uint32_t v) {
        std::vector<std::uint32_t>& s = star_[slot_[v]];
        std::erase_if(s, [&](std::uint32_t t) { return !alive_[t]; });
        return s;
    }
    // v's neighbours and how many of v's triangles use the edge to each; false
    // where v is not a manifold vertex (an edge in three or more triangles).
    bool fan(std::uint32_t v, const std::vector<std::uint32_t>& star, std::vector<std::pair<std::uint32_t, int>>& out,
             bool& boundary) {
        scratch_.clear();
        for (std::uint32_t t : star)
            for (int c = 0; c < 3; ++c)
                if (idx_[3 * t + c] != v) scratch_.push_back(idx_[3 * t + c]);
        std::sort(scratch_.begin(), scratch_.end());
        out.clear();
        for (std::uint32_t u : scratch_)
            if (!out.empty() && out.back().first == u) ++out.back().second;
            else out.emplace_back(u, 1);
        boundary = false;
        for (const auto& [u, n] : out) {
            if (n > 2) return false;
            boundary |= n == 1;
        }
        return true;
    }

    std::vector<std::uint32_t> slot_;                // vertex -> its star, or kNone
    std::vector<std::vector<std::uint32_t>> star_;  // triangles around a watched vertex (dead ones pruned lazily)
    std::vector<std::uint32_t> scratch_, common_, link_;  // reused: no allocation per collapse
    std::vector<std::pair<std::uint32_t, int>> fan_a_, fan_b_;
};
}  // namespace

Mesh drop_degenerate(const Mesh& mesh) {
    // The edges whose ends coincide, lower index first, in index order.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> work;
    for (std::size_t i = 0; i < mesh.triangle_count() * 3; ++i) {
        const std::uint32_t a = mesh.indices[i], b = mesh.indices[i % 3 == 2 ? i - 2 : i + 1];
        if (a != b && key_of(mesh.positions[a]) == key_of(mesh.positions[b])) work.emplace_back(std::min(a, b), std::max(a, b));
    }
    std::sort(work.begin(), work.end());
    work.erase(std::unique(work.begin(), work.end()), work.end());

    Collapser c(mesh);
    std::vector<std::uint32_t> watched;
    for (const auto& [a, b] : work) watched.insert(watched.end(), {a, b});
    c.watch(watched, mesh.vertex_count());
    // Where a vertex went; the lower index survives, so first occurrence order holds.
    std::vector<std::uint32_t> into(mesh.vertex_count());
    for (std::uint32_t v = 0; v < into.size(); ++v) into[v] = v;
    auto find = [&](std::uint32_t v) {
        while (into[v] != v) v = into[v] = into[into[v]];
        return v;
    };
    // A collapse can enable another (a link shrinks), so repeat until none succeeds.
    for (bool progress = true; progress;) {
        progress = false;
        std::erase_if(work, [&](const std::pair<std::uint32_t, std::uint32_t>& e) {
            const std::uint32_t x = find(e.first), y = find(e.second), a = std::min(x, y), b = std::max(x, y);
            if (a == b) return true;
            if (!c.collapse(a, b)) return false;
            into[b] = a;
            progress = true;
            return true;
        });
    }

    Mesh out;
    std::vector<std::uint32_t> renumber(mesh.vertex_count(), kNone);
    for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v)
        if (into[v] == v) {
            renumber[v] = std::uint32_t(out.positions.size());
            out.positions.push_back(mesh.positions[v]);
            if (v < mesh.normals.size()) out.normals.push_back(mesh.normals[v]);
        }
    for (std::size_t t = 0; t < c.alive_.size(); ++t)
        if (c.alive_[t])
            for (int k = 0; k < 3; ++k) out.indices.push_back(renumber[c.idx_[3 * t + k]]);
    return out;
}

}  // namespace vkiso
