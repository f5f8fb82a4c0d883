// The command line with volume files: FILE or --object (exactly one), raw
// options, every mesh format by extension, and --quiet.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"
#include <io/mesh/mesh_readers.hpp>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

namespace vkiso {
namespace {

TEST(ExtractFile, ReadsAVolumeFileAndReportsItsMesh) {
    const auto dir = test::scratch_dir("cli-file");
    Volume v = test::test_field();
    v.spacing = {2, 2, 2};
    test::write_nrrd(dir / "v.nrrd", v, {test::Type::f32, false, true, false, true});
    const auto file = nlohmann::json::parse(
        test::run_cli("extract " + (dir / "v.nrrd").string() + " --iso 150.5 --json -o " + (dir / "m.ply").string()).out);
    EXPECT_GT(file["triangles"].get<long>(), 50);
    EXPECT_EQ(file["input"], (dir / "v.nrrd").string());
    EXPECT_TRUE(std::filesystem::exists(dir / "m.ply"));

    // The same samples as raw with --spacing: the same figures.
    test::write_bytes(dir / "v.bin", test::encode(v.samples, test::Type::f32, true));
    const auto raw = nlohmann::json::parse(test::run_cli("extract " + (dir / "v.bin").string() +
                                                         " --raw-dims 9,7,6 --raw-type f32 --raw-big-endian"
                                                         " --spacing 2,2,2 --iso 150.5 --json")
                                               .out);
    EXPECT_EQ(raw["triangles"], file["triangles"]);
    EXPECT_EQ(raw["area"], file["area"]);
}

TEST(ExtractFile, WritesEveryMeshFormatByItsExtension) {
    const auto dir = test::scratch_dir("cli-formats");
    for (const char* ext : {".ply", ".obj", ".stl", ".glb", ".GLB"}) {
        const auto out = dir / (std::string("m") + ext);
        const auto r = test::run_cli("extract --object sphere:r=5 --grid 16 -q -o " + out.string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(r.err.empty()) << r.err;
        EXPECT_GT(std::filesystem::file_size(out), 1000u) << ext;
    }
}

TEST(ExtractFile, RefusesBothOrNeitherOfFileAndObject) {
    const auto dir = test::scratch_dir("cli-both");
    test::write_nrrd(dir / "v.nrrd", test::test_field(), {});
    for (const std::string& args : {"extract --object sphere " + (dir / "v.nrrd").string(), std::string("extract")}) {
        const auto r = test::run_cli(args + " -o " + (dir / "o.ply").string());
        EXPECT_NE(r.exit_code, 0) << args;
        EXPECT_TRUE(test::one_line(r.err)) << r.err;
        EXPECT_NE(r.err.find("exactly one"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
}

TEST(ExtractFile, RefusesRawOptionsThatAreIncompleteOrBadlyWritten) {
    const auto dir = test::scratch_dir("cli-raw");
    test::write_bytes(dir / "v.bin", std::string(1000, '\1'));
    for (const char* args : {"--raw-dims 10,10,10", "--raw-type u8", "--raw-dims 10,10 --raw-type u8",
                             "--raw-dims 10,10,10 --raw-type u8 --spacing 1,1", "--raw-dims 10,a,10 --raw-type u8"}) {
        const auto r = test::run_cli("extract " + (dir / "v.bin").string() + " " + args);
        EXPECT_NE(r.exit_code, 0) << args;
        EXPECT_TRUE(test::one_line(r.err)) << args << ": " << r.err;
        EXPECT_NE(r.err.find("--"), std::string::npos) << "names the option: " << r.err;
    }
}

// `extract` places the mesh by the file's whole matrix: each vertex of the
// world mesh is the matrix times the same vertex of the index-space mesh
// (computed in double, stored as float), with the same triangles, wound the
// other way where det < 0; --space lps negates x and y. --json says which
// matrix and space. It once dropped the rotation and said so in a note.
TEST(ExtractFile, PlacesTheMeshByTheFilesWholeMatrixInTheAskedSpace) {
    const auto dir = test::scratch_dir("cli-frame");
    const Volume v = test::test_field();
    const auto nrrd = [&](const std::string& dirs) {
        return "NRRD0004\ntype: float\ndimension: 3\nsizes: 9 7 6\nendian: little\nencoding: raw\n"
               "space: left-posterior-superior\nspace directions: " + dirs + "\nspace origin: (1,2,3)\n\n" +
               test::encode(v.samples, test::Type::f32, false);
    };
    struct Case {
        const char* file;
        std::string dirs;
        glm::dmat3 lps;  // columns: the index axes' LPS steps
    };
    const Case cases[] = {
        {"shear.nrrd", "(1,0,0) (0.5,1,0) (0,0,1)", glm::dmat3(1, 0, 0, 0.5, 1, 0, 0, 0, 1)},
        {"flip.nrrd", "(-2,0,0) (0,1,0) (0,0,1)", glm::dmat3(-2, 0, 0, 0, 1, 0, 0, 0, 1)},
        {"lia.nrrd", "(-1,0,0) (0,0,-1) (0,1,0)", glm::dmat3(-1, 0, 0, 0, 0, -1, 0, 1, 0)},
        {"oblique.nrrd", "(0.6,0.8,0) (-0.8,0.6,0) (0,0,1.5)", glm::dmat3(0.6, 0.8, 0, -0.8, 0.6, 0, 0, 0, 1.5)}};
    for (const Case& c : cases) {
        test::write_bytes(dir / c.file, nrrd(c.dirs));
        const std::string base = "extract -q " + (dir / c.file).string() + " --iso 150.5 --device cpu --json -o ";
        const auto index = test::run_cli(base + (dir / "index.ply").string() + " --space index");
        ASSERT_EQ(index.exit_code, 0) << index.err;
        const Mesh grid = io::read_mesh(dir / "index.ply");
        for (const char* space : {"ras", "lps"}) {
            const auto r = test::run_cli(base + (dir / "world.ply").string() + " --space " + space);
            ASSERT_EQ(r.exit_code, 0) << r.err;
            EXPECT_EQ(r.err, "") << c.file;
            const auto j = nlohmann::json::parse(r.out);
            glm::dmat4 m(c.lps);
            m[3] = glm::dvec4(1, 2, 3, 1);
            if (std::string(space) == "ras")
                for (int col = 0; col < 4; ++col) m[col][0] = -m[col][0], m[col][1] = -m[col][1];
            for (int row = 0; row < 4; ++row)
                for (int col = 0; col < 4; ++col) EXPECT_EQ(j.at("frame").at("matrix")[row][col], m[col][row]) << c.file;
            EXPECT_EQ(j.at("space"), std::string(space) == "ras" ? "RAS" : "LPS");
            const Mesh world = io::read_mesh(dir / "world.ply");
            ASSERT_EQ(world.vertex_count(), grid.vertex_count()) << c.file;
            ASSERT_GT(world.triangle_count(), 20u) << c.file;
            for (std::size_t i = 0; i < world.vertex_count(); ++i)
                ASSERT_EQ(world.positions[i], glm::vec3(m * glm::dvec4(glm::dvec3(grid.positions[i]), 1.0)))
                    << c.file << " " << space << " vertex " << i;
            const bool flips = glm::determinant(glm::dmat3(m)) < 0;
            for (std::size_t t = 0; t < world.triangle_count(); ++t) {
                const std::uint32_t* w = &world.indices[3 * t];
                const std::uint32_t* g = &grid.indices[3 * t];
                ASSERT_EQ(w[0], g[0]);
                ASSERT_EQ(w[1], flips ? g[2] : g[1]) << c.file << " " << space;
            }
        }
    }
    const auto object = nlohmann::json::parse(test::run_cli("extract -q --object sphere --grid 16 --json --device cpu").out);
    EXPECT_TRUE(object.at("frame").is_null());
    // info gives the file's RAS matrix and its orientation code.
    const auto info = nlohmann::json::parse(test::run_cli("info -q " + (dir / "lia.nrrd").string() + " --json").out);
    EXPECT_EQ(info.at("orientation"), "RIP");
    EXPECT_EQ(info.at("matrix")[0][0], 1.0);
    EXPECT_EQ(info.at("matrix")[2][1], -1.0);
}

// A path that is not UTF-8 (Latin-1 "café") once made --json throw in
// nlohmann after the mesh was written, printing nothing. Every command's JSON
// goes through one printer, which writes such bytes as U+FFFD.
TEST(ExtractFile, JsonIsPrintedForPathsThatAreNotUtf8) {
    const auto dir = test::scratch_dir("cli-latin1");
    test::write_nrrd(dir / "caf\xe9.nrrd", test::test_field(), {});
    const std::string out = (dir / "caf\xe9.ply").string(), in = (dir / "caf\xe9.nrrd").string();
    for (const std::string& args : {"extract -q --object sphere --grid 16 --device cpu -o '" + out + "' --json",
                                    "extract -q '" + in + "' --iso 150.5 --device cpu -o '" + out + "' --json",
                                    "info -q '" + in + "' --json", "measure '" + out + "' --json"}) {
        const auto r = test::run_cli(args);
        ASSERT_EQ(r.exit_code, 0) << args << ": " << r.err;
        nlohmann::json j;
        ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << args << ": " << r.out;
        EXPECT_NE(j.dump().find("caf\xef\xbf\xbd"), std::string::npos) << args << ": " << r.out;  // U+FFFD
    }
}

// CLI11 reads an empty value as T{}: `--iso ''` was iso 0. Every option of
// every command now refuses it by name.
TEST(ExtractFile, AnEmptyOptionValueIsRefusedByName) {
    const auto dir = test::scratch_dir("cli-empty");
    for (const char* option : {"--iso", "--grid", "--method", "-o", "--device"}) {
        const auto r = test::run_cli(std::string("extract -q --object sphere --grid 16 --device cpu ") + option + " ''" +
                                     (std::string(option) == "-o" ? "" : " -o " + (dir / "m.ply").string()));
        EXPECT_EQ(r.exit_code, 2) << option << ": " << r.err;
        EXPECT_TRUE(test::one_line(r.err)) << r.err;
        const std::string name = std::string(option) == "-o" ? "--output" : option;
        EXPECT_NE(r.err.find(name + ": an empty value is not allowed"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "m.ply"));
    const auto r = test::run_cli("info ''");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("an empty value is not allowed"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vkiso
