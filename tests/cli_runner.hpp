// Runs the vkiso command line from a test and captures what it prints.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace vkiso::test {

struct CliResult {
    int exit_code = -1;
    std::string out, err;
};

// The vkiso binary's path, from $VKISO_CLI.
inline std::string cli_path() {
    const char* cli = std::getenv("VKISO_CLI");
    if (!cli) throw std::runtime_error("VKISO_CLI is not set (run the tests through ctest)");
    return cli;
}

// Runs `command` with sh, capturing its stdout and stderr.
inline CliResult run_shell(const std::string& command) {
    const auto dir = std::filesystem::temp_directory_path();
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(std::rand());
    const auto out = dir / ("vkiso-out-" + tag), err = dir / ("vkiso-err-" + tag);
    const std::string cmd = "(" + command + ") >" + out.string() + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    auto slurp = [](const std::filesystem::path& p) {
        std::ifstream f(p);
        std::stringstream s;
        s << f.rdbuf();
        return s.str();
    };
    CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(out), slurp(err)};
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

// `args` is appended to the vkiso binary's path as shell words.
inline CliResult run_cli(const std::string& args) { return run_shell(cli_path() + " " + args); }

// A fresh empty directory for one test's files.
inline std::filesystem::path scratch_dir(const std::string& name) {
    const auto d = std::filesystem::temp_directory_path() / ("vkiso-test-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

inline bool one_line(const std::string& s) {
    return !s.empty() && s.find('\n') == s.size() - 1;
}

}  // namespace vkiso::test
