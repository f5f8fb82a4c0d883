// vkiso measure and vkiso compare, and the PLY reader they stand on.
#include "cli_runner.hpp"
#include "mesh_checks.hpp"

#include <io/mesh/mesh_readers.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace vkiso {
namespace {

using test::run_cli;

TEST(MeasurePlyReader, ReadsBackWhatVkisoWritesBitForBit) {
    const auto dir = test::scratch_dir("ply-roundtrip");
    const Volume v = objects::sample_object(objects::parse_object("torus"), {64, 64, 64});
    const Mesh mesh = reference::extract(v, 0.0f, Method::mt5);
    io::write_ply(mesh, dir / "t.ply");
    EXPECT_EQ(io::read_mesh(dir / "t.ply"), mesh);
}

TEST(MeasurePlyReader, ReadsAsciiPlyWithPolygonsAndExtraProperties) {
    const auto dir = test::scratch_dir("ply-ascii");
    std::ofstream(dir / "q.ply") << "ply\nformat ascii 1.0\ncomment a quad\nelement vertex 4\n"
                                    "property double x\nproperty double y\nproperty double z\nproperty uchar red\n"
                                    "element face 1\nproperty list uchar int vertex_index\nend_header\n"
                                    "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3\n";
    const Mesh m = io::read_mesh(dir / "q.ply");
    ASSERT_EQ(m.vertex_count(), 4u);
    EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(m.positions[2], glm::vec3(1, 1, 0));
}

TEST(MeasurePlyReader, ATruncatedOrBadFileIsAnErrorNamingIt) {
    const auto dir = test::scratch_dir("ply-bad");
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=5"), {16, 16, 16});
    io::write_ply(reference::extract(v, 0.0f, Method::mc), dir / "s.ply");
    const auto size = std::filesystem::file_size(dir / "s.ply");
    std::filesystem::resize_file(dir / "s.ply", size - 7);
    for (const char* name : {"s.ply", "missing.ply"}) {
        try {
            io::read_mesh(dir / name);
            FAIL() << name;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
        }
    }
    std::ofstream(dir / "i.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                    "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
    EXPECT_THROW(io::read_mesh(dir / "i.ply"), Error);
    EXPECT_THROW(io::read_mesh(dir / "x.obj"), Error);
}

TEST(MeasureCommand, PrintsAreaVolumeCountsAndPositionErrorAsJson) {
    const auto dir = test::scratch_dir("measure-cli");
    const std::string ply = (dir / "s.ply").string();
    ASSERT_EQ(run_cli("extract --object sphere --method mt6 -o " + ply).exit_code, 0);
    const auto r = run_cli("measure " + ply + " --object sphere --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["closed"].get<bool>());
    EXPECT_GT(j["triangles"].get<long>(), 1000);
    // mt6 on 64^3: area -0.041 %, volume -0.080 % (reference_test); twice that.
    EXPECT_NEAR(j["area_error"].get<double>(), 0.0, 1e-3);
    EXPECT_NEAR(j["volume_error"].get<double>(), 0.0, 2e-3);
    EXPECT_GT(j["p_err"].get<double>(), 0.0);
    EXPECT_LT(j["p_err"].get<double>(), 0.05);
    const auto plain = run_cli("measure " + ply);
    EXPECT_EQ(plain.exit_code, 0);
    EXPECT_NE(plain.out.find("closed"), std::string::npos);
}

TEST(MeasureCommand, AnOpenMeshGetsItsVolumeFromTheGridBox) {
    const auto dir = test::scratch_dir("measure-open");
    const std::string ply = (dir / "h.ply").string();
    ASSERT_EQ(run_cli("extract --object sombrero --grid 32 --method ccl -o " + ply).exit_code, 0);
    const auto alone = nlohmann::json::parse(run_cli("measure --json " + ply).out);
    EXPECT_FALSE(alone["closed"].get<bool>());
    EXPECT_TRUE(alone["volume_below_iso"].is_null());
    EXPECT_TRUE(alone["volume_above_iso"].is_null());  // the box is unknown
    EXPECT_TRUE(alone["enclosed_side"].is_null());
    EXPECT_GT(alone["boundary_edges"].get<long>(), 0);
    EXPECT_EQ(alone["nonmanifold_edges"].get<long>(), 0);
    const auto j = nlohmann::json::parse(run_cli("measure --json " + ply + " --object sombrero --grid 32").out);
    EXPECT_NEAR(j["volume_error"].get<double>(), 0.0, 1e-3);
    // The two sides fill the grid box, 31^3.
    EXPECT_NEAR(j["volume_below_iso"].get<double>() + j["volume_above_iso"].get<double>(), 31.0 * 31 * 31, 1e-6);
    EXPECT_GT(j["volume_above_iso"].get<double>(), 0.0);
}

// A closed surface around a bright block encloses the side above the iso,
// around a dark one the side below: measure names the side it measured, and
// its volume is the one extract gives for that side (against the grid box).
TEST(MeasureCommand, AClosedMeshGivesTheVolumeOfTheSideItEncloses) {
    const auto dir = test::scratch_dir("measure-side");
    for (const bool bright : {true, false}) {
        std::string samples(10 * 10 * 10, char(bright ? 0 : 255));
        for (int k = 3; k < 7; ++k)
            for (int j = 3; j < 7; ++j)
                for (int i = 2; i < 6; ++i) samples[std::size_t(i + 10 * (j + 10 * k))] = char(bright ? 200 : 55);
        const std::string nrrd = (dir / (bright ? "bright.nrrd" : "dark.nrrd")).string();
        std::ofstream(nrrd, std::ios::binary) << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n\n"
                                              << samples;
        for (const char* method : {"mc", "mt5", "mt6", "ccl"}) {
            const std::string ply = (dir / (std::string(method) + ".ply")).string();
            const auto e = run_cli("extract " + nrrd + " --iso 100 --method " + method + " --json -o " + ply);
            ASSERT_EQ(e.exit_code, 0) << e.err;
            const auto x = nlohmann::json::parse(e.out);
            // A file's mesh faces out of the side above the iso (extract's default for a file).
            const auto m = run_cli("measure --json --inside above " + ply);
            ASSERT_EQ(m.exit_code, 0) << m.err;
            const auto j = nlohmann::json::parse(m.out);
            ASSERT_TRUE(j["closed"].get<bool>()) << method;
            const char* side = bright ? "volume_above_iso" : "volume_below_iso";
            const char* other = bright ? "volume_below_iso" : "volume_above_iso";
            EXPECT_EQ(j["enclosed_side"], bright ? "above_iso" : "below_iso") << method;
            EXPECT_GT(j[side].get<double>(), 0.0) << method;
            EXPECT_NEAR(j[side].get<double>(), x[side].get<double>(), 1e-9 * 729) << method << " bright " << bright;
            EXPECT_TRUE(j[other].is_null()) << method;  // reaches past the mesh, to the unknown box
            const auto text = run_cli("measure --inside above " + ply).out;
            EXPECT_NE(text.find(bright ? "volume above iso" : "volume below iso"), std::string::npos) << text;
        }
    }
}

// Memory that runs out where no size check foresaw it (here: measuring a
// mesh of 1.4 M triangles under a 90 MB address-space limit) ends in one line
// naming the command, not a bare std::bad_alloc. AddressSanitizer reserves
// terabytes of address space, so the limit cannot be set under it.
TEST(MeasureCommand, RunningOutOfMemoryIsAOneLineErrorNamingTheCommand) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "an address-space limit cannot be set under AddressSanitizer";
#endif
    const std::string ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
    if (!std::filesystem::exists(ch2)) GTEST_SKIP() << "no " << ch2 << " (mricron-data)";
    const auto dir = test::scratch_dir("measure-oom");
    const std::string ply = (dir / "head.ply").string();
    ASSERT_EQ(run_cli("extract " + ch2 + " --iso 49.5 --device cpu -o " + ply).exit_code, 0);
    const auto r = test::run_shell("ulimit -v 90000; " + test::cli_path() + " measure " + ply);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err, "vkiso: error: measure: out of memory: the input needs more memory than this process may have\n");
}

// Two closed tetrahedra welded along an edge: every edge has its twin, so a
// check for unmatched edges calls it closed, but one edge has four triangles.
TEST(MeasureCommand, ReportsBoundaryAndNonManifoldEdgesApart) {
    const auto dir = test::scratch_dir("measure-edges");
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}, {0, 0, -1}};
    m.normals.assign(m.positions.size(), glm::vec3(0.0f));
    // Tetrahedra (0, 1, 2, 3) and (0, 1, 4, 5) share edge 0-1, faces outward.
    m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 4, 1, 0, 1, 5, 0, 5, 4, 1, 4, 5};
    io::write_ply(m, dir / "two.ply");
    Mesh open = m;
    open.indices.resize(9);  // the first tetrahedron less one face
    io::write_ply(open, dir / "open.ply");
    const auto two = run_cli("measure --json " + (dir / "two.ply").string());
    ASSERT_EQ(two.exit_code, 0) << two.err;
    const auto j = nlohmann::json::parse(two.out);
    EXPECT_FALSE(j["closed"].get<bool>());
    EXPECT_EQ(j["nonmanifold_edges"].get<long>(), 1);
    EXPECT_EQ(j["boundary_edges"].get<long>(), 0);
    EXPECT_TRUE(j["volume_below_iso"].is_null());
    const auto o = nlohmann::json::parse(run_cli("measure --json " + (dir / "open.ply").string()).out);
    EXPECT_FALSE(o["closed"].get<bool>());
    EXPECT_EQ(o["boundary_edges"].get<long>(), 3);
    EXPECT_EQ(o["nonmanifold_edges"].get<long>(), 0);
    const auto text = run_cli("measure " + (dir / "two.ply").string());
    EXPECT_NE(text.out.find("1 non-manifold edges"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("not closed"), std::string::npos) << text.out;
}

// --drop-degenerate on a field where half the samples equal the iso, and
// measure's verdict on the result: closed, no edge in one or in three or more
// triangles, for every method.
TEST(MeasureCommand, DropDegenerateOutputIsClosedAndManifold) {
    const auto dir = test::scratch_dir("measure-drop");
    Volume v = test::random_field(14, 13, 12, 4);
    std::mt19937 rng(4);
    const float choice[4] = {-1.0f, 0.0f, 0.0f, 1.0f};
    for (std::size_t k = 1; k + 1 < v.nz; ++k)
        for (std::size_t j = 1; j + 1 < v.ny; ++j)
            for (std::size_t i = 1; i + 1 < v.nx; ++i) v.samples[v.index(i, j, k)] = choice[rng() % 4];
    std::ofstream(dir / "v.raw", std::ios::binary)
        .write(reinterpret_cast<const char*>(v.samples.data()), std::streamsize(4 * v.samples.size()));
    for (const char* m : {"mc", "mt5", "mt6", "ccl"}) {
        const std::string ply = (dir / (std::string(m) + ".ply")).string();
        const auto e = run_cli("extract " + (dir / "v.raw").string() + " --raw-dims 14,13,12 --raw-type f32 --method " +
                               m + " --device cpu --drop-degenerate --inside below -o " + ply);
        ASSERT_EQ(e.exit_code, 0) << e.err;
        const auto r = run_cli("measure --json " + ply);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_TRUE(j["closed"].get<bool>()) << m;
        EXPECT_EQ(j["nonmanifold_edges"].get<long>(), 0) << m;
        EXPECT_EQ(j["boundary_edges"].get<long>(), 0) << m;
        EXPECT_EQ(j["misoriented_edges"].get<long>(), 0) << m;
        EXPECT_TRUE(j["volume_below_iso"].is_number()) << m;
    }
}

TEST(MeasureCompareCommand, GivesHausdorffBothWaysAndRms) {
    const auto dir = test::scratch_dir("compare-cli");
    const std::string a = (dir / "a.ply").string(), b = (dir / "b.ply").string();
    ASSERT_EQ(run_cli("extract --object sphere:r=10 --grid 32 --method mc -o " + a).exit_code, 0);
    ASSERT_EQ(run_cli("extract --object sphere:r=11 --grid 32 --method mc -o " + b).exit_code, 0);
    const auto r = run_cli("compare " + a + " " + b + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["forward"]["rms"].get<double>(), 1.0, 0.03);
    EXPECT_NEAR(j["backward"]["mean"].get<double>(), 1.0, 0.03);
    EXPECT_EQ(j["hausdorff"].get<double>(),
              std::max(j["forward"]["max"].get<double>(), j["backward"]["max"].get<double>()));
    const auto dense = nlohmann::json::parse(run_cli("compare " + a + " " + b + " --json --samples-per-area 40").out);
    EXPECT_GT(dense["forward"]["samples"].get<long>(), j["forward"]["samples"].get<long>());
}

// Samples equal to the iso give zero-area triangles (two equal corners): the
// figures must stay numbers (they were "max": 0, "mean": null).
TEST(MeasureCompareCommand, MeshesWithZeroAreaTrianglesGetFiniteFigures) {
    const auto dir = test::scratch_dir("compare-flat");
    Volume v = test::random_field(12, 11, 10, 9);
    for (float& s : v.samples) s = std::round(s);  // -1, 0, 1
    const std::string a = (dir / "a.ply").string(), b = (dir / "b.ply").string();
    io::write_ply(reference::extract(v, 0.0f, Method::ccl), a);
    io::write_ply(reference::extract(v, 0.0f, Method::mc), b);
    for (const std::string& other : {a, b}) {
        const auto r = run_cli("compare " + a + " " + other + " --json");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        for (const char* side : {"forward", "backward"})
            for (const char* key : {"max", "mean", "rms"}) {
                ASSERT_TRUE(j[side][key].is_number()) << side << " " << key << ": " << r.out;
                EXPECT_TRUE(std::isfinite(j[side][key].get<double>()));
            }
        if (other == a) EXPECT_LT(j["hausdorff"].get<double>(), 1e-6);  // itself
        else EXPECT_GT(j["forward"]["mean"].get<double>(), 0.0);        // another method's surface
    }
}

TEST(MeasureCompareCommand, AMissingFileIsAOneLineError) {
    const auto r = run_cli("compare /nonexistent/a.ply /nonexistent/b.ply");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/a.ply"), std::string::npos);
}

}  // namespace
}  // namespace vkiso
