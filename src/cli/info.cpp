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
    // A time series without --volume: its header, and how many volumes; the
    // values are one volume's (--volume T).
    const io::FrameChoice volume = a.raw.frame();
    const bool header_only = !volume && !io::is_dicom_path(a.file) &&
                             io::read_volume_planes(a.file, io::given(raw), {}, a.raw.series).frames > 1;
    auto progress = std::make_unique<Progress>(!a.quiet);
    progress->stage("reading " + std::filesystem::path(a.file).filename().string());
    const io::VolumeFile f = header_only ? io::read_volume_planes(a.file, io::given(raw), {}, a.raw.series)
                                         : io::read_volume_file(a.file, io::given(raw), progress->callback(), a.raw.series, volume);
    progress->stage("statistics");
    const io::VolumeStats st = header_only ? io::VolumeStats{} : io::volume_stats(f.volume);
    progress.reset();

    check_space(a.space, true);
    const Volume& v = f.volume;
    // A header-only read holds no planes: the file's grid.
    const std::array<std::size_t, 3> dims = header_only ? f.grid : std::array<std::size_t, 3>{v.nx, v.ny, v.nz};
    // In the asked space: the voxel size is each index axis's step length;
    // the first and last samples lie where the whole matrix puts them.
    const glm::dmat4 m = output_matrix(f.world, a.space);
    const glm::dvec3 step(glm::length(glm::dvec3(m[0])), glm::length(glm::dvec3(m[1])), glm::length(glm::dvec3(m[2])));
    const glm::dvec3 first(m[3]), far(m * glm::dvec4(double(dims[0] - 1), double(dims[1] - 1), double(dims[2] - 1), 1.0));
    const auto rows = io::from_glm(m);
    const std::string orientation = a.space.name == "index" ? "index" : io::orientation_code(rows);
    if (a.json) {
        nlohmann::json q = nlohmann::json::object();
        for (std::size_t i = 0; i < io::kQuantileLevels.size(); ++i) {
            char key[16];
            std::snprintf(key, sizeof key, "%g", io::kQuantileLevels[i]);
            q[key] = st.quantiles[i];
        }
        nlohmann::json j = {{"file", a.file},
                                  {"format", f.format},
                                  {"type", io::stored_type_name(f.stored)},
                                  {"memory_type", sample_type_name(v.type)},
                                  {"dims", dims},
                                  {"frames", f.frames},
                                  {"volume", volume ? nlohmann::json(*volume) : nlohmann::json()},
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
        if (header_only)
            for (const char* key : {"min", "max", "mean", "quantiles", "otsu"}) j.erase(key);
        print_json(j);
        return;
    }
    std::printf("%s: %s, %s (in memory %s), %zu x %zu x %zu\n", a.file.c_str(), f.format.c_str(),
                std::string(io::stored_type_name(f.stored)).c_str(), std::string(sample_type_name(v.type)).c_str(),
                dims[0], dims[1], dims[2]);
    if (f.frames > 1)
        std::printf("  series   %zu volumes (4-D)%s\n", f.frames,
                    volume ? (": volume " + std::to_string(*volume) + "'s values below").c_str()
                           : "; --volume T (0-based) gives one's values, extract --volume all a mesh of each");
    std::printf("  spacing  %g, %g, %g\n", step.x, step.y, step.z);
    std::printf("  origin   %g, %g, %g   (last sample at %g, %g, %g)\n", first.x, first.y, first.z, far.x, far.y,
                far.z);
    std::printf("  frame    %s\n", f.frame.c_str());
    std::printf("  matrix   (%s, %s)\n", a.space.note(true).c_str(), orientation.c_str());
    for (int r = 0; r < 4; ++r)
        std::printf("           %10g %10g %10g %10g\n", rows[r][0], rows[r][1], rows[r][2], rows[r][3]);
    if (header_only) return;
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
    add_volume_option(cmd, args->raw, false);
    cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
    cmd->add_option("--space", args->space.name, "Coordinates to report: ras (default), lps or index");
    cmd->callback([args] { run_info(*args); });
}

}  // namespace vkiso::cli
