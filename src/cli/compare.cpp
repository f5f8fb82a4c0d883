// vkiso compare: Metro's comparison of two meshes (the paper's §3.1, §3.2):
// Hausdorff distance both ways and symmetrical, mean and RMS.
#include "commands.hpp"
#include "json_out.hpp"

#include <core/threads.hpp>
#include <io/mesh/mesh_readers.hpp>
#include <measure/measure.hpp>
#include <vkiso/vkiso.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace vkiso::cli {

namespace {

struct CompareArgs {
    std::string a, b;
    double samples_per_area = 0.0;
    unsigned threads = 0;
    bool json = false;
};

nlohmann::json side_json(const measure::OneSided& s) {
    return {{"max", s.max},         {"mean", s.mean},
            {"rms", s.rms},         {"samples", s.samples},
            {"vertex_samples", s.vertex_samples}, {"edge_samples", s.edge_samples},
            {"face_samples", s.face_samples},     {"samples_per_area", s.samples_per_area}};
}

void run_compare(const CompareArgs& a) {
    if (a.samples_per_area < 0.0) throw Error("compare: --samples-per-area must not be negative");
    checked_thread_count(a.threads, "compare", "--threads");  // before the meshes are read
    const Mesh ma = io::read_mesh(a.a), mb = io::read_mesh(a.b);
    const auto start = std::chrono::steady_clock::now();
    const measure::Comparison c = measure::compare(ma, mb, {a.samples_per_area, a.threads});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (a.json) {
        print_json(nlohmann::json{{"a", a.a},
                                  {"b", a.b},
                                  {"hausdorff", c.hausdorff},
                                  {"forward", side_json(c.forward)},
                                  {"backward", side_json(c.backward)},
                                  {"seconds", seconds}});
        return;
    }
    std::printf("forward  (A -> B): max %.6f  mean %.6f  RMS %.6f  (%zu samples)\n", c.forward.max, c.forward.mean,
                c.forward.rms, c.forward.samples);
    std::printf("backward (B -> A): max %.6f  mean %.6f  RMS %.6f  (%zu samples)\n", c.backward.max, c.backward.mean,
                c.backward.rms, c.backward.samples);
    std::printf("Hausdorff distance: %.6f  (%.3f s)\n", c.hausdorff, seconds);
}

}  // namespace

void add_compare(CLI::App& app) {
    auto args = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand("compare", "Hausdorff (both ways), mean and RMS distance between two meshes");
    cmd->add_option("a", args->a, "The first mesh (" + io::mesh_reader_extensions() + ")")->required();
    cmd->add_option("b", args->b, "The second mesh (" + io::mesh_reader_extensions() + ")")->required();
    cmd->add_option("--samples-per-area", args->samples_per_area,
                    "Metro's sampling density per unit area; 0: Metro's default, 10 samples per face of the larger mesh")
        ->capture_default_str();
    cmd->add_option("--threads", args->threads, "Worker threads; 0: one per hardware thread")->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
    cmd->callback([args] { run_compare(*args); });
}

}  // namespace vkiso::cli
