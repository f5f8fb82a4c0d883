// Hausdorff and RMS distance between surfaces, the way the paper gets them
// from Metro (§3.1, §3.2): "we define a distance between a point p (from
// surface S) and a surface S' as d(p, S') = min ||p - p'||", "d_H(S, S') =
// max d(p, S')" over p from S, and the symmetrical d_SH = max(d_H(S, S'),
// d_H(S', S)). Metro finds the max over a dense set of samples of S; so do we,
// with Metro's sampling (vcglib apps/metro/sampling.h): all vertices, then
// edges, then faces by similar triangles, fractional counts carried over.
#include "measure.hpp"

#include <geometry/triangle_bvh.hpp>

#include <core/threads.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace vkiso::measure {

namespace {

// Where Metro puts the samples of one mesh, decided in one sequential pass
// (the carried remainders make each count depend on the ones before) so the
// sampling itself can then run in parallel and still be the same set.
struct Plan {
    std::vector<std::uint32_t> vertices;                          // referenced ones, ascending
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;   // unique, (low, high)
    std::vector<std::uint32_t> edge_samples;                      // interior points per edge
    std::vector<std::uint32_t> face_steps;                        // similar-triangles grid per face; < 4: none
    double face_density = 0.0;
};

// The number of interior points of the similar-triangles grid with k points
// along an edge: i = 1 .. k-2, j = 1 .. k-2-i.
std::size_t similar_count(std::uint32_t k) { return k < 4 ? 0 : std::size_t(k - 3) * (k - 2) / 2; }

// The most samples one direction may take: 1e9 (minutes of exact distances
// on a few cores), or Metro's default for the mesh where that is more.
constexpr double kMaxSamples = 1e9;

std::string figure(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return text;
}

// Throws vkiso::Error naming `who` when `target` samples of `what` (of area
// `area`) pass `limit`: a density so high that the comparison would not end.
void check_target(double target, double limit, double density, double area, const std::string& who,
                  const std::string& what) {
    if (!(target <= limit))
        throw Error(who + ": samples per area " + figure(density) + " asks for " + figure(target) + " samples of " +
                    what + " (area " + figure(area) + "), more than the " + figure(limit) +
                    " one direction may take (a density of at most " + figure(limit / area) + " here)");
}

Plan make_plan(const Mesh& mesh, double target, double area, double limit, const std::string& who) {
    Plan plan;
    std::vector<char> referenced(mesh.vertex_count(), 0);
    for (std::uint32_t v : mesh.indices) referenced[v] = 1;
    for (std::uint32_t v = 0; v < referenced.size(); ++v)
        if (referenced[v]) plan.vertices.push_back(v);
    double remaining = target - double(plan.vertices.size());
    if (remaining <= 0.0 || !(area > 0.0)) return plan;

    // Edges: sqrt(density) points per unit length, evenly spaced.
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e) {
            std::uint32_t a = mesh.indices[3 * t + e], b = mesh.indices[3 * t + (e + 1) % 3];
            if (a > b) std::swap(a, b);
            plan.edges.emplace_back(a, b);
        }
    std::sort(plan.edges.begin(), plan.edges.end());
    plan.edges.erase(std::unique(plan.edges.begin(), plan.edges.end()), plan.edges.end());
    const double per_length = std::sqrt(remaining / area);
    plan.edge_samples.resize(plan.edges.size());
    double carried = 0.0, edge_total = 0.0;
    for (std::size_t e = 0; e < plan.edges.size(); ++e) {
        const glm::dvec3 a(mesh.positions[plan.edges[e].first]), b(mesh.positions[plan.edges[e].second]);
        carried += glm::length(b - a) * per_length;
        // Long edges around little area (slivers) can ask for more than the
        // target, and more than a count holds.
        if (!(edge_total + carried <= limit) || carried >= 4294967295.0)
            throw Error(who + ": the mesh's edges would take more than " + figure(limit) + " samples (area " +
                        figure(area) + " against edges this long: slivers?)");
        const auto n = std::uint32_t(carried);
        plan.edge_samples[e] = n;
        carried -= n;
        edge_total += n;
    }
    remaining -= edge_total;
    if (remaining <= 0.0) return plan;

    // Faces: the interior points of a grid of triangles similar to the face.
    plan.face_density = remaining / area;
    plan.face_steps.resize(mesh.triangle_count());
    carried = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
            c(mesh.positions[mesh.indices[3 * t + 2]]);
        carried += 0.5 * glm::length(glm::cross(b - a, c - a)) * plan.face_density;
        const auto n = std::size_t(carried);
        std::uint32_t k = 0;
        if (n > 0) k = std::uint32_t((std::sqrt(1.0 + 8.0 * double(n)) + 5.0) / 2.0);
        plan.face_steps[t] = k;
        carried -= double(similar_count(k));
    }
    return plan;
}

// Figures of one chunk of samples, reduced in chunk order so the result does
// not depend on the thread count.
struct Partial {
    double max = 0.0, sum = 0.0, sum2 = 0.0;
    std::size_t vertex = 0, edge = 0, face = 0;
};

// Runs `query(point, hint&) -> distance` on every sample of `plan`.
template <class Query>
OneSided measure_plan(const Mesh& mesh, const Plan& plan, unsigned threads, const std::string& who, const Query& query,
                      const std::function<bool()>& cancelled = {}) {
    const std::size_t nv = plan.vertices.size(), ne = plan.edge_samples.size(), nf = plan.face_steps.size();
    const std::size_t items = nv + ne + nf;
    constexpr std::size_t kChunk = 1024;
    const std::size_t chunks = (items + kChunk - 1) / kChunk;
    std::vector<Partial> partial(chunks);
    std::atomic<std::size_t> next{0};
    // Only the caller's thread asks whether to stop (Python handles signals
    // there); the others see `stop` between chunks.
    std::atomic<bool> stop{false};
    const std::thread::id caller = std::this_thread::get_id();
    auto work = [&] {
        const bool asks = cancelled && std::this_thread::get_id() == caller;
        auto asked = std::chrono::steady_clock::now();
        for (std::size_t c; !stop.load(std::memory_order_relaxed) && (c = next.fetch_add(1)) < chunks;) {
            if (asks && std::chrono::steady_clock::now() - asked > std::chrono::milliseconds(20)) {
                asked = std::chrono::steady_clock::now();
                if (cancelled()) stop.store(true);
            }
            Partial& out = partial[c];
            std::uint32_t hint = 0;
            auto add = [&](const glm::dvec3& p, std::size_t& kind) {
                const double d = query(p, hint);
                out.max = std::max(out.max, d);
                out.sum += d;
                out.sum2 += d * d;
                ++kind;
            };
            for (std::size_t item = c * kChunk; item < std::min(items, (c + 1) * kChunk); ++item) {
                if (item < nv) {
                    add(glm::dvec3(mesh.positions[plan.vertices[item]]), out.vertex);
                } else if (item < nv + ne) {
                    const std::size_t e = item - nv;
                    const glm::dvec3 a(mesh.positions[plan.edges[e].first]), b(mesh.positions[plan.edges[e].second]);
                    const std::uint32_t n = plan.edge_samples[e];
                    for (std::uint32_t i = 1; i <= n; ++i) add(a + (b - a) * (double(i) / double(n + 1)), out.edge);
                } else {
                    const std::size_t t = item - nv - ne;
                    const std::uint32_t k = plan.face_steps[t];
                    if (k < 4) continue;
                    const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
                        c3(mesh.positions[mesh.indices[3 * t + 2]]);
                    const glm::dvec3 u = (b - a) / double(k - 1), v = (c3 - a) / double(k - 1);
                    for (std::uint32_t i = 1; i + 1 < k; ++i)
                        for (std::uint32_t j = 1; j + 1 + i < k; ++j) add(a + double(i) * u + double(j) * v, out.face);
                }
            }
        }
    };
    run_on_threads(threads, who, work);
    if (stop.load()) throw Cancelled();

    OneSided r;
    double sum = 0.0, sum2 = 0.0;
    for (const Partial& p : partial) {
        r.max = std::max(r.max, p.max);
        sum += p.sum;
        sum2 += p.sum2;
        r.vertex_samples += p.vertex;
        r.edge_samples += p.edge;
        r.face_samples += p.face;
    }
    r.samples = r.vertex_samples + r.edge_samples + r.face_samples;
    if (r.samples > 0) {
        r.mean = sum / double(r.samples);
        r.rms = std::sqrt(sum2 / double(r.samples));
    }
    r.samples_per_area = plan.face_density;
    return r;
}

OneSided one_sided(const Mesh& from, const geometry::TriangleBvh& to, double target, double limit, unsigned threads,
                   const std::function<bool()>& cancelled) {
    const Plan plan = make_plan(from, target, surface_area(from), limit, "compare");
    if (cancelled && cancelled()) throw Cancelled();
    return measure_plan(
        from, plan, threads, "compare",
        [&](const glm::dvec3& p, std::uint32_t& hint) {
            const geometry::TriangleBvh::Hit hit = to.nearest(p, hint);
            hint = hit.triangle;
            return std::sqrt(hit.squared_distance);
        },
        cancelled);
}

}  // namespace

Comparison compare(const Mesh& a, const Mesh& b, const Sampling& sampling) {
    if (a.triangle_count() == 0 || b.triangle_count() == 0)
        throw Error(std::string("compare: the ") + (a.triangle_count() == 0 ? "first" : "second") +
                    " mesh has no triangles");
    if (sampling.samples_per_area < 0.0 || !std::isfinite(sampling.samples_per_area))
        throw Error("compare: samples per area must be finite and not negative (0: Metro's default)");
    const unsigned threads = checked_thread_count(sampling.threads, "compare");
    // Metro's default target is 10 samples per face of the larger mesh, the
    // same count both ways; with a density, each way gets density * its area.
    const double default_target = 10.0 * double(std::max(a.triangle_count(), b.triangle_count()));
    const double limit = std::max(kMaxSamples, default_target);
    auto target = [&](const Mesh& m) {
        return sampling.samples_per_area > 0.0 ? sampling.samples_per_area * surface_area(m) : default_target;
    };
    // Both checked before either direction's hours begin.
    check_target(target(a), limit, sampling.samples_per_area, surface_area(a), "compare", "the first mesh");
    check_target(target(b), limit, sampling.samples_per_area, surface_area(b), "compare", "the second mesh");
    // Stages between which `cancelled` is asked: each BVH, each plan, and
    // within each direction's distances.
    const auto ask = [&] {
        if (sampling.cancelled && sampling.cancelled()) throw Cancelled();
    };
    const geometry::TriangleBvh bvh_a(a);
    ask();
    const geometry::TriangleBvh bvh_b(b);
    ask();
    Comparison c;
    c.forward = one_sided(a, bvh_b, target(a), limit, threads, sampling.cancelled);
    c.backward = one_sided(b, bvh_a, target(b), limit, threads, sampling.cancelled);
    c.hausdorff = std::max(c.forward.max, c.backward.max);
    return c;
}

OneSided distance_to(const Mesh& mesh, const DistanceFn& distance, double samples_per_area, unsigned threads) {
    if (mesh.triangle_count() == 0) throw Error("distance to the object: the mesh has no triangles");
    if (samples_per_area < 0.0 || !std::isfinite(samples_per_area))
        throw Error("distance to the object: samples per area must be finite and not negative (0: Metro's default)");
    const std::string who = "distance to the object";
    const unsigned n_threads = checked_thread_count(threads, who);
    const double area = surface_area(mesh);
    const double default_target = 10.0 * double(mesh.triangle_count()), limit = std::max(kMaxSamples, default_target);
    const double target = samples_per_area > 0.0 ? samples_per_area * area : default_target;
    check_target(target, limit, samples_per_area, area, who, "the mesh");
    const Plan plan = make_plan(mesh, target, area, limit, who);
    return measure_plan(mesh, plan, n_threads, who,
                        [&](const glm::dvec3& p, std::uint32_t&) { return std::abs(distance(p)); });
}

}  // namespace vkiso::measure
