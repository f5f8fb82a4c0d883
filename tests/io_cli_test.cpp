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

// `extract` says what it did with a file's frame: in --json a "frame" object
// (the file's matrix, what was applied, the note), and on stderr one line
// when a rotation or shear was dropped. It once said nothing at all.
TEST(ExtractFile, SaysWhatItDidWithTheFilesWorldFrame) {
    const auto dir = test::scratch_dir("cli-frame");
    const Volume v = test::test_field();
    const auto nrrd = [&](const std::string& dirs) {
        return "NRRD0004\ntype: float\ndimension: 3\nsizes: 9 7 6\nendian: little\nencoding: raw\n"
               "space directions: " + dirs + "\nspace origin: (1,2,3)\n\n" +
               test::encode(v.samples, test::Type::f32, false);
    };
    test::write_bytes(dir / "shear.nrrd", nrrd("(1,0,0) (0.5,1,0) (0,0,1)"));
    test::write_bytes(dir / "flip.nrrd", nrrd("(-2,0,0) (0,1,0) (0,0,1)"));
    for (const char* file : {"shear.nrrd", "flip.nrrd"}) {
        const bool sheared = std::string(file) == "shear.nrrd";
        const auto r = test::run_cli("extract -q " + (dir / file).string() + " --iso 150.5 --device cpu --json");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        const auto& frame = j.at("frame");
        EXPECT_EQ(frame.at("exact"), !sheared) << frame;
        EXPECT_EQ(frame.at("matrix")[0][1], sheared ? 0.5 : 0.0) << frame;
        EXPECT_EQ(frame.at("matrix")[0][0], sheared ? 1.0 : -2.0) << frame;
        EXPECT_EQ(frame.at("matrix")[1][3], 2.0) << frame;
        EXPECT_EQ(frame.at("matrix")[3], nlohmann::json({0.0, 0.0, 0.0, 1.0})) << frame;
        EXPECT_EQ(frame.at("applied").at("flipped")[0], !sheared) << frame;
        EXPECT_EQ(frame.at("applied").at("origin")[0], sheared ? 1.0 : 1.0 - 2.0 * 8) << frame;
        EXPECT_NE(frame.at("note").get<std::string>().find(sheared ? "sheared" : "axis-aligned (x flipped)"),
                  std::string::npos) << frame;
        if (sheared) {
            EXPECT_TRUE(test::one_line(r.err)) << r.err;
            EXPECT_NE(r.err.find("shear.nrrd: world frame not applied exactly (sheared"), std::string::npos) << r.err;
        } else {
            EXPECT_EQ(r.err, "");
        }
    }
    const auto object = nlohmann::json::parse(test::run_cli("extract -q --object sphere --grid 16 --json --device cpu").out);
    EXPECT_TRUE(object.at("frame").is_null());
    // info gives the same object beside its frame line.
    const auto info = nlohmann::json::parse(test::run_cli("info -q " + (dir / "shear.nrrd").string() + " --json").out);
    EXPECT_EQ(info.at("world_frame").at("exact"), false);
    EXPECT_EQ(info.at("world_frame").at("matrix")[0][1], 0.5);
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
