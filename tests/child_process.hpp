// Runs a piece of a test in a forked child, so a limit it sets (an address
// space, a file size) does not bind the test runner; the child's exit code
// says what happened.
#pragma once

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace vkiso::test {

// The exit code of a child that runs `body` and exits with what it returns;
// -1 when the child did not exit normally.
template <class Body>
int exit_code_in_child(Body body) {
    const pid_t child = ::fork();
    if (child < 0) return -1;
    if (child == 0) ::_exit(body());
    int status = 0;
    if (::waitpid(child, &status, 0) != child || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
}

// The peak resident memory of this process so far, in bytes.
inline long peak_resident_bytes() {
    rusage usage{};
    ::getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss * 1024L;
}

}  // namespace vkiso::test
