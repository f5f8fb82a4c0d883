// Smoothing: Taubin's lambda|mu (G. Taubin, "A signal processing approach to
// fair surface design", SIGGRAPH 1995) and windowed sinc (G. Taubin, T. Zhang,
// G. Golub, "Optimal surface smoothing as filter design", ECCV 1996), the
// latter as VTK's vtkWindowedSincPolyDataFilter computes it (Hamming window).
//
// Both are Jacobi iterations of the umbrella operator: each vertex's new
// value is computed from the previous iterate only, its neighbours summed in
// increasing index order, so any thread count gives the same bytes.
//
// Grid faces: a vertex on a face of the grid's box (a coordinate equal to
// the face's) is smoothed along its neighbours on the same faces only (the
// rim of a cut surface, as VTK's BoundarySmoothing does along boundary
// edges), and its face coordinates are restored exactly at the end; a vertex
// with no such neighbour stays where it is.
#include "graph.hpp"

#include <core/sinc.hpp>

#include <vkiso/post.hpp>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <string>

namespace vkiso {

namespace {

// Bit 2a (lo) or 2a + 1 (hi) for each face of the box a vertex lies on.
std::vector<std::uint8_t> face_bits(const Mesh& mesh, const GridFaces* faces) {
    std::vector<std::uint8_t> bits(mesh.vertex_count(), 0);
    if (!faces) return bits;
    for (std::size_t v = 0; v < bits.size(); ++v)
        for (int a = 0; a < 3; ++a) {
            if (mesh.positions[v][a] == float(faces->lo[a])) bits[v] |= std::uint8_t(1u << (2 * a));
            if (mesh.positions[v][a] == float(faces->hi[a])) bits[v] |= std::uint8_t(1u << (2 * a + 1));
        }
    return bits;
}

// The neighbours each vertex is smoothed over: all of them, or for a vertex
// on grid faces those on the same faces.
post::Rows smoothing_neighbours(const Mesh& mesh, const std::vector<std::uint8_t>& bits) {
    post::Rows all = post::vertex_neighbours(mesh);
    std::size_t out = 0;
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        const std::size_t b = all.start[v], e = all.start[v + 1];
        all.start[v] = out;
        for (std::size_t i = b; i < e; ++i) {
            const std::uint32_t u = all.items[i];
            if ((bits[u] & bits[v]) == bits[v]) all.items[out++] = u;
        }
    }
    all.start[mesh.vertex_count()] = out;
    all.items.resize(out);
    return all;
}

// The umbrella operator: mean of the neighbours minus the vertex (zero for
// a vertex with none).
inline glm::dvec3 umbrella(const post::Rows& nb, const std::vector<glm::dvec3>& x, std::size_t v) {
    const std::size_t n = nb.size(v);
    if (n == 0) return glm::dvec3(0.0);
    glm::dvec3 sum(0.0);
    for (const std::uint32_t* u = nb.begin(v); u != nb.end(v); ++u) sum += x[*u];
    return sum / double(n) - x[v];
}

// Writes the smoothed positions back: a vertex with no neighbour to smooth
// over keeps its own, and a vertex on grid faces its face coordinates.
void store(Mesh& mesh, const std::vector<glm::dvec3>& x, const glm::dvec3& centre, const post::Rows& nb,
           const std::vector<std::uint8_t>& bits, const GridFaces* faces, unsigned threads) {
    post::parallel_for(x.size(), threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t v = b; v < e; ++v) {
            if (nb.size(v) == 0) continue;
            glm::vec3 p = glm::vec3(x[v] + centre);
            for (int a = 0; a < 3 && bits[v]; ++a) {
                if (bits[v] & (1u << (2 * a))) p[a] = float(faces->lo[a]);
                if (bits[v] & (1u << (2 * a + 1))) p[a] = float(faces->hi[a]);
            }
            mesh.positions[v] = p;
        }
    });
    recompute_normals(mesh, threads);
}

glm::dvec3 box_centre(const Mesh& mesh) {
    if (mesh.positions.empty()) return glm::dvec3(0.0);
    glm::dvec3 lo(mesh.positions[0]), hi(mesh.positions[0]);
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
    return 0.5 * (lo + hi);
}

std::vector<glm::dvec3> about(const Mesh& mesh, const glm::dvec3& centre) {
    std::vector<glm::dvec3> x(mesh.vertex_count());
    for (std::size_t v = 0; v < x.size(); ++v) x[v] = glm::dvec3(mesh.positions[v]) - centre;
    return x;
}

}  // namespace

GridFaces grid_faces(const VolumeView& volume) {
    const glm::vec3 half_steps(float(2 * (volume.nx - 1)), float(2 * (volume.ny - 1)), float(2 * (volume.nz - 1)));
    return {glm::dvec3(volume.origin), glm::dvec3(volume.origin + volume.spacing * (0.5f * half_steps))};
}

double taubin_mu(double lambda, double pass_band) { return 1.0 / (pass_band - 1.0 / lambda); }

void recompute_normals(Mesh& mesh, unsigned threads) {
    post::check_indices(mesh, "recompute_normals");
    const post::Rows around = post::vertex_triangles(mesh);
    mesh.normals.resize(mesh.vertex_count());
    post::parallel_for(mesh.vertex_count(), threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t v = b; v < e; ++v) {
            glm::dvec3 sum(0.0);
            for (const std::uint32_t* t = around.begin(v); t != around.end(v); ++t) {
                const glm::dvec3 p0(mesh.positions[mesh.indices[3 * *t]]);
                const glm::dvec3 p1(mesh.positions[mesh.indices[3 * *t + 1]]);
                const glm::dvec3 p2(mesh.positions[mesh.indices[3 * *t + 2]]);
                sum += glm::cross(p1 - p0, p2 - p0);
            }
            const double len = glm::length(sum);
            mesh.normals[v] = len > 0 ? glm::vec3(sum / len) : glm::vec3(0.0f);
        }
    });
}

void smooth_taubin(Mesh& mesh, const TaubinOptions& o, const GridFaces* faces) {
    if (!(o.lambda > 0 && o.lambda < 1)) throw Error("smooth: lambda " + std::to_string(o.lambda) + " is not in (0, 1)");
    if (!(o.pass_band > 0 && o.pass_band < 1.0 / o.lambda))
        throw Error("smooth: pass band " + std::to_string(o.pass_band) + " is not in (0, 1/lambda)");
    post::check_indices(mesh, "smooth");
    if (o.iterations == 0 || mesh.vertex_count() == 0) return;
    const double mu = taubin_mu(o.lambda, o.pass_band);
    const std::vector<std::uint8_t> bits = face_bits(mesh, faces);
    const post::Rows nb = smoothing_neighbours(mesh, bits);
    const glm::dvec3 centre = box_centre(mesh);
    std::vector<glm::dvec3> x = about(mesh, centre), y(x.size());
    for (unsigned it = 0; it < 2 * o.iterations; ++it) {
        const double factor = it % 2 == 0 ? o.lambda : mu;
        post::parallel_for(x.size(), o.threads, [&](std::size_t b, std::size_t e) {
            for (std::size_t v = b; v < e; ++v) y[v] = x[v] + factor * umbrella(nb, x, v);
        });
        x.swap(y);
    }
    store(mesh, x, centre, nb, bits, faces, o.threads);
}

void smooth_windowed_sinc(Mesh& mesh, const SincOptions& o, const GridFaces* faces) {
    if (!(o.pass_band > 0 && o.pass_band < 2))
        throw Error("smooth_sinc: pass band " + std::to_string(o.pass_band) + " is not in (0, 2)");
    post::check_indices(mesh, "smooth_sinc");
    if (o.iterations == 0 || mesh.vertex_count() == 0) return;
    const std::vector<double> c = sinc_coefficients(o.iterations, o.pass_band);
    const std::vector<std::uint8_t> bits = face_bits(mesh, faces);
    const post::Rows nb = smoothing_neighbours(mesh, bits);
    const glm::dvec3 centre = box_centre(mesh);
    // x0, x1: the last two Chebyshev terms T_{j-2}(M) x, T_{j-1}(M) x with
    // M = I - K/2, K = -umbrella; x3: the sum of c_j T_j(M) x so far.
    std::vector<glm::dvec3> x0 = about(mesh, centre), x1(x0.size()), x2(x0.size()), x3(x0.size());
    post::parallel_for(x0.size(), o.threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t v = b; v < e; ++v) {
            x1[v] = x0[v] + 0.5 * umbrella(nb, x0, v);
            x3[v] = c[0] * x0[v] + c[1] * x1[v];
        }
    });
    for (unsigned j = 2; j <= o.iterations; ++j) {
        post::parallel_for(x0.size(), o.threads, [&](std::size_t b, std::size_t e) {
            for (std::size_t v = b; v < e; ++v) {
                // T_j = 2 M T_{j-1} - T_{j-2}
                x2[v] = 2.0 * x1[v] + umbrella(nb, x1, v) - x0[v];
                x3[v] += c[j] * x2[v];
            }
        });
        x0.swap(x1);
        x1.swap(x2);
    }
    store(mesh, x3, centre, nb, bits, faces, o.threads);
}

}  // namespace vkiso
