// The command line with volume files: FILE or --object (exactly one), raw
// options, every mesh format by extension, and --quiet.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"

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

}  // namespace
}  // namespace vkiso
