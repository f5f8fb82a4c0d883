// vkiso study: the paper's whole comparison, written as tables, figures and a
// report (SPEC §5, §7).
#include "commands.hpp"
#include "json_out.hpp"

#include <core/threads.hpp>
#include <study/study.hpp>
#include <vkiso/vkiso.hpp>

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace vkiso::cli {

namespace {

struct StudyArgs {
    study::StudyOptions options;
    std::string objects;
    std::string sweep = "2:30:0.25";
    std::string scan;
    bool no_scan = false, no_figures = false, json = false;
    bool post = false;  // --post: the study after extracting only (issue 30)
};

void run_study(StudyArgs& a) {
    study::StudyOptions o = a.options;
    checked_thread_count(o.threads, "study", "--threads");
    if (!a.objects.empty()) {
        std::stringstream s(a.objects);
        for (std::string item; std::getline(s, item, ';');)
            if (!item.empty()) o.objects.push_back(item);
    }
    double from = 0, to = 0, step = 0;
    char c1 = 0, c2 = 0;
    std::istringstream sweep(a.sweep);
    if (!(sweep >> from >> c1 >> to >> c2 >> step) || c1 != ':' || c2 != ':' || !sweep.eof())
        throw Error("study: --sweep '" + a.sweep + "' is not FROM:TO:STEP");
    o.sweep_from = from, o.sweep_to = to, o.sweep_step = step;
    if (a.post) {
        const nlohmann::json results = study::run_post_study(o, std::cerr);
        if (a.json) print_json(nlohmann::json{{"out", o.out.string()}, {"seconds", results["seconds"]},
                                              {"rows", results["rows"].size()}, {"mean_rank", results["mean_rank"]}});
        else std::cout << "study after extracting written to " << (o.out / "post.md").string() << "\n";
        return;
    }
    o.scan = a.no_scan ? std::filesystem::path() : a.scan.empty() ? study::default_scan() : std::filesystem::path(a.scan);
    o.figures = !a.no_figures;
    const nlohmann::json results = study::run_study(o, std::cerr);
    if (a.json) print_json(nlohmann::json{{"out", o.out.string()}, {"seconds", results["seconds"]},
                                          {"objects", results["objects"].size()},
                                          {"sweep_rows", results["sphere_sweep"].size()}});
    else std::cout << "study written to " << o.out.string() << "\n";
}

}  // namespace

void add_study(CLI::App& app) {
    auto a = std::make_shared<StudyArgs>();
    CLI::App* cmd = app.add_subcommand("study", "The paper's comparison: tables, figures and a report");
    cmd->add_option("--out", a->options.out, "Directory to write into")->capture_default_str();
    cmd->add_option("--grid", a->options.grid, "Grid size N (N^3) for the objects")->capture_default_str();
    cmd->add_option("--objects", a->objects,
                    "Object specs separated by ';' (e.g. 'sphere;torus:c=20,a=8'); default: all six");
    cmd->add_option("--sweep", a->sweep, "The sphere radius sweep FROM:TO:STEP")->capture_default_str();
    cmd->add_option("--samples-per-area", a->options.samples_per_area,
                    "Metro's sampling density; 0: 10 samples per face of the larger mesh")
        ->capture_default_str();
    cmd->add_option("--scan", a->scan, "A real scan to compare on (default: MNI ch2 from mricron-data if present)");
    cmd->add_option("--scan-iso", a->options.scan_iso, "The scan's iso-value")->capture_default_str();
    cmd->add_flag("--no-scan", a->no_scan, "Leave the real scan out");
    cmd->add_flag("--no-figures", a->no_figures, "Write the tables and the report, draw nothing");
    cmd->add_option("--from-results", a->options.from_results,
                    "Measure nothing: rewrite tables, report and figures from an earlier results.json");
    cmd->add_option("--device", a->options.device, "cpu")->capture_default_str();
    cmd->add_option("--threads", a->options.threads, "Worker threads; 0: one per hardware thread")->capture_default_str();
    cmd->add_flag("--post", a->post,
                  "Only the study after extracting: every method smoothed and decimated to one count (post.md)");
    cmd->add_flag("--json", a->json, "Print one JSON object with the figures");
    cmd->callback([a] { run_study(*a); });
}

}  // namespace vkiso::cli
