// vkiso info: what a volume file holds, and an iso-value to start from.
#include "commands.hpp"
#include "frame_report.hpp"
#include "json_out.hpp"
#include "progress.hpp"
#include "raw_args.hpp"

#include <io/volume/volume_readers.hpp>
#include <io/volume/volume_stats.hpp>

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
    const io::VolumeFile f = io::read_volume_file(a.file, raw.type.empty() ? nullptr : &raw, progress->callback(), a.raw.series);
    progress->stage("statistics");
    const io::VolumeStats st = io::volume_stats(f.volume);
    progress.reset();

    const Volume& v = f.volume;
    const glm::vec3 far = v.origin + v.spacing * glm::vec3(float(v.nx - 1), float(v.ny - 1), float(v.nz - 1));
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
                                  {"spacing", {v.spacing.x, v.spacing.y, v.spacing.z}},
                                  {"origin", {v.origin.x, v.origin.y, v.origin.z}},
                                  {"extent_max", {far.x, far.y, far.z}},
                                  {"frame", f.frame},
                                  {"world_frame", frame_json(f)},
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
    std::printf("  spacing  %g, %g, %g\n", v.spacing.x, v.spacing.y, v.spacing.z);
    std::printf("  origin   %g, %g, %g   (last sample at %g, %g, %g)\n", v.origin.x, v.origin.y, v.origin.z, far.x,
                far.y, far.z);
    std::printf("  frame    %s\n", f.frame.c_str());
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
    cmd->callback([args] { run_info(*args); });
}

}  // namespace vkiso::cli
