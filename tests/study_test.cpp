// vkiso study on a reduced setting: it finishes quickly and writes every file
// it promises, with figures that hold together.
#include "cli_runner.hpp"

#include <study/study.hpp>
#include <vkiso/vkiso.hpp>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vkiso {
namespace {

using test::run_cli;

// The study draws figures 4 and 6 on lavapipe: leak detection is off for the
// command it runs, as for the GPU tests (the Vulkan loader and Mesa keep
// allocations alive past exit that LeakSanitizer would report).
const bool kNoLeakCheck = ::setenv("ASAN_OPTIONS", "detect_leaks=0", 0) == 0;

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
        EXPECT_EQ(j["renders"]["fig06"]["object"], "cube:a=14");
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
