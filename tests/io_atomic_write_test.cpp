// An output file is complete or absent, however the run ends: a failed write
// (`ulimit -f`), a signal mid-write (SIGTERM, SIGINT, SIGHUP) or an error
// leaves no OUT.tmp-PID behind; an output path that is a symbolic link is
// written through, the link kept.
#include "cli_runner.hpp"

#include <io/atomic_file.hpp>
#include <vkiso/vkiso.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <set>
#include <thread>

namespace vkiso {
namespace {

namespace fs = std::filesystem;

std::set<std::string> listing(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(e.path().lexically_relative(dir).string());
    return names;
}

bool has_temporary(const fs::path& dir) {
    for (const auto& name : listing(dir))
        if (name.find(".tmp-") != std::string::npos) return true;
    return false;
}

TEST(InterruptedWrite, FileSizeLimitFailsCleanlyWithTheReason) {
    const auto dir = test::scratch_dir("ulimit-f");
    // A mesh of megabytes against a limit of about 100 kB: SIGXFSZ would kill
    // the process, so the writer ignores it and reports EFBIG.
    const auto r = test::run_shell("ulimit -f 200; exec " + test::cli_path() +
                                   " extract --object sphere --grid 128 --method ccl --device cpu -o " +
                                   (dir / "out.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_LT(r.exit_code, 128) << "killed by a signal";
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("out.ply"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_TRUE(listing(dir).empty()) << "left " << *listing(dir).begin();
}

class SignalMidWrite : public ::testing::TestWithParam<int> {};

TEST_P(SignalMidWrite, KillsTheRunAndRemovesTheTemporary) {
    const int sig = GetParam();
    const auto dir = test::scratch_dir("signal-" + std::to_string(sig));
    const std::string cli = test::cli_path(), out = (dir / "out.ply").string();
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        // Default actions, whatever the test runner ignores; quiet.
        for (int s : {SIGINT, SIGTERM, SIGHUP}) std::signal(s, SIG_DFL);
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::setenv("VKISO_TEST_PAUSE_WRITE_MS", "20000", 1);  // hold still once the temporary has bytes
        ::execl(cli.c_str(), cli.c_str(), "extract", "--object", "sphere", "--grid", "64", "--method", "mc",
                "--device", "cpu", "-q", "-o", out.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    bool seen = false;
    for (int i = 0; i < 3000 && !seen; ++i) {  // up to 30 s for the extraction to reach its write
        seen = has_temporary(dir);
        if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (seen) std::this_thread::sleep_for(std::chrono::milliseconds(50));  // inside the write
    ::kill(child, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(seen) << "the write never began";
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig) << "the run must still end by the signal";
    EXPECT_TRUE(listing(dir).empty()) << "left " << *listing(dir).begin();
}

INSTANTIATE_TEST_SUITE_P(Signals, SignalMidWrite, ::testing::Values(SIGTERM, SIGINT, SIGHUP), [](const auto& info) {
    return std::string(info.param == SIGTERM ? "SIGTERM" : info.param == SIGINT ? "SIGINT" : "SIGHUP");
});

TEST(InterruptedWrite, AnExceptionFromTheWriterRemovesTheTemporary) {
    const auto dir = test::scratch_dir("throwing-writer");
    EXPECT_THROW(io::write_atomically(dir / "x.bin",
                                      [](std::ostream& out) {
                                          out << std::string(1 << 20, 'x');
                                          throw std::runtime_error("no more");
                                      }),
                 Error);
    EXPECT_TRUE(listing(dir).empty());
}

TEST(SymlinkOutput, IsWrittenThroughAndTheLinkKept) {
    const auto dir = test::scratch_dir("symlink");
    fs::create_directories(dir / "real");
    {
        std::ofstream old(dir / "real" / "target.ply");
        old << "old contents";
    }
    fs::create_symlink("real/target.ply", dir / "link.ply");  // relative, from the link's folder
    fs::create_symlink("link.ply", dir / "chain.ply");        // a link to a link
    for (const char* name : {"link.ply", "chain.ply"}) {
        const auto r = test::run_cli("extract --object sphere --grid 16 --device cpu -o " + (dir / name).string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(fs::is_symlink(dir / name)) << name << " was replaced by a regular file";
        EXPECT_EQ(fs::read_symlink(dir / "link.ply"), "real/target.ply");
        std::ifstream f(dir / "real" / "target.ply");
        std::string first;
        std::getline(f, first);
        EXPECT_EQ(first, "ply") << name;
        EXPECT_EQ(listing(dir), (std::set<std::string>{"chain.ply", "link.ply", "real", "real/target.ply"}));
    }
}

TEST(SymlinkOutput, ADanglingLinkGetsItsTargetCreated) {
    const auto dir = test::scratch_dir("dangling");
    fs::create_symlink("made.ply", dir / "link.ply");
    const auto r = test::run_cli("extract --object sphere --grid 16 --device cpu -o " + (dir / "link.ply").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir / "link.ply"));
    EXPECT_TRUE(fs::is_regular_file(dir / "made.ply"));
    EXPECT_EQ(listing(dir), (std::set<std::string>{"link.ply", "made.ply"}));
}

TEST(SymlinkOutput, ALinkLoopIsRefusedWithOneLine) {
    const auto dir = test::scratch_dir("loop");
    fs::create_symlink("b.ply", dir / "a.ply");
    fs::create_symlink("a.ply", dir / "b.ply");
    const auto r = test::run_cli("extract --object sphere --grid 16 --device cpu -o " + (dir / "a.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("symbolic links"), std::string::npos) << r.err;
    EXPECT_EQ(listing(dir), (std::set<std::string>{"a.ply", "b.ply"}));
}

}  // namespace
}  // namespace vkiso
