// vkiso study on a reduced setting: it finishes quickly and writes every file
// it promises, with figures that hold together.
#include "cli_runner.hpp"

#include <study/study.hpp>
#include <vkiso/vkiso.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vkiso {
namespace {

using test::run_cli;

// The study draws figures 4 and 6 on lavapipe: leak detection is off for the
// command it runs, as for the GPU tests (the Vulkan loader and Mesa keep
// allocations alive past exit that LeakSanitizer would report).
const bool kNoLeakCheck = ::setenv("ASAN_OPTIONS", "detect_leaks=0", 0) == 0;

// A PNG's width and height, from its IHDR chunk; {0, 0} for a file that is not a PNG.
std::array<std::uint32_t, 2> png_size(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[24] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    if (!in || std::string(reinterpret_cast<char*>(head) + 1, 3) != "PNG") return {0, 0};
    auto be32 = [&](int at) {
        return std::uint32_t(head[at]) << 24 | std::uint32_t(head[at + 1]) << 16 | std::uint32_t(head[at + 2]) << 8 |
               std::uint32_t(head[at + 3]);
    };
    return {be32(16), be32(20)};
}

std::vector<std::string> method_names() {
    std::vector<std::string> names;
    for (std::string_view name : kMethodNames) names.emplace_back(name);
    return names;
}

TEST(StudyCommand, AReducedStudyWritesEveryFileItPromises) {
    const auto dir = test::scratch_dir("study");
    const auto r = run_cli("study --out " + dir.string() +
                           " --grid 24 --objects 'sphere:r=8;cube:a=14;csph:a=14,r=8.5;sombrero' --sweep 3:9:1.5"
                           " --no-scan --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("study: sphere:r=8 ccl"), std::string::npos) << "no progress on stderr: " << r.err;
    for (const char* f : {"results.csv", "results.json", "sphere_sweep.csv", "report.md", "plots.py"})
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    for (const std::string& f : study::figure_files()) {
        ASSERT_TRUE(std::filesystem::exists(dir / f)) << f;
        std::ifstream png(dir / f, std::ios::binary);
        char magic[4] = {};
        png.read(magic, 4);
        EXPECT_EQ(std::string(magic + 1, 3), "PNG") << f;
    }
    std::ifstream in(dir / "results.json");
    const auto j = nlohmann::json::parse(in);
    // The renders (figures 4 and 6) beside the plots, or the reason there are none.
    ASSERT_TRUE(j.contains("renders"));
    if (!j["renders"].contains("skipped")) {
        for (const std::string& f : study::render_files()) {
            std::ifstream png(dir / f, std::ios::binary);
            char magic[4] = {};
            png.read(magic, 4);
            EXPECT_EQ(std::string(magic + 1, 3), "PNG") << f;
        }
        EXPECT_EQ(j["renders"]["fig04"]["rows"].size(), 4u);
        EXPECT_EQ(j["renders"]["fig04"]["columns"], method_names());
        EXPECT_EQ(j["renders"]["fig06"]["object"], "cube:a=14");
        EXPECT_EQ(j["renders"]["fig06"]["columns"], method_names());
    }
    ASSERT_EQ(j["objects"].size(), 4u * vkiso::kMethodCount);
    EXPECT_EQ(j["sphere_sweep"].size(), 5u * vkiso::kMethodCount);
    for (const auto& row : j["objects"]) {
        EXPECT_GT(row["triangles"].get<long>(), 0);
        EXPECT_GE(row["triangles"].get<long>(), row["triangles_nondegenerate"].get<long>());
        if (!row["volumes_differ_by"].is_null()) {
            EXPECT_LT(row["volumes_differ_by"].get<double>(), 1e-9) << row["spec"];
        }
        EXPECT_EQ(row["vs_mc"].is_null(), row["method"] == "mc");
    }
    std::ifstream csv(dir / "results.csv");
    std::string line;
    int lines = 0;
    while (std::getline(csv, line)) ++lines;
    EXPECT_EQ(lines, 1 + 4 * int(vkiso::kMethodCount));
    std::stringstream report;
    report << std::ifstream(dir / "report.md").rdbuf();
    EXPECT_NE(report.str().find("Fig. 11"), std::string::npos);
}

// Figures 4 and 6 have a column for every method (mc33 was once left out):
// results.json's renders name every method in methods.txt's order, a tile
// was drawn for each, and each figure is wide enough to hold each column's
// tile at its own size, and the row names beside them.
TEST(StudyCommand, FiguresFourAndSixHaveAColumnForEveryMethod) {
    const auto dir = test::scratch_dir("study-columns");
    const auto r = run_cli("study --out " + dir.string() +
                           " --grid 16 --objects 'sphere:r=5;cube:a=9' --sweep 3:4:1 --no-scan");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir / "results.json");
    const auto renders = nlohmann::json::parse(in)["renders"];
    if (renders.contains("skipped")) GTEST_SKIP() << renders["skipped"].get<std::string>();
    const std::vector<std::string> methods = method_names();
    struct Figure {
        const char* key;
        std::size_t rows;
    } figures[] = {{"fig04", 2}, {"fig06", 1}};
    for (const Figure& f : figures) {
        const auto& fig = renders[f.key];
        ASSERT_EQ(fig["columns"], methods) << f.key;
        const auto tiles = f.rows == 1 ? nlohmann::json::array({fig["tiles"]}) : fig["tiles"];
        ASSERT_EQ(tiles.size(), f.rows) << f.key;
        const auto tile_width = fig["tile_size"][0].get<std::uint32_t>(), tile_height = fig["tile_size"][1].get<std::uint32_t>();
        for (const auto& row : tiles) {
            ASSERT_EQ(row.size(), methods.size()) << f.key;
            for (const auto& tile : row)
                EXPECT_EQ(png_size(dir / tile.get<std::string>()), (std::array{tile_width, tile_height})) << tile;
        }
        const auto [width, height] = png_size(dir / fig["file"].get<std::string>());
        EXPECT_GT(width, methods.size() * tile_width) << f.key << ": narrower than a column per method";
        EXPECT_GT(height, f.rows * tile_height) << f.key;
    }
}

// With no Vulkan device the study still writes its tables and plots, says
// why there are no renders, and leaves no figure 4 or 6 (an earlier run's
// included) that would show other numbers.
TEST(StudyCommand, WithNoVulkanDeviceTheStudySaysWhyAndDrawsNoFigureFourOrSix) {
    const auto dir = test::scratch_dir("study-no-vulkan");
    for (const std::string& f : study::render_files()) std::ofstream(dir / f) << "an earlier run's";
    const auto r = test::run_shell(
        "VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json " + test::cli_path() +
        " study --out " + dir.string() + " --grid 16 --objects 'sphere:r=5' --sweep 3:4:1 --no-scan");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("study: no renders: no Vulkan device to draw on"), std::string::npos) << r.err;
    std::ifstream in(dir / "results.json");
    const auto j = nlohmann::json::parse(in);
    ASSERT_TRUE(j["renders"].contains("skipped"));
    for (const std::string& f : study::render_files()) EXPECT_FALSE(std::filesystem::exists(dir / f)) << f;
    for (const std::string& f : study::figure_files()) EXPECT_NE(png_size(dir / f)[0], 0u) << f;
}

// Issue 30: the study after extracting. Every object and method in four
// stages, the decimated ones at one count, and smoothing nearer the exact
// sphere than the staircase it started from.
TEST(StudyCommand, ThePostStudyMeasuresEveryMethodInEveryStage) {
    const auto dir = test::scratch_dir("post-study");
    study::StudyOptions o;
    o.out = dir;
    o.grid = 32;
    o.objects = {"sphere:r=12", "torus:c=8,a=3"};
    o.device = "cpu";
    std::ostringstream progress;
    const nlohmann::json r = study::run_post_study(o, progress);
    for (const char* f : {"post.csv", "post.md", "post.json"}) EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    const std::size_t methods = kMethodCount;
    ASSERT_EQ(r["rows"].size(), 2 * methods * 4);
    EXPECT_EQ(r["mean_rank"].size(), methods);
    for (const auto& row : r["rows"]) {
        if (row["stage"] == "sinc 20 + decimated") {
            EXPECT_LE(row["triangles"].get<std::size_t>(), row["target_triangles"].get<std::size_t>() + 1) << row.dump();
        }
        if (row["spec"] == "sphere:r=12" && row["method"] == "mc" && row["stage"] == "taubin 10") {
            const auto& extracted = r["rows"][0];
            ASSERT_EQ(extracted["stage"], "extracted");
            EXPECT_LT(row["p_err"].get<double>(), extracted["p_err"].get<double>());
        }
    }
}

TEST(StudyCommand, ABadSweepIsAOneLineError) {
    const auto r = run_cli("study --out /tmp/vkiso-never --sweep 3:1");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
}

// Sweeps and thread counts are checked before anything is measured or
// written: 2:3:1e-9 once allocated toward 2^31 rows, 1e30:1e30:1 never ended
// (r + step == r), --threads 100000 aborted ("terminate called without an
// active exception"), and a radius the grid cannot hold failed only after
// every object had been measured.
TEST(StudyCommand, UnboundedSweepsAndThreadCountsAreOneLineErrorsBeforeAnyWork) {
    const auto out = test::scratch_dir("study-bounds") / "out";
    struct Case {
        std::string args, says;
    } cases[] = {
        {"--sweep 2:3:1e-9", "has 1e+09 radii; at most 10000"},
        {"--sweep 1e30:1e30:1", "its step is below a double's resolution at 1e+30"},
        {"--sweep 1e30:2e30:1e20", "radii; at most 10000"},
        {"--sweep 2:40:1 --grid 64", "the sweep's radius 40: object 'sphere' does not fit"},
        {"--threads 100000", "study: --threads 100000: at most"},
    };
    for (const Case& c : cases) {
        const auto r = test::run_shell("timeout 60 " + test::cli_path() + " study --no-scan --no-figures --out " +
                                       out.string() + " " + c.args);
        EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.err;  // 124: it did not end
        EXPECT_TRUE(test::one_line(r.err)) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
        EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
    }
}

}  // namespace
}  // namespace vkiso
