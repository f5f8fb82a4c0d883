#include "commands.hpp"
#include "heap_pages.hpp"
#include "no_empty_values.hpp"

#include <vkiso/vkiso.hpp>

#include <cstdio>
#include <exception>
#include <new>

int main(int argc, char** argv) {
    vkiso::cli::restart_with_huge_page_heap(argv);
    CLI::App app{"vkiso: iso-surface extraction with Vulkan compute, and how good the surfaces are"};
    app.require_subcommand(1);
    vkiso::cli::add_extract(app);
    vkiso::cli::add_measure(app);
    vkiso::cli::add_compare(app);
    vkiso::cli::add_study(app);
    vkiso::cli::add_devices(app);
    vkiso::cli::add_bench(app);
    vkiso::cli::add_info(app);
    vkiso::cli::add_render(app);
    vkiso::cli::refuse_empty_values(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "vkiso: error: %s\n", e.what());
        return 2;
    } catch (const std::bad_alloc&) {
        // A size no check foresaw still ends in one line that names the command.
        const auto commands = app.get_subcommands();
        std::fprintf(stderr, "vkiso: error: %s: out of memory: the input needs more memory than this process may have\n",
                     commands.empty() ? "vkiso" : commands.front()->get_name().c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vkiso: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
