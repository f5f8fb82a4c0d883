// The one way every command (and vkiso-mpi) prints its --json object.
#pragma once

#include <nlohmann/json.hpp>

#include <iostream>

namespace vkiso::cli {

// One line of JSON on stdout. Paths are bytes on Linux, JSON strings are
// Unicode: a byte sequence that is not UTF-8 (a Latin-1 file name) is
// written as U+FFFD, the choice of Rust's to_string_lossy, so the figures
// always print; the path itself is the one the user gave.
inline void print_json(const nlohmann::json& j) {
    std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace vkiso::cli
