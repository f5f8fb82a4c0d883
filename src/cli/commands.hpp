// vkiso's commands, one file each. Each registers its subcommand on the app.
#pragma once

#include <CLI/CLI.hpp>

namespace vkiso::cli {

void add_extract(CLI::App& app);
void add_measure(CLI::App& app);
void add_compare(CLI::App& app);
void add_study(CLI::App& app);
void add_devices(CLI::App& app);
void add_bench(CLI::App& app);
void add_info(CLI::App& app);
void add_render(CLI::App& app);

}  // namespace vkiso::cli
