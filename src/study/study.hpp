// The comparison study: the paper's measurements (its §3, §4) on its objects
// with the four methods, the sphere's radius sweep (§4.3), optionally a real
// scan, written as tables, figures (the paper's Fig. 5 and 7-12) and a report
// that sets each of the paper's findings beside ours.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace vkiso::study {

struct StudyOptions {
    std::filesystem::path out = "study";  // the directory it writes into (created)
    std::size_t grid = 64;                // every object on grid^3 (SPEC §4's default)
    std::vector<std::string> objects;     // object specs; empty: all six with their defaults
    std::string device = "cpu";           // ExtractOptions::device
    // The sphere's relative volume error over r = from, from + step, ... <= to.
    double sweep_from = 2.0, sweep_to = 30.0, sweep_step = 0.25;
    double samples_per_area = 0.0;  // Metro's density; 0: Metro's default (10 samples per face)
    // A real scan (read with io::read_volume) and its iso; empty: none. Only
    // counts, area and the distances to MC's mesh are measured on it.
    std::filesystem::path scan;
    float scan_iso = 49.5f;
    bool figures = true;  // draw the PNGs (python3 with matplotlib)
    // Measure nothing: rewrite the tables, report and figures from this
    // results.json of an earlier run (for a changed report or plot script).
    std::filesystem::path from_results;
    unsigned threads = 0;  // 0: one per hardware thread
};

// The default scan: the MNI template that Debian's mricron-data installs,
// when it is present.
std::filesystem::path default_scan();

// Runs the study and writes results.csv, sphere_sweep.csv, results.json,
// report.md, plots.py and (with `figures`) the seven plots and, where a
// Vulkan device draws, figures 4 and 6 into options.out.
// Reports progress, one line per step, on `progress`. Returns results.json's
// content. Throws vkiso::Error when an input is bad or drawing fails (the
// tables and the report are written first).
nlohmann::json run_study(const StudyOptions& options, std::ostream& progress);

// The study after extracting (issue 30; post_study.cpp): each object and
// method as extracted, after Taubin, after windowed sinc, and after
// decimating to one triangle count, measured against the exact object;
// writes post.csv, post.md and post.json into options.out and returns the
// latter's content. Uses options' objects, grid, device, samples_per_area
// and threads.
nlohmann::json run_post_study(const StudyOptions& options, std::ostream& progress);

// The report: each of the paper's findings beside ours, from results.json's
// content. (report.cpp)
std::string write_report(const nlohmann::json& results);

// The figures' names, as the paper numbers them.
const std::vector<std::string>& figure_files();

// The pictures drawn by src/render/ (the paper's figures 4 and 6): figure 4
// a grid of `specs` (rows) by method (columns, every method), figure 6 a
// cube's corner under each method with its triangles. draw_renders writes
// each tile into options.out/renders/ and returns what it drew (the figures'
// files, row and column names, the tiles and their size), or {"skipped":
// why} where no Vulkan device draws; plots.py then lays the tiles out, named,
// as render_files(). (renders.cpp)
const std::vector<std::string>& render_files();
nlohmann::json draw_renders(const StudyOptions& options, const std::vector<std::string>& specs, std::ostream& progress);

}  // namespace vkiso::study
