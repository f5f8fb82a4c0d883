// Decimation and render-ready order (issue 30), and the CLI's steps after
// extracting: what is kept, the error reached against the distance measured
// (vkiso compare's), the same bytes from the CLI and the library and from
// two processes, and clear errors for bad flags.
#include "cli_runner.hpp"
#include "mesh_checks.hpp"

#include <geometry/triangle_bvh.hpp>
#include <io/mesh/mesh_readers.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>
#include <vkiso/post.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <tuple>

namespace vkiso {
namespace {

using test::run_cli;

const char* const kObjects[] = {"sphere", "noisedsph", "cube", "csph", "torus", "sombrero"};

// The boundary edges of a mesh, as pairs of positions (a decimated mesh
// renumbers its vertices).
std::set<std::array<float, 6>> boundary(const Mesh& m) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t a = m.indices[3 * t + c], b = m.indices[3 * t + (c + 1) % 3];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    std::set<std::array<float, 6>> out;
    for (const auto& [e, n] : uses)
        if (n == 1) {
            glm::vec3 p = m.positions[e.first], q = m.positions[e.second];
            if (std::tie(q.x, q.y, q.z) < std::tie(p.x, p.y, p.z)) std::swap(p, q);
            out.insert({p.x, p.y, p.z, q.x, q.y, q.z});
        }
    return out;
}

TEST(PostDecimate, ReachesTheRatioKeepsClosedMeshesClosedAndTheRimInPlace) {
    for (const char* name : kObjects)
        for (Method method : {Method::mc, Method::mt6, Method::ccl}) {
            const Volume v = objects::sample_object(objects::parse_object(name), {64, 64, 64});
            // Zero-area triangles on coincident vertices (ccl on the cube:
            // samples equal to the iso) stop meshopt_simplify short of the
            // ratio; drop_degenerate first, as --drop-degenerate does.
            const Mesh extracted = reference::extract(v, 0.0f, method);
            const bool degenerate = measure::counts(extracted).triangles_nondegenerate < extracted.triangle_count();
            const Mesh in = degenerate ? drop_degenerate(extracted) : extracted;
            DecimateInfo info;
            const Mesh out = decimate(in, DecimateOptions{0.25}, &info);
            SCOPED_TRACE(std::string(name) + " " + std::string(method_name(method)));
            EXPECT_EQ(info.triangles_before, in.triangle_count());
            EXPECT_EQ(info.triangles_after, out.triangle_count());
            EXPECT_LE(out.triangle_count(), in.triangle_count() / 4 + 1);
            const measure::EdgeCounts e0 = measure::edge_counts(in), e1 = measure::edge_counts(out);
            // Closed stays closed, oriented stays oriented; the rim on the
            // grid box (the open edges) is the same edges, bit for bit.
            EXPECT_EQ(e1.misoriented, 0u);
            EXPECT_EQ(boundary(out), boundary(in));
            if (e0.boundary == 0) {
                EXPECT_EQ(e1.boundary, 0u);
            }
            // Every vertex kept is a vertex of the input, with its normal.
            std::set<std::array<float, 6>> vertices;
            for (std::size_t i = 0; i < in.vertex_count(); ++i)
                vertices.insert({in.positions[i].x, in.positions[i].y, in.positions[i].z, in.normals[i].x, in.normals[i].y, in.normals[i].z});
            for (std::size_t i = 0; i < out.vertex_count(); ++i)
                EXPECT_TRUE(vertices.count({out.positions[i].x, out.positions[i].y, out.positions[i].z, out.normals[i].x,
                                            out.normals[i].y, out.normals[i].z}));
            // Compacted: every vertex used.
            std::vector<char> used(out.vertex_count(), 0);
            for (std::uint32_t i : out.indices) used[i] = 1;
            EXPECT_TRUE(std::all_of(used.begin(), used.end(), [](char u) { return u; }));
            // Non-manifold edges: meshopt_simplify 0.18 does not promise
            // none, and neither do we (docs/postprocess.md lists them); a
            // guard at 3 % of the edges catches a change of behaviour.
            std::printf("%s %s: %zu -> %zu triangles, %zu non-manifold edges of %zu\n", name,
                        std::string(method_name(method)).c_str(), in.triangle_count(), out.triangle_count(), e1.nonmanifold, e1.edges);
            EXPECT_LE(e1.nonmanifold, e1.edges * 3 / 100);
        }
}

TEST(PostDecimate, Ch2KeepsItsRimItsOrientationAndItsClosedParts) {
    const Volume v = io::read_volume("/usr/share/mricron/templates/ch2.nii.gz");
    const Mesh in = extract(v, ExtractOptions{Method::mc, 49.5f, "cpu"});
    DecimateInfo info;
    const Mesh out = decimate(in, DecimateOptions{0.1}, &info);
    const measure::EdgeCounts e0 = measure::edge_counts(in), e1 = measure::edge_counts(out);
    std::printf("ch2 mc: %zu -> %zu triangles, error reached %.4f mm, boundary edges %zu -> %zu, non-manifold %zu -> %zu\n",
                in.triangle_count(), out.triangle_count(), info.error, e0.boundary, e1.boundary, e0.nonmanifold, e1.nonmanifold);
    EXPECT_LE(out.triangle_count(), in.triangle_count() / 10 + 1);
    EXPECT_EQ(boundary(out), boundary(in));
    EXPECT_EQ(e1.misoriented, 0u);
    EXPECT_LE(e1.nonmanifold, e1.edges / 100);
    // Closed against the grid box as before: the volume is measured, and near the input's.
    const measure::Box box = measure::grid_box(v);
    const bool corner = v.at(v.nx - 1, v.ny - 1, v.nz - 1) < 49.5f;
    const double v0 = measure::enclosed_volume(in, box, corner), v1 = measure::enclosed_volume(out, box, corner);
    EXPECT_NEAR(v1, v0, 0.005 * v0);
}

// meshoptimizer's error is the root of a weighted mean of squared distances
// to the planes merged into a vertex: an RMS figure, not a bound on the
// Hausdorff distance. What holds, measured as vkiso compare measures: the
// RMS distance both ways is within it, and the Hausdorff distance within
// 5 times it (docs/postprocess.md has the figures).
TEST(PostDecimate, TheRmsDistanceToTheInputIsWithinTheErrorReached) {
    for (const char* name : {"sphere", "csph", "torus", "sombrero"})
        for (Method method : {Method::mc, Method::ccl}) {
            const Volume v = objects::sample_object(objects::parse_object(name), {64, 64, 64});
            const Mesh in = reference::extract(v, 0.0f, method);
            DecimateInfo info;
            const Mesh out = decimate(in, DecimateOptions{0.1}, &info);
            const measure::Comparison c = measure::compare(in, out);
            std::printf("%s %s: error reached %.4f, RMS %.4f / %.4f, Hausdorff %.4f (%.2fx)\n", name,
                        std::string(method_name(method)).c_str(), info.error, c.forward.rms, c.backward.rms, c.hausdorff,
                        c.hausdorff / info.error);
            EXPECT_LE(c.forward.rms, info.error) << name;
            EXPECT_LE(c.backward.rms, info.error) << name;
            EXPECT_LE(c.hausdorff, 5 * info.error) << name;
        }
}

// The mean and the longest edge of a mesh's triangles.
std::pair<double, double> edge_lengths(const Mesh& m) {
    double sum = 0, longest = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e) {
            const double l = glm::length(m.positions[m.indices[3 * t + e]] - m.positions[m.indices[3 * t + (e + 1) % 3]]);
            sum += l;
            longest = std::max(longest, l);
        }
    return {sum / double(3 * m.triangle_count()), longest};
}

// Where a bound is asked, every input vertex ends within it of the result,
// so every input point within it plus the farthest a point of a triangle
// lies from the triangle's nearest corner (at most the longest edge / sqrt 3).
// The largest exact distance from an input vertex to the result.
double farthest_input_vertex(const Mesh& in, const Mesh& out) {
    const geometry::TriangleBvh bvh(out);
    double worst = 0;
    std::uint32_t hint = 0;
    for (std::uint32_t i : in.indices) {
        const geometry::TriangleBvh::Hit h = bvh.nearest(glm::dvec3(in.positions[i]), hint);
        hint = h.triangle;
        worst = std::max(worst, std::sqrt(h.squared_distance));
    }
    return worst;
}

TEST(PostDecimate, TheInputStaysWithinTheDeviationAsked) {
    for (const char* name : kObjects)
        for (Method method : {Method::mc, Method::ccl}) {
            const Volume v = objects::sample_object(objects::parse_object(name), {64, 64, 64});
            const Mesh extracted = reference::extract(v, 0.0f, method);
            const bool degenerate = measure::counts(extracted).triangles_nondegenerate < extracted.triangle_count();
            const Mesh in = degenerate ? drop_degenerate(extracted) : extracted;
            const auto [mean, longest] = edge_lengths(in);
            DecimateOptions o{0.1};
            o.max_deviation = 0.5 * mean;
            DecimateInfo info;
            const Mesh out = decimate(in, o, &info);
            const measure::Comparison c = measure::compare(in, out);
            std::printf("%s %s: bound %.4f, %zu -> %zu triangles in %u passes, %zu vertices locked; input to result %.4f, back %.4f\n",
                        name, std::string(method_name(method)).c_str(), o.max_deviation, in.triangle_count(),
                        out.triangle_count(), info.passes, info.locked_vertices, c.forward.max, c.backward.max);
            SCOPED_TRACE(std::string(name) + " " + std::string(method_name(method)));
            EXPECT_TRUE(info.deviation_met);
            EXPECT_DOUBLE_EQ(info.max_deviation, o.max_deviation);
            EXPECT_LE(c.forward.max, o.max_deviation + longest / std::sqrt(3.0));
            // What the bound costs: on the noised sphere, most of the ratio
            // (its bumps are higher than half an edge); elsewhere, little.
            if (std::string(name) != "noisedsph") {
                EXPECT_LE(out.triangle_count(), in.triangle_count() / 10 + in.triangle_count() / 100);
            } else {
                EXPECT_LT(out.triangle_count(), in.triangle_count());
            }
        }
}

// A mesh of 131,072 triangles or more is simplified in pieces, then whole:
// the bound still holds for every input vertex (its exact distance), and the
// mesh is the same bytes on any number of threads.
TEST(PostDecimate, InPiecesEveryVertexStaysWithinTheBoundOnAnyThreadCount) {
    // A gyroid (a period of 24 cells) on 96^3, roughened so that the bound
    // needs locks: about 230,000 triangles.
    Volume v;
    v.nx = v.ny = v.nz = 96;
    v.samples.resize(v.nx * v.ny * v.nz);
    const double k = 2 * 3.14159265358979 / 24;
    for (std::size_t z = 0; z < v.nz; ++z)
        for (std::size_t y = 0; y < v.ny; ++y)
            for (std::size_t x = 0; x < v.nx; ++x)
                v.samples[(z * v.ny + y) * v.nx + x] =
                    float(std::sin(k * x) * std::cos(k * y) + std::sin(k * y) * std::cos(k * z) +
                          std::sin(k * z) * std::cos(k * x) + 0.15 * std::sin(1.7 * x + 2.3 * y + 0.9 * z));
    const Mesh in = reference::extract(v, 0.0f, Method::mc);
    ASSERT_GE(in.triangle_count(), 131072u);
    DecimateOptions o{0.25};
    o.max_deviation = 0.5 * edge_lengths(in).first;
    std::vector<Mesh> outs;
    for (unsigned threads : {1u, 3u}) {
        o.threads = threads;
        DecimateInfo info;
        outs.push_back(decimate(in, o, &info));
        EXPECT_GE(info.pieces, 2u);
        EXPECT_TRUE(info.deviation_met);
        EXPECT_LT(outs.back().triangle_count(), in.triangle_count());
    }
    EXPECT_EQ(outs[0].positions, outs[1].positions);
    EXPECT_EQ(outs[0].indices, outs[1].indices);
    const double worst = farthest_input_vertex(in, outs[0]);
    std::printf("gyroid 96^3 mc in pieces: %zu -> %zu triangles; farthest input vertex %.4f (bound %.4f)\n",
                in.triangle_count(), outs[0].triangle_count(), worst, o.max_deviation);
    EXPECT_LE(worst, o.max_deviation);
}

// The issue-30 chain on ch2 (largest component, 20 windowed-sinc
// iterations, a tenth of the triangles) with the default bound, the mesh's
// mean edge: it holds, in the world's units, and the ratio is reached.
TEST(PostDecimate, Ch2SmoothedKeepsEveryVertexWithinTheMeanEdge) {
    const Volume v = io::read_volume("/usr/share/mricron/templates/ch2.nii.gz");
    PostOptions p;
    p.largest = true;
    p.smooth_sinc = 20;
    const Mesh in = post_process(extract(v, ExtractOptions{Method::mc, 49.5f, "cpu"}), p);
    const double scale = 2.0;  // as if the mesh were in half-millimetres: the bound is in the world's units
    DecimateOptions o{0.1};
    o.unit_scale = scale;
    DecimateInfo info;
    const Mesh out = decimate(in, o, &info);
    const double mean = edge_lengths(in).first;
    EXPECT_TRUE(info.deviation_met);
    EXPECT_NEAR(info.max_deviation, mean * scale, 1e-9 * mean);
    EXPECT_LE(out.triangle_count(), in.triangle_count() / 10 + in.triangle_count() / 100);
    const double worst = farthest_input_vertex(in, out);
    std::printf("ch2 smoothed: %zu -> %zu triangles in %u passes, %zu vertices locked; farthest input vertex %.4f (bound %.4f)\n",
                in.triangle_count(), out.triangle_count(), info.passes, info.locked_vertices, worst, mean);
    EXPECT_LE(worst, mean);
    // Without it, meshopt's error alone lets the fissure's floor recede.
    o.max_deviation = 0;
    DecimateInfo off;
    decimate(in, o, &off);
    EXPECT_EQ(off.pieces, 16u);  // 1.3 M triangles: in pieces, then whole, one simplification each
    EXPECT_EQ(off.passes, 2u);
    EXPECT_EQ(off.locked_vertices, 0u);
    EXPECT_EQ(off.max_deviation, 0.0);
}

TEST(PostDecimate, MaxErrorStopsAtTheErrorInTheCallersUnits) {
    const Volume v = objects::sample_object(objects::parse_object("torus"), {64, 64, 64});
    const Mesh in = reference::extract(v, 0.0f, Method::mc);
    std::size_t last = in.triangle_count() + 1;
    for (double e : {0.01, 0.05, 0.2}) {
        DecimateInfo info;
        const Mesh out = decimate(in, DecimateOptions{1.0, e}, &info);
        EXPECT_LE(info.error, e * (1 + 1e-6));
        EXPECT_LT(out.triangle_count(), last);  // a larger error allows fewer triangles
        last = out.triangle_count();
        // In other units (the mesh in mm, the error in cm): the same triangles.
        DecimateInfo scaled;
        const Mesh same = decimate(in, DecimateOptions{1.0, e / 10, 0.1}, &scaled);
        EXPECT_EQ(same, out);
        EXPECT_NEAR(scaled.error, info.error / 10, 1e-9);
    }
    EXPECT_THROW(decimate(in, DecimateOptions{0.0}), Error);
    EXPECT_THROW(decimate(in, DecimateOptions{1.5}), Error);
    EXPECT_THROW(decimate(in, DecimateOptions{0.5, -1}), Error);
    for (double d : {-2.0, -0.5, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
        DecimateOptions o{0.5};
        o.max_deviation = d;
        EXPECT_THROW(decimate(in, o), Error) << d;
    }
}

TEST(PostOptimize, KeepsTheTrianglesAndLowersTheCacheMisses) {
    const Volume v = objects::sample_object(objects::parse_object("torus"), {96, 96, 96});
    const Mesh in = reference::extract(v, 0.0f, Method::mt6);
    OptimizeInfo info;
    const Mesh out = optimize_for_rendering(in, &info);
    std::printf("ACMR %.3f -> %.3f, ATVR %.3f -> %.3f\n", info.before.acmr, info.after.acmr, info.before.atvr, info.after.atvr);
    EXPECT_LT(info.after.acmr, info.before.acmr);
    EXPECT_LE(info.after.atvr, info.before.atvr);
    EXPECT_EQ(info.after.acmr, vertex_cache_figures(out).acmr);
    // The same triangles (as corner triples, each from its smallest corner), the same vertices.
    auto triangles = [](const Mesh& m) {
        std::multiset<std::array<float, 9>> s;
        for (std::size_t t = 0; t < m.triangle_count(); ++t) {
            std::array<glm::vec3, 3> c;
            for (int k = 0; k < 3; ++k) c[k] = m.positions[m.indices[3 * t + k]];
            int first = 0;
            for (int k = 1; k < 3; ++k)
                if (std::tie(c[k].x, c[k].y, c[k].z) < std::tie(c[first].x, c[first].y, c[first].z)) first = k;
            std::array<float, 9> key;
            for (int k = 0; k < 3; ++k)
                for (int a = 0; a < 3; ++a) key[3 * k + a] = c[(first + k) % 3][a];
            s.insert(key);
        }
        return s;
    };
    EXPECT_EQ(triangles(out), triangles(in));
    EXPECT_EQ(out.vertex_count(), in.vertex_count());
}

// ---- The CLI -----------------------------------------------------------------

const char* const kSteps = "--largest --min-component 10 --smooth-sinc 12 --decimate 0.3 --optimize";

TEST(PostCli, SameBytesFromTheCliAndTheLibrary) {
    const auto dir = test::scratch_dir("post-cli-library");
    const test::CliResult r = run_cli(std::string("extract --object noisedsph --method mc --device cpu -q --json ") + kSteps +
                                      " -o " + (dir / "a.ply").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Mesh from_cli = io::read_mesh(dir / "a.ply");
    const Volume v = objects::sample_object(objects::parse_object("noisedsph"), {64, 64, 64});
    PostOptions o;
    o.largest = true;
    o.min_component = 10;
    o.smooth_sinc = 12;
    o.decimate = 0.3;
    o.optimize = true;
    const GridFaces faces = grid_faces(v);
    PostInfo info;
    const Mesh from_library = post_process(extract(v, ExtractOptions{Method::mc, 0.0f, "cpu"}), o, &faces, &info);
    EXPECT_EQ(from_cli, from_library);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["post"]["order"], nlohmann::json({"components", "smooth", "decimate", "optimize"}));
    EXPECT_EQ(j["triangles"], from_library.triangle_count());
    EXPECT_EQ(j["post"]["decimate"]["error"].get<double>(), info.decimation.error);
    EXPECT_EQ(j["post"]["optimize"]["acmr_after"].get<double>(), info.optimization.after.acmr);
    EXPECT_LT(j["post"]["optimize"]["acmr_after"].get<double>(), j["post"]["optimize"]["acmr_before"].get<double>());
    EXPECT_EQ(j["post"]["components"]["after"], 1);
    EXPECT_TRUE(j["volume_below_iso"].is_number());
}

TEST(PostCli, SameBytesTwiceFromTwoProcesses) {
    const auto dir = test::scratch_dir("post-cli-twice");
    for (const char* method : {"mc", "ccl"})
        for (const char* steps : {kSteps, "--fill-cavities --smooth 8 --max-error 0.05"}) {
            for (const char* out : {"1.ply", "2.ply"}) {
                const test::CliResult r = run_cli(std::string("extract --object noisedsph --device cpu -q --method ") + method +
                                                  " " + steps + " -o " + (dir / out).string());
                ASSERT_EQ(r.exit_code, 0) << r.err;
            }
            auto bytes = [](const std::filesystem::path& p) {
                std::ifstream f(p, std::ios::binary);
                return std::string(std::istreambuf_iterator<char>(f), {});
            };
            EXPECT_EQ(bytes(dir / "1.ply"), bytes(dir / "2.ply")) << method << " " << steps;
            EXPECT_GT(bytes(dir / "1.ply").size(), 1000u);
        }
}

TEST(PostCli, LavapipeGivesTheCpusBytes) {
    // The steps run on the host; lavapipe's mesh is the CPU's, so the file is too.
    const auto dir = test::scratch_dir("post-cli-lavapipe");
    for (const char* device : {"cpu", "lavapipe"}) {
        const test::CliResult r = run_cli(std::string("extract --object noisedsph --method mt6 -q --device ") + device + " " +
                                          kSteps + " -o " + (dir / (std::string(device) + ".ply")).string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    EXPECT_EQ(io::read_mesh(dir / "cpu.ply"), io::read_mesh(dir / "lavapipe.ply"));
}

TEST(PostCli, BadFlagsAreAClearErrorNamingTheFlag) {
    const auto dir = test::scratch_dir("post-cli-bad");
    const std::pair<const char*, const char*> cases[] = {
        {"--decimate 0", "--decimate"},          {"--decimate 1.5", "--decimate"},
        {"--decimate x", "--decimate"},          {"--decimate nan", "--decimate"},
        {"--smooth -1", "--smooth"},             {"--smooth 0", "--smooth"},
        {"--smooth 2.5", "--smooth"},            {"--smooth 99999999", "--smooth"},
        {"--smooth-sinc 10:2", "--smooth-sinc"}, {"--smooth-sinc 10:0", "--smooth-sinc"},
        {"--smooth-sinc :0.1", "--smooth-sinc"}, {"--smooth-sinc 10:", "--smooth-sinc"},
        {"--max-error 0", "--max-error"},        {"--max-error -1", "--max-error"},
        {"--min-component 0", "--min-component"}, {"--smooth 3 --smooth-sinc 3", "--smooth-sinc"},
        {"--quantize", "--quantize"},
        {"--decimate 0.5 --max-deviation 0", "--max-deviation"}, {"--decimate 0.5 --max-deviation -1", "--max-deviation"},
        {"--decimate 0.5 --max-deviation inf", "--max-deviation"}, {"--decimate 0.5 --max-deviation x", "--max-deviation"},
        {"--max-deviation 1", "--max-deviation"},
    };
    for (const auto& [flags, name] : cases) {
        const test::CliResult r = run_cli(std::string("extract --object sphere --grid 16 --device cpu -q ") + flags + " -o " +
                                          (dir / "x.ply").string());
        EXPECT_NE(r.exit_code, 0) << flags;
        EXPECT_LT(r.exit_code, 128) << flags << ": no crash";
        EXPECT_TRUE(test::one_line(r.err)) << flags << ": " << r.err;
        EXPECT_NE(r.err.find(name), std::string::npos) << flags << ": " << r.err;
        EXPECT_FALSE(std::filesystem::exists(dir / "x.ply")) << flags;
    }
}

}  // namespace
}  // namespace vkiso
