// vkiso info: what a volume file holds, and an iso-value to start from.
#include "commands.hpp"
#include "frame_report.hpp"
#include "json_out.hpp"
#include "progress.hpp"
#include "raw_args.hpp"

#include <io/volume/volume_readers.hpp>
#include <io/volume/volume_stats.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace vkiso::cli {

namespace {

struct InfoArgs {
    std::string file;
    RawArgs raw;
    bool json = false;
    bool quiet = false;
    OutputSpace space;
};

// A DICOM folder (or a file of it) with several series and no --series: the
// series, one line (or one JSON object) each. False when it is not one.
bool list_series(const InfoArgs& a, const io::RawOptions& raw) {
    if (!a.raw.series.empty() || !raw.type.empty() || !io::is_dicom_path(a.file)) return false;
    const std::vector<io::DicomSeriesInfo> list = io::list_dicom_series(a.file);
    if (list.size() < 2) return false;
    if (a.json) {
        nlohmann::json series = nlohmann::json::array();
        for (const io::DicomSeriesInfo& s : list)
            series.push_back({{"uid", s.uid}, {"description", s.description}, {"modality", s.modality},
                              {"files", s.files}, {"slices", s.slices}, {"dims", {s.columns, s.rows, s.slices}}});
        print_json({{"file", a.file}, {"format", "DICOM"}, {"series", series}});
        return true;
    }
    std::printf("%s: DICOM, %zu series (choose one with --series UID)\n", a.file.c_str(), list.size());
    for (const io::DicomSeriesInfo& s : list)
        std::printf("  %s  %s  \"%s\"  %zu slices (%zu files), %zu x %zu x %zu\n", s.uid.c_str(),
                    s.modality.empty() ? "-" : s.modality.c_str(), s.description.c_str(), s.slices, s.files,
                    s.columns, s.rows, s.slices);
    return true;
}

void run_info(const InfoArgs& a) {
    const io::RawOptions raw = a.raw.parse();
    if (list_series(a, raw)) return;
    auto progress = std::make_unique<Progress>(!a.quiet);
    progress->stage("reading " + std::filesystem::path(a.file).filename().string());
    const io::VolumeFile f = io::read_volume_file(a.file, io::given(raw), progress->callback(), a.raw.series);
    progress->stage("statistics");
    const io::VolumeStats st = io::volume_stats(f.volume);
    progress.reset();

    check_space(a.space, true);
    const Volume& v = f.volume;
    // In the asked space: the voxel size is each index axis's step length;
    // the first and last samples lie where the whole matrix puts them.
    const glm::dmat4 m = output_matrix(f.world, a.space);
    const glm::dvec3 step(glm::length(glm::dvec3(m[0])), glm::length(glm::dvec3(m[1])), glm::length(glm::dvec3(m[2])));
    const glm::dvec3 first(m[3]), far(m * glm::dvec4(double(v.nx - 1), double(v.ny - 1), double(v.nz - 1), 1.0));
    const auto rows = io::from_glm(m);
    const std::string orientation = a.space.name == "index" ? "index" : io::orientation_code(rows);
    if (a.json) {
        nlohmann::json q = nlohmann::json::object();
        for (std::size_t i = 0; i < io::kQuantileLevels.size(); ++i) {
            char key[16];
            std::snprintf(key, sizeof key, "%g", io::kQuantileLevels[i]);
            q[key] = st.quantiles[i];
        }
        const nlohmann::json j = {{"file", a.file},
                                  {"format", f.format},
                                  {"type", io::stored_type_name(f.stored)},
                                  {"memory_type", sample_type_name(v.type)},
                                  {"dims", {v.nx, v.ny, v.nz}},
                                  {"spacing", {step.x, step.y, step.z}},
                                  {"origin", {first.x, first.y, first.z}},
                                  {"extent_max", {far.x, far.y, far.z}},
                                  {"space", a.space.note(true)},
                                  {"matrix", rows},
                                  {"orientation", orientation},
                                  {"frame", f.frame},
                                  {"world_frame", frame_json(f, a.space)},
                                  {"min", st.min},
                                  {"max", st.max},
                                  {"mean", st.mean},
                                  {"quantiles", q},
                                  {"otsu", st.otsu}};
        print_json(j);
        return;
    }
    std::printf("%s: %s, %s (in memory %s), %zu x %zu x %zu\n", a.file.c_str(), f.format.c_str(),
                std::string(io::stored_type_name(f.stored)).c_str(), std::string(sample_type_name(v.type)).c_str(),
                v.nx, v.ny, v.nz);
    std::printf("  spacing  %g, %g, %g\n", step.x, step.y, step.z);
    std::printf("  origin   %g, %g, %g   (last sample at %g, %g, %g)\n", first.x, first.y, first.z, far.x, far.y,
                far.z);
    std::printf("  frame    %s\n", f.frame.c_str());
    std::printf("  matrix   (%s, %s)\n", a.space.note(true).c_str(), orientation.c_str());
    for (int r = 0; r < 4; ++r)
        std::printf("           %10g %10g %10g %10g\n", rows[r][0], rows[r][1], rows[r][2], rows[r][3]);
    std::printf("  values   %g .. %g, mean %g\n", st.min, st.max, st.mean);
    std::printf("  quantiles");
    for (std::size_t i = 0; i < io::kQuantileLevels.size(); ++i)
        std::printf(" %g%%: %g", io::kQuantileLevels[i] * 100, st.quantiles[i]);
    std::printf("\n  suggested iso (Otsu): %g\n", st.otsu);
}

}  // namespace

void add_info(CLI::App& app) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Dimensions, type, spacing, origin, value range and a suggested iso");
    cmd->add_option("FILE", args->file, "A volume file: " + io::volume_extensions() + ", a DICOM folder or file, or raw")->required();
    add_raw_options(cmd, args->raw);
    cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
    cmd->add_option("--space", args->space.name, "Coordinates to report: ras (default), lps or index");
    cmd->callback([args] { run_info(*args); });
}

}  // namespace vkiso::cli
