// vkiso's commands, one file each. Each registers its subcommand on the app.
#pragma once

#include <CLI/CLI.hpp>

namespace vkiso::cli {

void add_extract(CLI::App& app);

}  // namespace vkiso::cli
