// Label maps on the command line (issue 28): the label branch of `extract`
// and of `measure`, called from extract.cpp and measure.cpp when --labels is
// given.
#pragma once

#include "frame_report.hpp"
#include "raw_args.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace vkiso::cli {

struct LabelArgs {
    std::string labels;  // --labels: "all", or a list of labels and ranges ("2,41", "1-10", "1-3,7")
    std::string names;   // --label-names FILE: "index name ..." lines (mricron's atlas .txt files)

    bool given() const { return !labels.empty(); }
};

// Adds --labels and --label-names to a command.
void add_label_options(CLI::App* cmd, LabelArgs& args);

// What --labels says: "all", or labels that must be present and ranges that
// take the labels present in them ("2,41,1-10").
struct LabelSelection {
    bool all = false;
    std::vector<std::int64_t> labels;                           // each must be in the volume
    std::vector<std::pair<std::int64_t, std::int64_t>> ranges;  // a-b: those of a..b in the volume (at least one)
};
// Throws vkiso::Error naming what it cannot read.
LabelSelection parse_label_list(const std::string& text);
// The labels the selection takes from `present` (labels_present), ascending;
// empty for "all". Labels not present stay, for extract_labels to refuse by
// name; a range with none present is refused here.
std::vector<std::int64_t> resolve_labels(const LabelSelection& selection, const std::vector<std::int64_t>& present,
                                         const std::string& text);

// A label table: mricron's `index name [more]` lines, blank lines and lines
// that start with no integer skipped. Throws vkiso::Error naming the file
// and line of a repeated index or a line with no name.
std::map<std::int64_t, std::string> read_label_names(const std::string& path);

// What `extract FILE --labels ...` was given besides the labels.
struct LabelExtract {
    std::string file, object, method, device, out;
    RawArgs raw;
    bool json = false, drop_degenerate = false, iso_given = false;
    OutputSpace space;
    std::string inside;  // empty: above, each mesh facing out of its label
    bool quantize = false;  // --quantize: KHR_mesh_quantization in a .glb
};
void run_extract_labels(const LabelArgs& labels, const LabelExtract& a);

// `measure VOLUME --labels ...`: per label its area, enclosed volume and
// voxel count times voxel volume.
void run_measure_labels(const LabelArgs& labels, const std::string& volume, bool json);

}  // namespace vkiso::cli
