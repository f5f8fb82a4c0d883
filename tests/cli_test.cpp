// vkiso's command line: figures on success, one clear line on failure, and
// never a partial output file.
#include "cli_runner.hpp"
#include "cli/driver_select.hpp"
#include "cli/heap_pages.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

namespace vkiso {
namespace {

using test::run_cli;

TEST(Extract, WritesAPlyAndPrintsItsFiguresAsJson) {
    const auto dir = test::scratch_dir("extract");
    const auto out = dir / "sphere.ply";
    const auto r = run_cli("extract --object sphere --method mt5 --device cpu --json -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"triangles", "vertices", "area", "seconds", "device"}) EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["device"], "cpu");
    EXPECT_GT(j["triangles"].get<long>(), 1000);
    // The side of each volume is named: below the iso is the sphere (negative
    // inside), above it the rest of the 63^3 grid box.
    const double sphere = 4.0 / 3.0 * 3.14159265358979 * 25 * 25 * 25;
    EXPECT_NEAR(j["volume_below_iso"].get<double>() / sphere, 1.0, 2e-3);
    EXPECT_NEAR(j["volume_above_iso"].get<double>() + j["volume_below_iso"].get<double>(), 63.0 * 63 * 63, 1e-6);
    EXPECT_FALSE(j.contains("volume"));
    const auto text = run_cli("extract --object sphere --method mt5 --device cpu");
    EXPECT_NE(text.out.find("volume below iso"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("above"), std::string::npos) << text.out;
    ASSERT_TRUE(std::filesystem::exists(out));
    std::ifstream f(out, std::ios::binary);
    std::string header;
    std::getline(f, header);
    EXPECT_EQ(header, "ply");
    const auto size = std::filesystem::file_size(out);
    // header + 24 bytes per vertex + 13 per face
    EXPECT_GT(size, 24u * j["vertices"].get<std::size_t>() + 13u * j["triangles"].get<std::size_t>());
    EXPECT_LT(size, 24u * j["vertices"].get<std::size_t>() + 13u * j["triangles"].get<std::size_t>() + 400);
}

std::string file_bytes(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), {});
}

// Two separate processes per device (nothing shared but the input), and the
// header names no device, so the CPU's file and lavapipe's are the same too.
TEST(Extract, TwoRunsWriteTheSameBytes) {
    const auto dir = test::scratch_dir("determinism");
    for (const char* m : {"mc", "mt5", "ccl"}) {
        std::string first;
        for (const char* device : {"cpu", "lavapipe"}) {
            const std::string args = std::string("extract --object noisedsph --grid 40 --method ") + m + " --device " +
                                     device + " -o ";
            const auto a = dir / (std::string(device) + "-a.ply"), b = dir / (std::string(device) + "-b.ply");
            ASSERT_EQ(run_cli(args + a.string()).exit_code, 0) << device;
            ASSERT_EQ(run_cli(args + b.string()).exit_code, 0) << device;
            const std::string sa = file_bytes(a), sb = file_bytes(b);
            EXPECT_GT(sa.size(), 1000u);
            EXPECT_TRUE(sa == sb) << m << " on " << device;
            if (first.empty()) first = sa;
            else EXPECT_TRUE(sa == first) << m << ": lavapipe's file differs from the CPU's";
        }
    }
}

TEST(Extract, ObjectParametersAreHonoured) {
    const auto small = nlohmann::json::parse(run_cli("extract --object sphere:r=10 --json").out);
    const auto big = nlohmann::json::parse(run_cli("extract --object sphere:r=20 --json").out);
    EXPECT_NEAR(big["area"].get<double>() / small["area"].get<double>(), 4.0, 0.05);
}

struct BadInput {
    const char* name;
    const char* args;
    const char* says;  // a word the error must contain
};

class ExtractRefuses : public ::testing::TestWithParam<BadInput> {};

TEST_P(ExtractRefuses, WithOneLineAndNoOutputFile) {
    const auto dir = test::scratch_dir("bad");
    const auto out = dir / "out.ply";
    const auto r = run_cli(std::string(GetParam().args) + " -o " + out.string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_LT(r.exit_code, 128) << "killed by a signal";
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(GetParam().says), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << "left a temporary file behind";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ExtractRefuses,
    ::testing::Values(BadInput{"OneSampleAxis", "extract --object sphere --grid 1,64,64", "at least 2"},
                      BadInput{"UnknownObject", "extract --object teapot", "teapot"},
                      BadInput{"UnknownMethod", "extract --object sphere --method mt7", "mt7"},
                      BadInput{"UnknownParameter", "extract --object torus:q=3", "q"},
                      BadInput{"BadNumber", "extract --object sphere:r=abc", "abc"},
                      BadInput{"UnknownDevice", "extract --object sphere --device quantum", "quantum"},
                      BadInput{"MissingGpu", "extract --object sphere --device gpu:9", "gpu:9"},
                      BadInput{"BadGrid", "extract --object sphere --grid 64,x,64", "x"},
                      BadInput{"GridCountOverflows", "extract --object sphere --grid 4294967296,4294967296,2 --device cpu",
                               "too large"},
                      BadInput{"GridCountOverflowsExactly", "extract --object sphere --grid 4194304,4194304,1048576 --device cpu",
                               "too large"},
                      BadInput{"GridAxisTooLong", "extract --object sphere --grid 8388609,2,2 --device cpu", "too large"},
                      BadInput{"GridNumberTooLarge", "extract --object sphere --grid 18446744073709551616 --device cpu",
                               "too large"},
                      BadInput{"GridExceedsMemory", "extract --object sphere --grid 100000 --device cpu", "memory"},
                      BadInput{"GridExceedsMemoryOnOneAxis", "extract --object sphere --grid 8388608,8388608,2 --device cpu",
                               "memory"},
                      BadInput{"RawDimsBeyond64Bits", "extract in.raw --raw-dims 18446744073709551616,2,2 --raw-type u8",
                               "too large"},
                      BadInput{"RawDimsFarBeyond64Bits", "extract in.raw --raw-dims 2,99999999999999999999999,2 --raw-type u8",
                               "too large"},
                      BadInput{"RawDimsNegative", "extract in.raw --raw-dims 2,2,-2 --raw-type u8", "negative"},
                      BadInput{"ObjectFieldBeyondFloat", "extract --object sphere:r=1e300 --grid 8 --device cpu --method ccl",
                               "2^124"},
                      BadInput{"ObjectFieldBeyondSampleBound", "extract --object sombrero:a=1e39 --grid 8 --device cpu",
                               "2^124"}),
    [](const auto& info) { return std::string(info.param.name); });

#if defined(__SANITIZE_ADDRESS__)
TEST(Extract, SaysWhenTheGridExceedsRlimitAs) { GTEST_SKIP() << "AddressSanitizer needs an unlimited address space"; }
#else
TEST(Extract, SaysWhenTheGridExceedsRlimitAs) {
    // 400^3 fits the machine but needs 768 MB, more than `ulimit -v` leaves.
    const auto dir = test::scratch_dir("rlimit");
    const auto r = test::run_shell("ulimit -v 400000; exec " + test::cli_path() +
                                   " extract --object sphere --grid 400 --method mc --device cpu -o " +
                                   (dir / "out.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_LT(r.exit_code, 128) << "killed by a signal";
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("768000000 bytes"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("RLIMIT_AS"), std::string::npos) << r.err;
    EXPECT_TRUE(std::filesystem::is_empty(dir));
}
#endif

TEST(Extract, RefusesAnUnwritableOutputPath) {
    const auto r = run_cli("extract --object sphere --grid 16 -o /nonexistent-dir/out.ply");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("/nonexistent-dir/out.ply"), std::string::npos) << r.err;
}

TEST(Extract, RefusesAnUnknownMeshFormat) {
    const auto dir = test::scratch_dir("format");
    const auto r = run_cli("extract --object sphere --grid 16 -o " + (dir / "x.xyz").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_TRUE(std::filesystem::is_empty(dir));
}


// `vkiso bench FILE` times the caller's volume at its iso-value, in one
// process (compare_vtk.py's like-for-like column beside VTK's repeated
// Update()): the mesh it times is the one `extract` makes of that file.
// compare's thread count and density are checked before the meshes are
// compared: --threads 30000 once aborted ("terminate called without an active
// exception") and --samples-per-area 1e7 ran without end.
TEST(Compare, TooManyThreadsOrSamplesAreOneLineErrors) {
    const auto dir = test::scratch_dir("compare-bounds");
    const std::string a = (dir / "a.ply").string();
    ASSERT_EQ(run_cli("extract --object sphere:r=10 --grid 32 --device cpu -o " + a).exit_code, 0);
    struct Case {
        std::string args, says;
    } cases[] = {
        {"--threads 30000", "compare: --threads 30000: at most"},
        {"--samples-per-area 1e7", "compare: samples per area 1e+07 asks for"},
    };
    for (const Case& c : cases) {
        const auto r = test::run_shell("timeout 60 " + test::cli_path() + " compare " + a + " " + a + " " + c.args);
        EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.err;  // 124: it did not end; 134: it aborted
        EXPECT_TRUE(test::one_line(r.err)) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    }
}

TEST(Bench, TimesAVolumeFileAtItsIsoValueAsExtractMeshesIt) {
    const auto dir = test::scratch_dir("bench");
    const auto raw = dir / "ball.raw";
    {
        // A u8 ball off centre, 23 x 19 x 17: odd sizes, its own sample type.
        std::ofstream f(raw, std::ios::binary);
        for (int k = 0; k < 17; ++k)
            for (int j = 0; j < 19; ++j)
                for (int i = 0; i < 23; ++i) {
                    const double d = std::sqrt((i - 10.3) * (i - 10.3) + (j - 9.1) * (j - 9.1) + (k - 7.7) * (k - 7.7));
                    f.put(char(std::clamp(int(250 - 25 * d), 0, 255)));
                }
    }
    const std::string file = raw.string() + " --raw-dims 23,19,17 --raw-type u8 --iso 100.5";
    const auto r = run_cli("bench " + file + " --devices cpu,lavapipe --methods mc,ccl --repeat 2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rows = nlohmann::json::parse(r.out)["bench"];
    ASSERT_EQ(rows.size(), 4u);
    for (const auto& row : rows) {
        const std::string device = row["device"] == "cpu" ? "cpu" : "lavapipe", method = row["method"];
        const auto e = run_cli("extract " + file + " --device " + device + " --method " + method + " --json");
        ASSERT_EQ(e.exit_code, 0) << e.err;
        EXPECT_EQ(row["triangles"], nlohmann::json::parse(e.out)["triangles"]) << device << " " << method;
        EXPECT_GT(row["triangles"].get<long>(), 100);
        EXPECT_EQ(row["field"], "ball.raw");
        EXPECT_EQ(row["iso"].get<double>(), 100.5);
        EXPECT_GT(row["seconds"].get<double>(), 0.0);
        EXPECT_GE(row["first_seconds"].get<double>(), row["seconds"].get<double>());
    }
}

TEST(Bench, RefusesOptionsThatNeedAFileWithoutOne) {
    for (const char* args : {"bench --iso 3 --devices cpu --grid 8", "bench --raw-dims 8,8,8 --devices cpu --grid 8"}) {
        const auto r = run_cli(args);
        EXPECT_NE(r.exit_code, 0) << args;
        EXPECT_TRUE(test::one_line(r.err)) << r.err;
        EXPECT_NE(r.err.find("FILE"), std::string::npos) << r.err;
    }
    const auto sweep = run_cli("bench x.raw --raw-dims 8,8,8 --raw-type u8 --iso-sweep 2");
    EXPECT_NE(sweep.exit_code, 0);
    EXPECT_NE(sweep.err.find("--iso-sweep"), std::string::npos) << sweep.err;
}

// The tool starts itself once more with its heap on huge pages, and leaves
// a caller's own GLIBC_TUNABLES choice alone.
TEST(HeapPages, TheTunableIsAddedOnceAndACallersChoiceStands) {
    EXPECT_EQ(cli::tunables_with_huge_pages(nullptr), "glibc.malloc.hugetlb=1");
    EXPECT_EQ(cli::tunables_with_huge_pages(""), "glibc.malloc.hugetlb=1");
    EXPECT_EQ(cli::tunables_with_huge_pages("glibc.malloc.check=0"), "glibc.malloc.check=0:glibc.malloc.hugetlb=1");
    EXPECT_EQ(cli::tunables_with_huge_pages("glibc.malloc.hugetlb=1"), std::nullopt);
    EXPECT_EQ(cli::tunables_with_huge_pages("glibc.malloc.hugetlb=0:glibc.malloc.check=0"), std::nullopt);
}

TEST(HeapPages, TheRestartedToolRunsAsTheOneNotRestarted) {
    const auto plain = test::run_shell("env -u GLIBC_TUNABLES " + test::cli_path() + " devices");
    const auto chosen = test::run_shell("GLIBC_TUNABLES=glibc.malloc.hugetlb=0 " + test::cli_path() + " devices");
    const auto other = test::run_shell("GLIBC_TUNABLES=glibc.malloc.check=0 " + test::cli_path() + " devices");
    EXPECT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_EQ(chosen.exit_code, 0) << chosen.err;
    EXPECT_EQ(other.exit_code, 0) << other.err;
    EXPECT_EQ(plain.out, chosen.out);
    EXPECT_EQ(plain.out, other.out);
}

// A fake environment for drivers_for.
cli::Getenv env_of(std::map<std::string, std::string> vars) {
    return [vars = std::move(vars)](const char* name) -> const char* {
        const auto it = vars.find(name);
        return it == vars.end() ? nullptr : it->second.c_str();
    };
}

TEST(DriverSelect, LavapipeAloneIsLoadedWhereOnlyLavapipeIsAskedFor) {
    const auto dir = test::scratch_dir("driver-select");
    const auto icd = dir / "share" / "vulkan" / "icd.d";
    std::filesystem::create_directories(icd);
    std::ofstream(icd / "radeon_icd.x86_64.json") << "{}";
    const cli::Getenv env = env_of({{"HOME", dir.string()}, {"XDG_DATA_DIRS", (dir / "share").string()}});
    const auto dirs = cli::driver_manifest_dirs(env);
    EXPECT_NE(std::find(dirs.begin(), dirs.end(), icd.string()), dirs.end());
    // No lavapipe manifest where the loader looks: no filter, which would leave no driver.
    EXPECT_EQ(cli::drivers_for({"lavapipe"}, env, dirs), std::nullopt);
    std::ofstream(icd / "lvp_icd.x86_64.json") << "{}";
    EXPECT_EQ(cli::drivers_for({"lavapipe"}, env, dirs), "lvp_icd.*");
    EXPECT_EQ(cli::drivers_for({"cpu", "lavapipe", "reference"}, env, dirs), "lvp_icd.*");
    // A GPU, or auto, needs every driver; the host devices none.
    EXPECT_EQ(cli::drivers_for({"lavapipe", "gpu"}, env, dirs), std::nullopt);
    EXPECT_EQ(cli::drivers_for({"auto"}, env, dirs), std::nullopt);
    EXPECT_EQ(cli::drivers_for({"gpu:1"}, env, dirs), std::nullopt);
    EXPECT_EQ(cli::drivers_for({"cpu"}, env, dirs), std::nullopt);
    // The caller's own choice of drivers stands.
    for (const char* chosen : {"VK_LOADER_DRIVERS_SELECT", "VK_DRIVER_FILES", "VK_ICD_FILENAMES", "VK_ADD_DRIVER_FILES"})
        EXPECT_EQ(cli::drivers_for({"lavapipe"}, env_of({{chosen, "x"}, {"XDG_DATA_DIRS", (dir / "share").string()}}), dirs),
                  std::nullopt)
            << chosen;
}

TEST(DriverSelect, TheToolAskedForLavapipeOpensNoOtherDriver) {
    std::size_t others = 0;
    for (const auto& d : cli::driver_manifest_dirs([](const char* n) { return static_cast<const char*>(std::getenv(n)); })) {
        std::error_code ec;
        for (std::filesystem::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec))
            others += it->path().filename().string().rfind(cli::kLavapipeManifest, 0) != 0;
    }
    if (others == 0) GTEST_SKIP() << "no driver but lavapipe is installed";
    const auto dir = test::scratch_dir("driver-select-run");
    const auto run = [&](const std::string& env, const std::string& out) {
        return test::run_shell("env -u VK_DRIVER_FILES -u VK_ICD_FILENAMES " + env + " VK_LOADER_DEBUG=driver " +
                               test::cli_path() + " extract --object torus --grid 24 --device lavapipe -q -o " +
                               (dir / out).string());
    };
    const auto plain = run("-u VK_LOADER_DRIVERS_SELECT", "plain.ply");
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_NE(plain.err.find("not selected by env var"), std::string::npos) << plain.err;
    EXPECT_NE(plain.err.find("libvulkan_lvp"), std::string::npos) << plain.err;
    // A caller's own choice, every driver, is kept.
    const auto all = run("VK_LOADER_DRIVERS_SELECT='*'", "all.ply");
    ASSERT_EQ(all.exit_code, 0) << all.err;
    EXPECT_EQ(all.err.find("not selected by env var"), std::string::npos) << all.err;
    const std::string mesh = file_bytes(dir / "plain.ply");
    EXPECT_GT(mesh.size(), 1000u);
    EXPECT_EQ(mesh, file_bytes(dir / "all.ply"));
}

}  // namespace
}  // namespace vkiso
