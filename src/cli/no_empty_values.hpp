// One rule for every command line of vkiso (and vkiso-mpi): an option's value
// may not be empty. CLI11 assigns T{} for an empty value, so `--iso ''` was
// iso 0, `--threads ''` 0 threads and `-o ''` no output at all.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace vkiso::cli {

// Adds the check to every option that takes a value (flags take none) of
// `app` and of all its subcommands; call once every option is declared.
inline void refuse_empty_values(CLI::App& app) {
    for (CLI::Option* option : app.get_options())
        if (option->get_type_size_max() > 0)
            option->check(CLI::Validator(
                [](std::string& value) { return value.empty() ? std::string("an empty value is not allowed") : std::string(); },
                "", "NONEMPTY"));
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}

}  // namespace vkiso::cli
