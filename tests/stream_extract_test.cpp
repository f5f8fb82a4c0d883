// vkiso extract --memory-limit (docs/streaming.md): a volume streamed a slab
// of planes at a time gives the in-memory path's file byte for byte, from
// every streamed format, for every method, on cpu and lavapipe, with the
// process's peak memory within the limit; a limit too small for one plane,
// a signal and a full file system leave no file.
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace vkiso::test {
// Under AddressSanitizer the program holds about 96 MiB before it reads a
// sample (the sanitizer's shadow memory and larger code), and
// --memory-limit counts it: the limits these tests set are sized for the
// program as built without it, where they run (the plain build's ctest).
// The sanitized suite skips them, saying why.
#if defined(__SANITIZE_ADDRESS__)
#define SKIP_UNDER_ASAN() GTEST_SKIP() << "AddressSanitizer's own ~96 MiB exceed the --memory-limit this test sets"
#else
#define SKIP_UNDER_ASAN() (void)0
#endif

namespace {

namespace fs = std::filesystem;

constexpr const char* kMethods[] = {"mc", "mt5", "mt6", "ccl", "mc33"};

// A sparse sphere of u8 samples: 0 outside, 255 inside, a ramp of a few
// samples across its surface; written a plane at a time.
struct Sphere {
    std::size_t nx, ny, nz;
    std::vector<unsigned char> plane(std::size_t k) const {
        std::vector<unsigned char> p(nx * ny);
        const double cx = 0.5 * double(nx) + 0.3, cy = 0.5 * double(ny), cz = 0.5 * double(nz) - 0.2;
        const double r = 0.4 * double(std::min({nx, ny, nz}));
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) {
                const double d = std::sqrt((double(i) - cx) * (double(i) - cx) + (double(j) - cy) * (double(j) - cy) +
                                           (double(k) - cz) * (double(k) - cz));
                const double v = 128.0 + (r - d) * 40.0;
                p[i + nx * j] = static_cast<unsigned char>(v < 0 ? 0 : v > 255 ? 255 : v);
            }
        return p;
    }
    std::string dims() const { return std::to_string(nx) + "," + std::to_string(ny) + "," + std::to_string(nz); }
};

// The sphere in one of the streamed formats, by the file's name ending.
void write_volume(const fs::path& path, const Sphere& s) {
    const std::string name = path.filename().string();
    const auto ends = [&](const std::string& e) { return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0; };
    std::string header;
    if (ends(".nii") || ends(".nii.gz")) {
        std::string h(352, '\0');
        const auto put = [&](std::size_t at, auto v) { std::memcpy(&h[at], &v, sizeof v); };
        put(0, std::int32_t(348));
        const std::int16_t dim[8] = {3, std::int16_t(s.nx), std::int16_t(s.ny), std::int16_t(s.nz), 1, 1, 1, 1};
        std::memcpy(&h[40], dim, sizeof dim);
        put(70, std::int16_t(2));  // u8
        put(72, std::int16_t(8));
        const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
        std::memcpy(&h[76], pixdim, sizeof pixdim);
        put(108, 352.0f);
        if (name.find("scaled") != std::string::npos) put(112, 2.0f), put(116, -1.0f);  // converted to f32
        put(254, std::int16_t(1));  // sform: the identity, shifted
        const float srow[12] = {1, 0, 0, -3, 0, 1, 0, 2, 0, 0, 1, 5};
        std::memcpy(&h[280], srow, sizeof srow);
        std::memcpy(&h[344], "n+1\0", 4);
        header = h;
    } else if (ends(".nrrd")) {
        header = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: " + std::to_string(s.nx) + " " + std::to_string(s.ny) + " " +
                 std::to_string(s.nz) + "\nencoding: raw\nspace: left-posterior-superior\n"
                 "space directions: (1,0,0) (0,1,0) (0,0,-1)\nspace origin: (1,2,3)\nkinds: domain domain domain\n\n";
    } else if (ends(".mha")) {
        header = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = False\n"
                 "TransformMatrix = -1 0 0 0 -1 0 0 0 1\nOffset = 1 2 3\nElementSpacing = 1 1 2\nDimSize = " +
                 std::to_string(s.nx) + " " + std::to_string(s.ny) + " " + std::to_string(s.nz) +
                 "\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n";
    }
    if (ends(".gz")) {
        gzFile gz = gzopen(path.c_str(), "wb1");
        ASSERT_NE(gz, nullptr);
        gzwrite(gz, header.data(), unsigned(header.size()));
        for (std::size_t k = 0; k < s.nz; ++k) {
            const auto p = s.plane(k);
            gzwrite(gz, p.data(), unsigned(p.size()));
        }
        gzclose(gz);
        return;
    }
    std::ofstream out(path, std::ios::binary);
    out << header;
    for (std::size_t k = 0; k < s.nz; ++k) {
        const auto p = s.plane(k);
        out.write(reinterpret_cast<const char*>(p.data()), std::streamsize(p.size()));
    }
}

std::string raw_options(const fs::path& path, const Sphere& s) {
    return path.extension() == ".raw" ? " --raw-dims " + s.dims() + " --raw-type u8" : "";
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// Runs the command line with `args` (split at spaces) and waits for it: its
// exit code and its peak resident memory (the child's ru_maxrss).
struct Measured {
    int exit_code = -1;
    long peak_bytes = 0;
    std::string err;
};
Measured run_measured(const std::string& args, const fs::path& dir, int signal_when_part_appears = 0) {
    std::vector<std::string> words{cli_path()};
    std::istringstream in(args);
    for (std::string w; in >> w;) words.push_back(w);
    const fs::path err = dir / "stderr.txt";
    const pid_t child = ::fork();
    if (child == 0) {
        const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
        ::dup2(fd, 2);
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        std::vector<char*> argv;
        for (auto& w : words) argv.push_back(w.data());
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    if (signal_when_part_appears) {
        // Once a part file of the streamed mesh exists, the signal comes mid-stream.
        for (int tries = 0; tries < 20000; ++tries) {
            bool part = false;
            for (const auto& e : fs::directory_iterator(dir))
                if (e.path().filename().string().find(".vertices-") != std::string::npos) part = true;
            if (part) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        ::kill(child, signal_when_part_appears);
    }
    int status = 0;
    rusage usage{};
    ::wait4(child, &status, 0, &usage);
    Measured r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.peak_bytes = usage.ru_maxrss * 1024L;
    r.err = slurp(err);
    return r;
}

// What the directory holds besides the input files and stderr.
std::vector<std::string> outputs_in(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string n = e.path().filename().string();
        if (n.find("in.") != 0 && n != "stderr.txt") names.push_back(n);
    }
    return names;
}

constexpr long kSlackBytes = 4L << 20;  // the "fixed few MiB" beyond the limit

// Streamed under `limit`, then in memory (both `vkiso extract` with `common`):
// the same bytes, and the streamed run's peak memory within the limit.
void expect_streamed_equals_in_memory(const fs::path& dir, const std::string& common, const std::string& what,
                                      const std::string& limit, long limit_bytes) {
    const Measured streamed = run_measured("extract " + common + " --memory-limit " + limit + " -o " + (dir / "st.ply").string(), dir);
    ASSERT_EQ(streamed.exit_code, 0) << what << ": " << streamed.err;
    EXPECT_LE(streamed.peak_bytes, limit_bytes + kSlackBytes) << what << ": peak " << streamed.peak_bytes / 1024 << " KiB";
    const Measured whole = run_measured("extract " + common + " -o " + (dir / "mem.ply").string(), dir);
    ASSERT_EQ(whole.exit_code, 0) << whole.err;
    const std::string a = slurp(dir / "st.ply"), b = slurp(dir / "mem.ply");
    EXPECT_GT(a.size(), 1000u);
    EXPECT_TRUE(a == b) << what << ": the streamed file differs";
    fs::remove(dir / "st.ply");
    fs::remove(dir / "mem.ply");
}

void expect_streamed_equals_in_memory(const fs::path& dir, const fs::path& input, const Sphere& s, const std::string& method,
                                      const std::string& device, const std::string& limit, long limit_bytes) {
    const std::string common = input.string() + raw_options(input, s) + " --iso 127.5 --method " + method + " --device " + device + " -q";
    expect_streamed_equals_in_memory(dir, common, input.filename().string() + " " + method + " on " + device, limit, limit_bytes);
}

TEST(StreamExtract, AVolumeTenTimesTheLimitIsStreamedWithinItAndGivesTheInMemoryBytesForEveryMethod) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-large");
    // 384 MiB of u8 samples; thin planes, so that a slab of them takes most of
    // the tenth of it left beside the program's own 20 MiB.
    const Sphere s{512, 512, 1536};
    const fs::path raw = dir / "in.raw";
    write_volume(raw, s);
    const long limit = long(s.nx * s.ny * s.nz / 10);
    for (const char* m : kMethods)
        expect_streamed_equals_in_memory(dir, raw, s, m, "cpu", std::to_string(limit), limit);
    fs::remove_all(dir);
}

TEST(StreamExtract, EveryStreamedFormatOfALargeVolumeGivesTheInMemoryBytes) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-formats");
    const Sphere s{512, 512, 1536};
    const long limit = long(s.nx * s.ny * s.nz / 10);
    for (const char* name : {"in.nii", "in.nii.gz", "in.nrrd", "in.mha"}) {
        write_volume(dir / name, s);
        expect_streamed_equals_in_memory(dir, dir / name, s, "mc", "cpu", std::to_string(limit), limit);
        fs::remove(dir / name);
    }
    fs::remove_all(dir);
}

TEST(StreamExtract, EveryMethodFromEveryFormatInThinSlabsGivesTheInMemoryBytes) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-small");
    const Sphere s{120, 100, 90};
    for (const char* name : {"in.raw", "in.nii", "in.nii.gz", "in.nrrd", "in.mha", "in.scaled.nii", "in.scaled.nii.gz"}) {
        write_volume(dir / name, s);
        // Room for slabs of a few planes only.
        for (const char* m : kMethods) expect_streamed_equals_in_memory(dir, dir / name, s, m, "cpu", "27M", 27L << 20);
    }
    fs::remove_all(dir);
}

TEST(StreamExtract, OnLavapipeEveryMethodGivesTheInMemoryBytesWithinTheLimit) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-lavapipe");
    const Sphere s{200, 180, 400};
    const fs::path input = dir / "in.nii.gz";
    write_volume(input, s);
    // lavapipe's set-up (LLVM, the pipelines) holds about 90 MiB of the
    // limit, and a slab's buffers 30 to 45 MiB more; the slabs' planes get
    // what is left, a few slabs' worth.
    for (const char* m : kMethods) expect_streamed_equals_in_memory(dir, input, s, m, "lavapipe", "160M", 160L << 20);
    fs::remove_all(dir);
}

// A gyroid of f32 samples, sin x cos y + sin y cos z + sin z cos x with a
// wavelength of 16 samples: a dense surface, whose mesh a point (ccl: some 15
// bytes) is many times what the first slab is planned for (a sparse one's).
void write_gyroid(const fs::path& path, std::size_t n) {
    std::ofstream out(path, std::ios::binary);
    const double w = 2 * 3.14159265358979 / 16.0;
    std::vector<float> plane(n * n);
    for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t j = 0; j < n; ++j)
            for (std::size_t i = 0; i < n; ++i)
                plane[i + n * j] = float(std::sin(w * double(i)) * std::cos(w * double(j)) + std::sin(w * double(j)) * std::cos(w * double(k)) +
                                         std::sin(w * double(k)) * std::cos(w * double(i)));
        out.write(reinterpret_cast<const char*>(plane.data()), std::streamsize(plane.size() * sizeof(float)));
    }
}

TEST(StreamExtract, ADenseSurfaceIsCutIntoThinnerSlabsWithinTheLimitAndGivesTheInMemoryBytes) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-dense");
    const fs::path raw = dir / "in.raw";
    write_gyroid(raw, 128);  // 8 MiB of samples; ccl's mesh is 120 MB, mc's 29
    for (const char* m : kMethods)
        expect_streamed_equals_in_memory(dir, raw.string() + " --raw-dims 128,128,128 --raw-type f32 --iso 0.1 --device cpu -q --method " + m,
                                         std::string("dense ") + m + " on cpu", "64M", 64L << 20);
    for (const char* m : {"mc", "ccl"})
        expect_streamed_equals_in_memory(dir, raw.string() + " --raw-dims 128,128,128 --raw-type f32 --iso 0.1 --device lavapipe -q --method " + m,
                                         std::string("dense ") + m + " on lavapipe", "192M", 192L << 20);
    fs::remove_all(dir);
}

// Where the limit leaves room for the samples but not for a slab's mesh
// of one plane: the error says so, by how much, and no file is left.
TEST(StreamExtract, ALimitTooSmallForOnePlanesMeshSaysByHowMuchAndLeavesNoFile) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-dense-small");
    const fs::path raw = dir / "in.raw";
    write_gyroid(raw, 160);
    const Measured r = run_measured("extract " + raw.string() + " --raw-dims 160,160,160 --raw-type f32 --iso 0.1 --method ccl --device cpu "
                                    "--memory-limit 26M -q -o " + (dir / "out.ply").string(), dir);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("--memory-limit 26.0 MiB is too small for " + raw.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("more than the limit"), std::string::npos) << r.err;
    EXPECT_EQ(outputs_in(dir), std::vector<std::string>{}) << r.err;
    fs::remove_all(dir);
}

TEST(StreamExtract, ALimitTooSmallForOnePlaneSaysByHowMuchAndLeavesNoFile) {
    const fs::path dir = scratch_dir("stream-small-limit");
    const Sphere s{400, 400, 20};
    write_volume(dir / "in.raw", s);
    const Measured r = run_measured("extract " + (dir / "in.raw").string() + raw_options(dir / "in.raw", s) +
                                   " --iso 127.5 --device cpu --memory-limit 20M -q -o " + (dir / "out.ply").string(),
                               dir);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("--memory-limit 20.0 MiB is too small for"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("more than the limit"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("one plane of 400x400 u8"), std::string::npos) << r.err;
    EXPECT_TRUE(one_line(r.err)) << r.err;
    EXPECT_TRUE(outputs_in(dir).empty());
    fs::remove_all(dir);
}

TEST(StreamExtract, ASignalDuringAStreamedWriteLeavesNoFile) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-signal");
    const Sphere s{400, 400, 400};
    write_volume(dir / "in.raw", s);
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
        const Measured r = run_measured("extract " + (dir / "in.raw").string() + raw_options(dir / "in.raw", s) +
                                       " --iso 127.5 --method ccl --device cpu --memory-limit 30M -q -o " + (dir / "out.ply").string(),
                                   dir, sig);
        EXPECT_EQ(r.exit_code, 128 + sig) << r.err;
        EXPECT_TRUE(outputs_in(dir).empty()) << outputs_in(dir).front();
    }
    fs::remove_all(dir);
}

TEST(StreamExtract, AFileSizeLimitDuringAStreamedWriteGivesAnErrorAndLeavesNoFile) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-fsize");
    const Sphere s{200, 200, 200};
    write_volume(dir / "in.raw", s);
    const CliResult r = run_shell("ulimit -f 2000; " + cli_path() + " extract " + (dir / "in.raw").string() +
                                  raw_options(dir / "in.raw", s) + " --iso 127.5 --method ccl --device cpu --memory-limit 40M -q -o " +
                                  (dir / "out.ply").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_TRUE(outputs_in(dir).empty());
    fs::remove_all(dir);
}

TEST(StreamExtract, AFullDiskDuringAStreamedWriteGivesAnErrorAndLeavesNoFile) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-full");
    const Sphere s{200, 200, 200};
    write_volume(dir / "in.raw", s);
    const fs::path full = dir / "full";
    fs::create_directories(full);
    if (run_shell("mount -t tmpfs -o size=1m tmpfs " + full.string()).exit_code != 0) {
        fs::remove_all(dir);
        GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
    }
    const CliResult r = run_cli("extract " + (dir / "in.raw").string() + raw_options(dir / "in.raw", s) +
                                " --iso 127.5 --method ccl --device cpu --memory-limit 40M -q -o " + (full / "out.ply").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(full));
    run_shell("umount " + full.string());
    fs::remove_all(dir);
}

TEST(StreamExtract, MemoryLimitsThatAreNotSizesAreRefused) {
    SKIP_UNDER_ASAN();
    for (const char* bad : {"0", "garbage", "12X", "-5M", "1.2.3G", "0.1", "99999999999T"}) {
        const CliResult r = run_cli(std::string("extract --object sphere --grid 16 --device cpu --memory-limit ") + bad);
        EXPECT_EQ(r.exit_code, 1) << bad;
        EXPECT_NE(r.err.find("--memory-limit"), std::string::npos) << bad << ": " << r.err;
        EXPECT_TRUE(one_line(r.err)) << r.err;
    }
    for (const char* good : {"64M", "64m", "65536K", "0.0625G", "64MiB", "67108864"}) {
        const CliResult r = run_cli(std::string("extract --object sphere --grid 16 --device cpu -q --json --memory-limit ") + good);
        EXPECT_EQ(r.exit_code, 0) << good << ": " << r.err;
        EXPECT_NE(r.out.find("\"memory_limit\":67108864"), std::string::npos) << good << ": " << r.out;
    }
}

TEST(StreamExtract, WhatCannotBeStreamedIsRefusedNamingWhy) {
    const fs::path dir = scratch_dir("stream-refused");
    const CliResult obj = run_cli("extract --object sphere --grid 16 --device cpu --memory-limit 64M -o " + (dir / "a.obj").string());
    EXPECT_EQ(obj.exit_code, 1);
    EXPECT_NE(obj.err.find("is not one (write .ply"), std::string::npos) << obj.err;
    const CliResult drop = run_cli("extract --object sphere --grid 16 --device cpu --memory-limit 64M --drop-degenerate");
    EXPECT_EQ(drop.exit_code, 1);
    EXPECT_NE(drop.err.find("--drop-degenerate"), std::string::npos) << drop.err;
    for (const char* step : {"--largest", "--smooth 5", "--decimate 0.5", "--optimize"}) {
        const CliResult post = run_cli(std::string("extract --object sphere --grid 16 --device cpu --memory-limit 64M ") + step);
        EXPECT_EQ(post.exit_code, 1) << step;
        EXPECT_NE(post.err.find("they cannot be streamed"), std::string::npos) << step << ": " << post.err;
    }
    EXPECT_TRUE(outputs_in(dir).empty());
    fs::remove_all(dir);
}

TEST(StreamExtract, AnObjectStreamedGivesTheInMemoryBytes) {
    SKIP_UNDER_ASAN();
    const fs::path dir = scratch_dir("stream-object");
    for (const char* m : kMethods) {
        const std::string common = std::string("extract --object torus:c=20,a=8 --grid 64,60,96 --device cpu -q --method ") + m;
        ASSERT_EQ(run_cli(common + " --memory-limit 30M -o " + (dir / "st.ply").string()).exit_code, 0);
        ASSERT_EQ(run_cli(common + " -o " + (dir / "mem.ply").string()).exit_code, 0);
        EXPECT_TRUE(slurp(dir / "st.ply") == slurp(dir / "mem.ply")) << m;
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace vkiso::test
