// Label maps (issue 28): discrete Marching Cubes, one closed surface per
// label, neighbours' shared faces exact, the fast CPU path the reference's
// bytes, the label syntax and the refusals of the command line.
#include "cli_runner.hpp"
#include "label_fixtures.hpp"
#include "mesh_checks.hpp"

#include <cpu/labels.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <reference/labels.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <tables/label_cells.hpp>
#include <vkiso/vkiso.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

namespace vkiso {
namespace {

std::size_t voxels_of(const Volume& v, float label) {
    std::size_t n = 0;
    for (std::size_t p = 0; p < v.size(); ++p) n += v.at(p % v.nx, p / v.nx % v.ny, p / v.nx / v.ny) == label;
    return n;
}

// The directed boundary edges of a set of triangles on cube edges.
std::set<std::pair<int, int>> boundary(const std::uint8_t* edges, int count) {
    std::set<std::pair<int, int>> directed;
    for (int t = 0; t < count; ++t)
        for (int s = 0; s < 3; ++s) {
            const std::pair<int, int> e{edges[3 * t + s], edges[3 * t + (s + 1) % 3]};
            if (!directed.erase({e.second, e.first})) directed.insert(e);
        }
    return directed;
}

TEST(LabelCells, LoopsOfTheFaceCutsAreTheTableCasesBoundariesWithAsManyTriangles) {
    for (int index = 1; index < 255; ++index) {
        const label_cells::Triangles table = label_cells::table_case(index, false);
        const label_cells::Triangles loops = label_cells::loop_fans(index, 0);
        EXPECT_EQ(loops.count, table.count) << "case " << index;
        EXPECT_EQ(boundary(loops.edges.data(), loops.count), boundary(table.edges.data(), table.count)) << "case " << index;
        // Joining every face is the complement's case, turned.
        const label_cells::Triangles turned = label_cells::table_case(255 - index, true);
        const label_cells::Triangles joined = label_cells::loop_fans(index, 63);
        EXPECT_EQ(joined.count, turned.count) << "case " << index;
        EXPECT_EQ(boundary(joined.edges.data(), joined.count), boundary(turned.edges.data(), turned.count))
            << "case " << index;
    }
}

// No triangulation a cell can take has an inner edge along a face of the
// cube that the neighbour's might run too (that edge would be in four
// triangles): the table's cases, turned or not, have none at all; the loops
// of every way of cutting a case's ambiguous faces none along the cell's lower
// faces (x, y, z = 0) but where no triangulation avoids one, which the cut
// says (lower_face_edge): 54 of the 254 x 64 ways, all of case 22 and its
// likes (three corners around an outside one, whose ambiguous faces are the
// three around that corner).
TEST(LabelCells, NoInnerEdgeRunsAlongAFace) {
    int forced = 0;
    auto inner_on_face = [](const label_cells::Triangles& t, int faces) {
        std::map<std::pair<int, int>, int> uses;
        for (int x = 0; x < t.count; ++x)
            for (int s = 0; s < 3; ++s) {
                const int a = t.edges[std::size_t(3 * x + s)], b = t.edges[std::size_t(3 * x + (s + 1) % 3)];
                ++uses[{std::min(a, b), std::max(a, b)}];
            }
        for (const auto& [e, n] : uses)
            if (n == 2 && (label_cells::shared_faces_of(e.first, e.second) & faces)) return true;
        return false;
    };
    for (int index = 1; index < 255; ++index) {
        EXPECT_FALSE(inner_on_face(label_cells::table_case(index, false), 63)) << "case " << index;
        EXPECT_FALSE(inner_on_face(label_cells::table_case(index, true), 63)) << "case " << index;
        for (int joined = 0; joined < 64; ++joined) {
            const label_cells::Triangles t = label_cells::loop_fans(index, joined);
            EXPECT_EQ(inner_on_face(t, label_cells::kLowerFaces), t.lower_face_edge) << "case " << index << " joined " << joined;
            forced += t.lower_face_edge;
        }
    }
    EXPECT_EQ(forced, 54);
}

// Every label's mesh closed and consistently oriented, the fast path's bytes
// the reference's at any thread count, and the enclosed volume near the
// voxel count.
void check_volume(const Volume& v, const char* what) {
    const std::vector<float> values = values_of(v);
    std::vector<float> labels;
    for (float x : values)
        if (x != 0) labels.push_back(x);
    const std::vector<Mesh> ref = reference::extract_labels(v, labels, true);
    for (unsigned threads : {1u, 3u, 8u}) {
        const std::vector<Mesh> fast = cpu::extract_labels(v, values, labels, true, threads);
        ASSERT_EQ(fast.size(), ref.size());
        for (std::size_t l = 0; l < labels.size(); ++l)
            EXPECT_TRUE(test::same_bytes(fast[l], ref[l])) << what << " label " << labels[l] << ", " << threads << " threads";
    }
    // Closed and consistently oriented; 2-manifold but where a loop had to run
    // an inner edge along a lower face (counted; see label_cells.hpp), whose
    // neighbour may run it too: at most one non-manifold edge each.
    cpu::LabelCounts counts;
    cpu::extract_labels(v, values, labels, true, 2, &counts);
    std::size_t nonmanifold = 0;
    for (std::size_t l = 0; l < labels.size(); ++l) {
        const measure::EdgeCounts edges = measure::edge_counts(ref[l]);
        EXPECT_EQ(edges.boundary, 0u) << what << " label " << labels[l];
        EXPECT_EQ(edges.misoriented, 0u) << what << " label " << labels[l];
        nonmanifold += edges.nonmanifold;
        if (counts.label_cells_lower_face == 0) {
            EXPECT_EQ(test::watertight_problem(ref[l]), "") << what << " label " << labels[l];
        }
        for (const glm::vec3& n : ref[l].normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-6f);
        // The surface keeps every voxel of the label, less the corners it
        // cuts: within half a voxel of the surface, so the volume differs from
        // the voxel count by less than half the area.
        const measure::EnclosedSide side = measure::enclosed_side(ref[l]);
        EXPECT_TRUE(side.above_iso) << what << " label " << labels[l];
        const double voxels = double(voxels_of(v, labels[l]));
        EXPECT_LT(voxels - side.volume, 0.5 * measure::surface_area(ref[l])) << what << " label " << labels[l];
    }
    EXPECT_LE(nonmanifold, counts.label_cells_lower_face) << what;
    if (counts.label_cells_lower_face)
        std::printf("%s: %llu label cells with an inner edge along a lower face, %zu non-manifold edges\n", what,
                    (unsigned long long)counts.label_cells_lower_face, nonmanifold);
    // VTK's rule (every label its own case) is closed too.
    const std::vector<Mesh> own = cpu::extract_labels(v, values, labels, false, 2);
    const std::vector<Mesh> own_ref = reference::extract_labels(v, labels, false);
    for (std::size_t l = 0; l < labels.size(); ++l) {
        EXPECT_TRUE(test::same_bytes(own[l], own_ref[l])) << what << " label " << labels[l];
        EXPECT_EQ(test::watertight_problem(own[l]), "") << what << " label " << labels[l] << " (own cases)";
    }
}

TEST(Labels, TwoTouchingBoxesAreClosedAndTheFastPathIsTheReference) { check_volume(two_boxes(), "two boxes"); }
TEST(Labels, ThreeWedgesAreClosedAndTheFastPathIsTheReference) { check_volume(three_wedges(), "three wedges"); }
TEST(Labels, RandomLabelsAreClosedAndTheFastPathIsTheReference) {
    for (std::uint32_t seed : {1u, 2u, 3u}) check_volume(random_labels(seed), "random labels");
    for (std::uint32_t seed = 10; seed < 40; ++seed) check_volume(random_labels(seed, 2 + int(seed % 8)), "random labels");
    check_volume(random_labels(4, 2), "random labels 1-2");
}

// A box of a x b x c samples gives the box [-0.5, n - 0.5] per axis less its
// 12 edges' chamfers (a right triangle of legs 1/2, 1/8 per unit length over
// the n - 1 cells along the edge and half a cell past each end) and the
// corners' further cut: exact on the flat faces.
TEST(Labels, BoxVolumeIsItsVoxelsLessTheChamfers) {
    const Volume v = label_map(12, 10, 9, [](int i, int j, int k) {
        return i >= 2 && i < 9 && j >= 2 && j < 7 && k >= 2 && k < 6 ? 9 : 0;
    });
    const auto meshes = extract_labels(v);
    ASSERT_EQ(meshes.size(), 1u);
    const double voxels = 7 * 5 * 4;
    const double volume = measure::enclosed_side(meshes.at(9)).volume;
    EXPECT_LT(voxels - volume, 4 * (7 + 5 + 4) / 8.0);
    EXPECT_GT(voxels - volume, 4 * (7 + 5 + 4 - 6) / 8.0);
}

// Where a cell's corners hold exactly two labels, both take their triangles
// from one case: the larger label's triangles there are the smaller's, the
// same positions wound the other way. Walks both meshes cell by cell (each
// cell's share is as many triangles as the rule gives it there).
void check_shared_faces(const Volume& v, float a, float b, const char* what) {
    const auto meshes = extract_labels(v, {{std::int64_t(a), std::int64_t(b)}});
    const Mesh& ma = meshes.at(std::int64_t(a));
    const Mesh& mb = meshes.at(std::int64_t(b));
    std::size_t ta = 0, tb = 0, shared = 0, three = 0;
    for (std::size_t k = 0; k + 1 < v.nz; ++k)
        for (std::size_t j = 0; j + 1 < v.ny; ++j)
            for (std::size_t i = 0; i + 1 < v.nx; ++i) {
                float c[8];
                for (int n = 0; n < 8; ++n) c[n] = v.at(i + (n & 1), j + (n >> 1 & 1), k + (n >> 2 & 1));
                const int na = label_cells::triangles(label_cells::decide(c, a, true)).count;
                const int nb = label_cells::triangles(label_cells::decide(c, b, true)).count;
                const bool only_ab = std::all_of(c, c + 8, [&](float x) { return x == a || x == b; }) &&
                                     std::count(c, c + 8, a) > 0 && std::count(c, c + 8, b) > 0;
                std::set<float> distinct(c, c + 8);
                if (distinct.size() >= 3) ++three;
                if (only_ab) {
                    ASSERT_EQ(na, nb);
                    for (int t = 0; t < na; ++t) {
                        const std::uint32_t* x = &ma.indices[3 * (ta + t)];
                        const std::uint32_t* y = &mb.indices[3 * (tb + t)];
                        ASSERT_EQ(ma.positions[x[0]], mb.positions[y[0]]) << what;
                        ASSERT_EQ(ma.positions[x[1]], mb.positions[y[2]]) << what;
                        ASSERT_EQ(ma.positions[x[2]], mb.positions[y[1]]) << what;
                    }
                    shared += std::size_t(na);
                }
                ta += std::size_t(na), tb += std::size_t(nb);
            }
    EXPECT_EQ(ta, ma.triangle_count()) << what;
    EXPECT_EQ(tb, mb.triangle_count()) << what;
    EXPECT_GT(shared, 0u) << what;
    std::printf("%s, labels %g and %g: %zu shared triangles, %zu cells of three or more values\n", what, a, b, shared, three);
}

TEST(Labels, TwoLabelCellsShareTheirTrianglesExactly) {
    check_shared_faces(two_boxes(), 1, 2, "two boxes");
    check_shared_faces(three_wedges(), 3, 5, "three wedges");
    check_shared_faces(three_wedges(), 5, 7, "three wedges");
    check_shared_faces(random_labels(5), 1, 3, "random labels");
}

// The three wedges meet along a line: the cells there hold three labels and
// the background, and are the only ones whose labels are cut by loops.
TEST(Labels, TripleJunctionCellsAreCounted) {
    const Volume v = three_wedges();
    ExtractInfo info;
    extract_labels(v, {}, &info);
    std::map<std::string, std::uint64_t> counts(info.counts.begin(), info.counts.end());
    EXPECT_EQ(counts["labels"], 3u);
    EXPECT_GT(counts["cells_three_values"], 0u);
    EXPECT_GT(counts["cells_two_values"], counts["cells_three_values"]);
    std::printf("three wedges: %llu cells of two values, %llu of three or more, %llu label cells cut by loops\n",
                (unsigned long long)counts["cells_two_values"], (unsigned long long)counts["cells_three_values"],
                (unsigned long long)counts["label_cells_loops"]);
}

// The label mesh's vertices are Marching Cubes' on the label's indicator at
// 0.5, bit for bit, and so are its triangles where no face is decided
// otherwise (a label alone in the background).
TEST(Labels, ALabelAloneIsMarchingCubesOnItsIndicator) {
    const Volume v = label_map(14, 13, 12, [](int i, int j, int k) {
        const double x = i - 6.3, y = j - 6.1, z = k - 5.7;
        return x * x + y * y + z * z < 20 ? 4 : 0;
    });
    Volume indicator;
    indicator.nx = v.nx, indicator.ny = v.ny, indicator.nz = v.nz;
    indicator.samples.resize(v.size());
    for (std::size_t p = 0; p < v.size(); ++p) indicator.samples[p] = v.typed[p] == std::byte(4) ? 1.0f : 0.0f;
    const Mesh mc = extract(indicator, {.method = Method::mc, .iso = 0.5f, .device = "reference"});
    const auto meshes = extract_labels(v, {.labels = {4}});
    EXPECT_TRUE(test::same_bytes(meshes.at(4), mc));
}

TEST(Labels, EveryIntegerTypeAndWholeFloatsGiveTheSameMeshes) {
    const Volume u8 = random_labels(7);
    const auto want = extract_labels(u8);
    for (SampleType type : {SampleType::i8, SampleType::u16, SampleType::i16, SampleType::f32}) {
        Volume v = Volume::of_type(type, u8.nx, u8.ny, u8.nz);
        for (std::size_t p = 0; p < v.size(); ++p) {
            const int x = int(u8.typed[p]);
            switch (type) {
                case SampleType::i8: reinterpret_cast<std::int8_t*>(v.typed.data())[p] = std::int8_t(x); break;
                case SampleType::u16: reinterpret_cast<std::uint16_t*>(v.typed.data())[p] = std::uint16_t(x); break;
                case SampleType::i16: reinterpret_cast<std::int16_t*>(v.typed.data())[p] = std::int16_t(x); break;
                default: v.samples[p] = float(x); break;
            }
        }
        const auto got = extract_labels(v);
        ASSERT_EQ(got.size(), want.size());
        for (const auto& [label, mesh] : want) EXPECT_TRUE(test::same_bytes(got.at(label), mesh)) << sample_type_name(type);
    }
}

TEST(Labels, NegativeLabelsAndTheSelectionAreHonoured) {
    Volume v = Volume::of_type(SampleType::i16, 10, 10, 10);
    auto* s = reinterpret_cast<std::int16_t*>(v.typed.data());
    for (std::size_t k = 2; k < 8; ++k)
        for (std::size_t j = 2; j < 8; ++j)
            for (std::size_t i = 2; i < 8; ++i) s[v.index(i, j, k)] = i < 5 ? -300 : 1200;
    EXPECT_EQ(labels_present(v), (std::vector<std::int64_t>{-300, 0, 1200}));
    const auto all = extract_labels(v);
    EXPECT_EQ(all.size(), 2u);
    EXPECT_TRUE(all.count(-300) && all.count(1200));
    const auto with_zero = extract_labels(v, {.labels = {0, 1200}});
    EXPECT_EQ(with_zero.size(), 2u);
    EXPECT_GT(with_zero.at(0).triangle_count(), 0u);  // the background's surface: open where it meets the grid's border
}

TEST(Labels, RefusalsSayWhatIsWrong) {
    const Volume v = two_boxes();
    try {
        extract_labels(v, {.labels = {1, 5, 9}});
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "extract_labels: labels 5, 9 are not in the volume");
    }
    EXPECT_THROW(extract_labels(v, {.labels = {}, .device = "nonsense"}), Error);
    // (Vulkan devices: gpu_labels_test, whose executable runs lavapipe.)
    ExtractInfo info;
    const auto meshes = extract_labels(v, {.labels = {}, .device = "cpu"}, &info);
    EXPECT_EQ(info.device, "cpu");
    const auto ref = extract_labels(v, {.labels = {}, .device = "reference"}, &info);
    EXPECT_EQ(info.device, "reference");
    for (const auto& [l, m] : meshes) EXPECT_TRUE(test::same_bytes(m, ref.at(l)));
    Volume f;
    f.nx = f.ny = f.nz = 4;
    f.samples.assign(64, 1.0f);
    f.samples[f.index(1, 2, 3)] = 1.5f;
    try {
        extract_labels(f);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("(1, 2, 3)"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace vkiso

namespace vkiso {
namespace {

constexpr const char* kAal = "/usr/share/mricron/templates/aal.nii.gz";

// AAL (Debian's mricron-data): 116 labels in 181 x 217 x 181 samples.
TEST(LabelsAal, EveryLabelIsClosedTheFastPathIsTheReferenceAndTouchingLabelsShareFaces) {
    if (!std::filesystem::exists(kAal)) GTEST_SKIP() << kAal << " is absent (Debian package mricron-data)";
    const Volume v = io::read_volume(kAal);
    ExtractInfo info;
    const auto meshes = extract_labels(v, {}, &info);
    ASSERT_EQ(meshes.size(), 116u);
    std::map<std::string, std::uint64_t> counts(info.counts.begin(), info.counts.end());
    std::printf("aal: %zu labels in %.3f s on cpu; %llu cells of two values, %llu of three or more, %llu label cells "
                "cut by loops\n",
                meshes.size(), info.seconds, (unsigned long long)counts["cells_two_values"],
                (unsigned long long)counts["cells_three_values"], (unsigned long long)counts["label_cells_loops"]);
    EXPECT_EQ(counts["label_cells_lower_face"], 0u);
    for (const auto& [label, mesh] : meshes) {
        const measure::EdgeCounts edges = measure::edge_counts(mesh);
        EXPECT_TRUE(edges.closed() && edges.misoriented == 0) << "label " << label;
    }
    // The reference, one label at a time, for a few labels.
    const std::vector<float> some = {1, 2, 37, 41, 42, 71, 100, 116};
    const std::vector<Mesh> ref = reference::extract_labels(v, some, true);
    for (std::size_t l = 0; l < some.size(); ++l)
        EXPECT_TRUE(test::same_bytes(ref[l], meshes.at(std::int64_t(some[l])))) << "label " << some[l];
    // The two labels that share the most two-label cells share their faces exactly.
    std::map<std::pair<int, int>, std::size_t> touching;
    for (std::size_t k = 0; k + 1 < v.nz; ++k)
        for (std::size_t j = 0; j + 1 < v.ny; ++j)
            for (std::size_t i = 0; i + 1 < v.nx; ++i) {
                std::set<int> d;
                for (int n = 0; n < 8; ++n) d.insert(int(v.at(i + (n & 1), j + (n >> 1 & 1), k + (n >> 2 & 1))));
                if (d.size() == 2 && !d.count(0)) ++touching[{*d.begin(), *d.rbegin()}];
            }
    ASSERT_FALSE(touching.empty());
    const auto most = std::max_element(touching.begin(), touching.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    std::printf("aal: %zu pairs of labels touch; %d and %d in the most cells (%zu)\n", touching.size(), most->first.first,
                most->first.second, most->second);
    check_shared_faces(v, float(most->first.first), float(most->first.second), "aal");
}

}  // namespace
}  // namespace vkiso

namespace vkiso {
namespace {

std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}

// A label map as a NIfTI file is more than this test needs: the CLI reads
// raw files with --raw-dims and --raw-type.
std::filesystem::path write_raw(const Volume& v, const std::filesystem::path& dir) {
    const auto p = dir / "labels.raw";
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(v.typed.data()), std::streamsize(v.typed.size()));
    return p;
}

std::string raw_args(const Volume& v, const std::filesystem::path& p) {
    return p.string() + " --raw-dims " + std::to_string(v.nx) + "," + std::to_string(v.ny) + "," + std::to_string(v.nz) +
           " --raw-type u8";
}

TEST(LabelsCli, LabelsAllWritesOneFilePerLabelWithTheLibrarysMesh) {
    const auto dir = test::scratch_dir("labels-all");
    const Volume v = three_wedges();
    const auto raw = write_raw(v, dir);
    const auto r = test::run_cli("extract " + raw_args(v, raw) + " --labels all --device cpu -o '" +
                                 (dir / "region-{label}.ply").string() + "' --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["labels"].size(), 3u);
    // The CLI's meshes face out of their labels, in the file's RAS.
    LabelOptions outward;
    outward.inside = Inside::above;
    const auto meshes = extract_labels(v, outward);
    for (const auto& [label, mesh] : meshes) {
        const auto p = dir / ("region-" + std::to_string(label) + ".ply");
        ASSERT_TRUE(std::filesystem::exists(p)) << p;
        io::write_mesh(mesh, dir / "want.ply", {}, {"RAS"});
        EXPECT_EQ(slurp(p), slurp(dir / "want.ply")) << "label " << label;
    }
    std::size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path().extension() == ".ply";
    EXPECT_EQ(files, 4u);  // three labels and want.ply: no temporary left
    for (const auto& f : j["labels"]) {
        EXPECT_TRUE(f["closed"].get<bool>());
        // Within what the corners cut: half the area.
        EXPECT_LT(std::abs(f["volume"].get<double>() - f["voxel_volume"].get<double>()), 0.5 * f["area"].get<double>());
    }
}

TEST(LabelsCli, OneGlbHoldsANamedMeshPerLabelAndPassesTheValidator) {
    const auto dir = test::scratch_dir("labels-glb");
    const Volume v = three_wedges();
    const auto raw = write_raw(v, dir);
    std::ofstream(dir / "names.txt") << "3 Left_wedge 1\r\n5 Middle_wedge 2\r\n\r\n7 Right_wedge 3\r\n";
    const auto glb = dir / "atlas.glb";
    const auto r = test::run_cli("extract " + raw_args(v, raw) + " --labels 3,5-7 --label-names " +
                                 (dir / "names.txt").string() + " -o " + glb.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string bytes = slurp(glb);
    ASSERT_GT(bytes.size(), 20u);
    std::uint32_t json_size;
    std::memcpy(&json_size, bytes.data() + 12, 4);
    const auto gltf = nlohmann::json::parse(bytes.substr(20, json_size));
    ASSERT_EQ(gltf["meshes"].size(), 3u);
    EXPECT_EQ(gltf["meshes"][0]["name"], "Left_wedge");
    EXPECT_EQ(gltf["nodes"][2]["name"], "Right_wedge");
    const std::filesystem::path tools = std::filesystem::path(VKISO_TESTS_DIR) / "node";
    if (!std::filesystem::exists(tools / "node_modules" / "gltf-validator"))
        GTEST_SKIP() << "the glTF validator is missing: run scripts/install-deps.sh";
    const auto report = test::run_shell("node " + (tools / "validate_glb.js").string() + " " + glb.string());
    ASSERT_EQ(report.exit_code, 0) << report.err;
    const auto rj = nlohmann::json::parse(report.out);
    EXPECT_EQ(rj["issues"]["numErrors"], 0) << rj["issues"].dump();
    EXPECT_EQ(rj["issues"]["numWarnings"], 0) << rj["issues"].dump();
    std::size_t triangles = 0;
    for (const auto& [label, mesh] : extract_labels(v)) triangles += mesh.triangle_count();
    EXPECT_EQ(rj["info"]["totalTriangleCount"], triangles);
}

TEST(LabelsCli, MeasureReportsAreaVolumeAndVoxelsPerLabel) {
    const auto dir = test::scratch_dir("labels-measure");
    const Volume v = two_boxes();
    const auto raw = write_raw(v, dir);
    // measure reads files by their header: a NIfTI-less raw map goes through extract's figures.
    const auto r = test::run_cli("extract " + raw_args(v, raw) + " --labels 1,2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["labels"].size(), 2u);
    EXPECT_EQ(j["labels"][0]["voxels"], 6 * 8 * 8);
    EXPECT_EQ(j["labels"][1]["voxels"], 6 * 8 * 8);
    if (std::filesystem::exists(kAal)) {
        const auto m = test::run_cli(std::string("measure ") + kAal + " --labels 41,42 --json");
        ASSERT_EQ(m.exit_code, 0) << m.err;
        const auto mj = nlohmann::json::parse(m.out);
        ASSERT_EQ(mj["labels"].size(), 2u);
        for (const auto& f : mj["labels"])
            EXPECT_LT(std::abs(f["volume"].get<double>() - f["voxel_volume"].get<double>()), 0.5 * f["area"].get<double>());
    }
}

TEST(LabelsCli, RefusalsAreOneLineAndWriteNothing) {
    const auto dir = test::scratch_dir("labels-refuse");
    const Volume v = three_wedges();
    const auto raw = write_raw(v, dir);
    const std::string in = "extract " + raw_args(v, raw) + " ";
    const std::pair<std::string, std::string> cases[] = {
        {"--labels 3,4,9 -o " + (dir / "x-{label}.ply").string(), "labels 4, 9 are not in the volume"},
        {"--labels 2-x", "'x' is not a whole number"},
        {"--labels 5-3", "runs backwards"},
        {"--labels 3,8-20", "no label of 8-20 is in the volume"},
        {"--labels 3,,5", "an empty item"},
        {"--labels all -o " + (dir / "one.ply").string(), "need {label}"},
        {"--labels all -o " + (dir / "n-{name}.ply").string(), "{name} needs --label-names"},
        {"--labels all --method mt5", "discrete Marching Cubes only"},
        {"--labels all --iso 3", "takes no --iso"},
        {"--labels all --label-names " + (dir / "missing.txt").string(), "cannot read"},
        {"--label-names " + (dir / "missing.txt").string(), "--label-names needs --labels"},
    };
    for (const auto& [args, message] : cases) {
        const auto r = test::run_cli(in + args);
        EXPECT_NE(r.exit_code, 0) << args;
        EXPECT_TRUE(test::one_line(r.err)) << args << ": " << r.err;
        EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    }
    std::size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path() != raw;
    EXPECT_EQ(files, 0u);
}

}  // namespace
}  // namespace vkiso
