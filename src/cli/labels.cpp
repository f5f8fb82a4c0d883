// vkiso extract FILE --labels ... and vkiso measure FILE --labels ...: one
// closed surface per label of a label map (issue 28, docs/labels.md).
#include "labels.hpp"

#include "frame_report.hpp"
#include "json_out.hpp"

#include <io/atomic_file.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <vkiso/vkiso.hpp>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <sstream>
#include <unistd.h>

namespace vkiso::cli {

void add_label_options(CLI::App* cmd, LabelArgs& args) {
    cmd->add_option("--labels", args.labels,
                    "A label map: one surface per label, all in one pass: all (every label but 0), or labels and "
                    "ranges, e.g. 2,41 or 1-10");
    cmd->add_option("--label-names", args.names,
                    "With --labels: a label table of 'index name' lines (mricron's atlas .txt), for {name} and GLB names");
}

namespace {

// A whole number of the label syntax, or an error naming `text`.
std::int64_t parse_label(const std::string& s, const std::string& text) {
    std::size_t i = s[0] == '-' || s[0] == '+' ? 1 : 0;
    if (i == s.size() || s.size() > 12 || s.find_first_not_of("0123456789", i) != std::string::npos)
        throw Error("--labels '" + text + "': '" + s + "' is not a whole number (expected all, or e.g. 2,41 or 1-10)");
    return std::stoll(s);
}

bool is_glb(const std::string& out) {
    std::string ext = std::filesystem::path(out).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".glb";
}

// A label's name as a file name part: what is not a letter, digit, '-', '_'
// or '.' becomes '_'.
std::string file_safe(const std::string& name) {
    std::string s = name;
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
    return s;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
    return s;
}

std::string name_of(const std::map<std::int64_t, std::string>& names, std::int64_t label) {
    const auto it = names.find(label);
    return it == names.end() ? "" : it->second;
}

// The samples of each label, for voxel count x voxel volume.
std::map<std::int64_t, std::uint64_t> voxel_counts(const Volume& v) {
    std::map<std::int64_t, std::uint64_t> counts;
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) ++counts[std::int64_t(v.at(i, j, k))];
    return counts;
}

// The extraction both commands share: the file read, the labels chosen and
// extracted, each label's figures.
struct LabelRun {
    io::VolumeFile file;
    std::map<std::int64_t, Mesh> meshes;
    std::map<std::int64_t, std::string> names;
    ExtractInfo info;
    nlohmann::json figures = nlohmann::json::array();  // per label, ascending
};

// `check(labels)` runs before the extraction, on the labels it will extract.
LabelRun extract_from(const LabelArgs& args, const std::string& path, const io::RawOptions* raw, const std::string& device,
                      const OutputSpace& space, Inside inside,
                      const std::function<void(const LabelRun&, const std::vector<std::int64_t>&)>& check = {},
                      io::FrameChoice volume = {}) {
    LabelRun run;
    LabelOptions options;
    options.inside = inside;
    const LabelSelection selection = parse_label_list(args.labels);
    options.device = device;
    if (!args.names.empty()) run.names = read_label_names(args.names);
    run.file = io::read_volume_file(path, raw, {}, {}, volume);
    place_in_space(run.file.volume, &run.file.world, space);
    const std::vector<std::int64_t> present = labels_present(run.file.volume);
    options.labels = resolve_labels(selection, present, args.labels);
    if (check) {
        std::vector<std::int64_t> chosen = options.labels;
        if (selection.all) std::copy_if(present.begin(), present.end(), std::back_inserter(chosen), [](std::int64_t l) { return l != 0; });
        check(run, chosen);
    }
    run.meshes = extract_labels(run.file.volume, options, &run.info);
    const Volume& v = run.file.volume;
    const std::map<std::int64_t, std::uint64_t> voxels = voxel_counts(v);
    const double voxel_volume = std::abs(glm::determinant(glm::dmat3(index_to_world(v))));
    for (const auto& [label, mesh] : run.meshes) {
        const measure::EdgeCounts edges = measure::edge_counts(mesh);
        nlohmann::json j = {{"label", label},
                            {"name", name_of(run.names, label)},
                            {"triangles", mesh.triangle_count()},
                            {"vertices", mesh.vertex_count()},
                            {"area", measure::surface_area(mesh)},
                            {"closed", edges.closed() && edges.misoriented == 0},
                            {"voxels", voxels.at(label)},
                            {"voxel_volume", double(voxels.at(label)) * voxel_volume}};
        // A label that reaches the grid's border is open there: no volume.
        j["volume"] = nullptr;
        if (edges.closed() && edges.misoriented == 0) j["volume"] = measure::enclosed_side(mesh).volume;
        run.figures.push_back(j);
    }
    return run;
}

// Where each label's mesh goes under the template `out`.
std::map<std::int64_t, std::string> output_paths(const std::string& out, const LabelRun& run,
                                                const std::vector<std::int64_t>& labels) {
    std::map<std::int64_t, std::string> paths;
    const bool label_field = out.find("{label}") != std::string::npos, name_field = out.find("{name}") != std::string::npos;
    if (name_field && run.names.empty()) throw Error("-o '" + out + "': {name} needs --label-names FILE");
    if (labels.size() > 1 && !label_field && !name_field)
        throw Error("-o '" + out + "': " + std::to_string(labels.size()) +
                    " labels need {label} (or {name}) in the file name, e.g. 'region-{label}.ply', or one .glb");
    std::map<std::string, std::int64_t> taken;
    for (const std::int64_t label : labels) {
        std::string name = name_of(run.names, label);
        if (name_field && name.empty()) name = "label-" + std::to_string(label);
        const std::string path = replace_all(replace_all(out, "{label}", std::to_string(label)), "{name}", file_safe(name));
        if (const auto it = taken.find(path); it != taken.end())
            throw Error("-o '" + out + "': labels " + std::to_string(it->second) + " and " + std::to_string(label) +
                        " would both be written to '" + path + "'");
        taken[path] = label;
        paths[label] = path;
    }
    return paths;
}

// Every file or none: each mesh is written under a temporary name beside its
// target (atomically, as every writer does), and renamed into place once all
// are written; on any failure the temporary files go.
void write_all(const std::map<std::int64_t, std::string>& paths, const std::map<std::int64_t, Mesh>& meshes,
               const io::MeshFileNotes& notes) {
    io::PendingFiles files("labels");
    for (const auto& [label, path] : paths)
        files.add(path, [&](const std::filesystem::path& tmp) { io::write_mesh(meshes.at(label), tmp, {}, notes); });
    files.commit();
}

void print_figures(const LabelRun& run, const std::string& input, bool json, const nlohmann::json& extra) {
    if (!run.info.fallback.empty()) std::fprintf(stderr, "vkiso: note: %s\n", run.info.fallback.c_str());
    if (json) {
        nlohmann::json j = {{"input", input},
                            {"device", run.info.device},
                            {"labels", run.figures},
                            {"seconds", run.info.seconds},
                            {"counts", nlohmann::json::object()}};
        for (const auto& [name, n] : run.info.counts) j["counts"][name] = n;
        if (!run.info.fallback.empty()) j["device_fallback"] = run.info.fallback;
        j.update(extra);
        print_json(j);
        return;
    }
    std::printf("%s (%s): %zu labels, %.3f s\n", input.c_str(), run.info.device.c_str(), run.meshes.size(),
                run.info.seconds);
    for (const nlohmann::json& f : run.figures) {
        const std::string name = f["name"].get<std::string>();
        std::printf("  label %lld%s: %zu triangles, %zu vertices, area %.4f, volume %s (voxels %llu x %g = %.4f)%s%s\n",
                    (long long)f["label"].get<std::int64_t>(), name.empty() ? "" : (" (" + name + ")").c_str(),
                    f["triangles"].get<std::size_t>(), f["vertices"].get<std::size_t>(), f["area"].get<double>(),
                    f["volume"].is_null() ? "open (the label reaches the grid's border)"
                                          : std::to_string(f["volume"].get<double>()).c_str(),
                    (unsigned long long)f["voxels"].get<std::uint64_t>(),
                    f["voxels"].get<double>() ? f["voxel_volume"].get<double>() / f["voxels"].get<double>() : 0.0,
                    f["voxel_volume"].get<double>(), f.contains("output") ? " -> " : "",
                    f.contains("output") ? f["output"].get<std::string>().c_str() : "");
    }
}

}  // namespace

LabelSelection parse_label_list(const std::string& text) {
    LabelSelection sel;
    if (text == "all") {
        sel.all = true;
        return sel;
    }
    const char* expected = " (expected all, or e.g. 2,41 or 1-10)";
    if (text.empty()) throw Error(std::string("--labels: empty") + expected);
    if (text.back() == ',') throw Error("--labels '" + text + "': an empty item" + expected);
    std::stringstream s(text);
    for (std::string part; std::getline(s, part, ',');) {
        if (part.empty()) throw Error("--labels '" + text + "': an empty item" + expected);
        // A range a-b: the '-' after the first character (a may be negative).
        const std::size_t dash = part.find('-', 1);
        if (dash == std::string::npos) {
            sel.labels.push_back(parse_label(part, text));
            continue;
        }
        const std::int64_t a = parse_label(part.substr(0, dash), text), b = parse_label(part.substr(dash + 1), text);
        if (b < a) throw Error("--labels '" + text + "': the range " + part + " runs backwards");
        sel.ranges.emplace_back(a, b);
    }
    return sel;
}

std::vector<std::int64_t> resolve_labels(const LabelSelection& sel, const std::vector<std::int64_t>& present,
                                         const std::string& text) {
    if (sel.all) return {};
    std::set<std::int64_t> out(sel.labels.begin(), sel.labels.end());
    for (const auto& [a, b] : sel.ranges) {
        const auto first = std::lower_bound(present.begin(), present.end(), a);
        const auto last = std::upper_bound(present.begin(), present.end(), b);
        if (first >= last)
            throw Error("--labels '" + text + "': no label of " + std::to_string(a) + "-" + std::to_string(b) +
                        " is in the volume");
        out.insert(first, last);
    }
    return {out.begin(), out.end()};
}

std::map<std::int64_t, std::string> read_label_names(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error("cannot read '" + path + "': no such file or not readable");
    std::map<std::int64_t, std::string> names;
    std::string line;
    for (int n = 1; std::getline(f, line); ++n) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream words(line);
        std::string index, name;
        if (!(words >> index)) continue;  // blank
        std::size_t used = 0;
        std::int64_t label = 0;
        try {
            label = std::stoll(index, &used);
        } catch (const std::exception&) {
            continue;  // a line that starts with no integer: a heading or comment
        }
        if (used != index.size()) continue;
        if (!(words >> name)) throw Error("'" + path + "' line " + std::to_string(n) + ": label " + index + " has no name");
        if (!names.emplace(label, name).second)
            throw Error("'" + path + "' line " + std::to_string(n) + ": label " + index + " is named twice");
    }
    if (f.bad()) throw Error("cannot read '" + path + "'");
    if (names.empty()) throw Error("'" + path + "': no 'index name' lines (expected a label table such as aal.nii.txt)");
    return names;
}

void run_extract_labels(const LabelArgs& labels, const LabelExtract& a) {
    if (!a.object.empty()) throw Error("extract: --labels reads a label map FILE, not an --object");
    if (a.file.empty()) throw Error("extract: --labels needs a label map FILE");
    if (a.method != "mc") throw Error("extract: --labels extracts with discrete Marching Cubes only, not --method " + a.method);
    if (a.iso_given) throw Error("extract: --labels takes no --iso (each label's surface lies between it and the rest)");
    if (a.drop_degenerate) throw Error("extract: --labels makes no zero-area triangles; --drop-degenerate does not apply");
    if (!labels.names.empty() && labels.names == a.out) throw Error("extract: -o would overwrite --label-names");
    if (a.raw.all_volumes())
        throw Error("extract: --labels reads one label map: pick one volume of the time series with --volume T, not all");
    const io::RawOptions raw = a.raw.parse();
    const bool glb = !a.out.empty() && is_glb(a.out);
    check_space(a.space, true);
    const Inside inside = a.inside.empty() ? Inside::above : parse_inside(a.inside);
    const io::MeshFileNotes notes{a.space.note(true), a.quantize};
    std::map<std::int64_t, std::string> paths;
    LabelRun run = extract_from(labels, a.file, raw.type.empty() ? nullptr : &raw, a.device, a.space, inside,
                                [&](const LabelRun& r, const std::vector<std::int64_t>& chosen) {
                                    if (!a.out.empty() && !glb) paths = output_paths(a.out, r, chosen);
                                }, a.raw.frame());
    if (!a.out.empty()) {
        if (glb) {
            std::vector<io::NamedMesh> named;
            for (const auto& [label, mesh] : run.meshes) {
                const std::string name = name_of(run.names, label);
                named.push_back({name.empty() ? "label-" + std::to_string(label) : name, &mesh});
            }
            io::write_glb(named, a.out, {}, notes);
            for (nlohmann::json& f : run.figures) f["output"] = a.out;
        } else {
            write_all(paths, run.meshes, notes);
            for (nlohmann::json& f : run.figures) f["output"] = paths.at(f["label"].get<std::int64_t>());
        }
    }
    print_figures(run, a.file, a.json,
                  {{"frame", frame_json(run.file, a.space)}, {"space", notes.space}, {"inside", inside_name(inside)},
                   {"output", a.out}});
}

void run_measure_labels(const LabelArgs& labels, const std::string& volume, bool json) {
    const LabelRun run = extract_from(labels, volume, nullptr, "cpu", {}, Inside::above);
    print_figures(run, volume, json, nlohmann::json::object());
}

}  // namespace vkiso::cli
