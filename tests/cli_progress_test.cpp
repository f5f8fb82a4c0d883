// The progress line: drawn only on a terminal, only after its delay, never
// with --quiet, and erased when the work ends.
#include <cli/progress.hpp>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <string>
#include <thread>
#include <unistd.h>

namespace vkiso {
namespace {

using namespace std::chrono_literals;

// A pseudo-terminal: writes to `slave` can be read from `master`.
struct Pty {
    int master = -1, slave = -1;
    Pty() {
        master = ::posix_openpt(O_RDWR | O_NOCTTY);
        if (master < 0 || ::grantpt(master) || ::unlockpt(master)) throw std::runtime_error("no pseudo-terminal");
        slave = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
        if (slave < 0) throw std::runtime_error("cannot open the pseudo-terminal");
    }
    ~Pty() {
        ::close(slave);
        ::close(master);
    }
    std::string drain() const {
        std::string out;
        char buf[4096];
        pollfd p{master, POLLIN, 0};
        while (::poll(&p, 1, 50) > 0 && (p.revents & POLLIN)) {
            const auto n = ::read(master, buf, sizeof buf);
            if (n <= 0) break;
            out.append(buf, std::size_t(n));
        }
        return out;
    }
};

TEST(Progress, DrawsOnATerminalOnceTheWorkOutlastsTheDelayAndErasesItself) {
    Pty pty;
    {
        Progress p(true, pty.slave, 100ms);
        ASSERT_TRUE(p.active());
        p.stage("reading test.nii");
        p.update(0.5);
        std::this_thread::sleep_for(400ms);
    }
    const std::string out = pty.drain();
    EXPECT_NE(out.find("reading test.nii"), std::string::npos) << out;
    EXPECT_NE(out.find(" 50%"), std::string::npos) << out;
    EXPECT_EQ(out.substr(out.size() - 4), "\r\033[K") << "the line is erased at the end";
}

TEST(Progress, DrawsNothingBeforeTheDelay) {
    Pty pty;
    {
        Progress p(true, pty.slave, 5000ms);
        p.stage("quick");
        std::this_thread::sleep_for(300ms);
    }
    EXPECT_EQ(pty.drain(), "");
}

TEST(Progress, QuietOrNotATerminalDrawsNothing) {
    Pty pty;
    {
        Progress quiet(false, pty.slave, 0ms);
        EXPECT_FALSE(quiet.active());
        quiet.stage("quiet");
        std::this_thread::sleep_for(300ms);
    }
    EXPECT_EQ(pty.drain(), "");
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    {
        Progress piped(true, fds[1], 0ms);
        EXPECT_FALSE(piped.active()) << "a pipe is not a terminal";
        piped.stage("piped");
        std::this_thread::sleep_for(300ms);
    }
    ::close(fds[1]);
    char c;
    EXPECT_EQ(::read(fds[0], &c, 1), 0) << "nothing was written to the pipe";
    ::close(fds[0]);
}

}  // namespace
}  // namespace vkiso
