// The front door of label maps (issue 28, vkiso.hpp's extract_labels): the
// checks of a label map, the labels chosen, and the device that runs them
// (the reference or the fast CPU path; no Vulkan path yet).
#include <vkiso/vkiso.hpp>

#include <core/device.hpp>
#include <core/samples.hpp>
#include <cpu/labels.hpp>
#include <reference/labels.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace vkiso {

namespace {

// An f32 map's labels stay below 2^24, where float counts every integer.
constexpr float kMaxFloatLabel = 0x1p24f;

std::string list(const std::vector<std::int64_t>& labels) {
    std::string s;
    for (std::size_t i = 0; i < labels.size(); ++i) s += (i ? ", " : "") + std::to_string(labels[i]);
    return s;
}

// The distinct values, ascending, as the samples read as float.
std::vector<float> distinct_values(const VolumeView& volume) {
    volume.validate("label map");
    std::vector<float> values;
    if (volume.type != SampleType::f32) {
        // At most 65,536 values: a table by value.
        std::vector<char> seen(65536, 0);
        const int low = volume.type == SampleType::i8 ? -128 : volume.type == SampleType::i16 ? -32768 : 0;
        for (std::size_t p = 0; p < volume.size(); ++p) seen[std::size_t(int(sample_as_float(volume, p)) - low)] = 1;
        for (std::size_t x = 0; x < seen.size(); ++x)
            if (seen[x]) values.push_back(float(int(x) + low));
        return values;
    }
    const float* s = static_cast<const float*>(volume.data);
    for (std::size_t p = 0; p < volume.size(); ++p)
        if (s[p] != std::trunc(s[p]) || std::abs(s[p]) >= kMaxFloatLabel) {
            const std::size_t i = p % volume.nx, j = p / volume.nx % volume.ny, k = p / volume.nx / volume.ny;
            throw Error("label map: sample (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                        std::to_string(k + volume.first_plane) + ") is " + std::to_string(s[p]) +
                        ", not a whole number below 2^24 (a label map holds integer labels)");
        }
    values.assign(s, s + volume.size());
    for (float& v : values) v = v + 0.0f;  // -0 is label 0
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    return values;
}

}  // namespace

std::vector<std::int64_t> labels_present(const VolumeView& volume) {
    std::vector<std::int64_t> out;
    for (const float v : distinct_values(volume)) out.push_back(std::int64_t(v));
    return out;
}

std::map<std::int64_t, Mesh> extract_labels(const VolumeView& volume, const LabelOptions& options, ExtractInfo* info) {
    const DeviceSpec spec = parse_device(options.device);
    if (spec.vulkan() && spec.kind != DeviceSpec::Kind::automatic)
        throw Error("extract_labels: device '" + spec.text +
                    "': label maps run on the CPU only (cpu, reference or auto); they have no Vulkan path yet");
    const auto start = std::chrono::steady_clock::now();
    const std::vector<float> values = distinct_values(volume);
    std::vector<std::int64_t> chosen = options.labels;
    if (chosen.empty()) {
        for (const float v : values)
            if (v != 0.0f) chosen.push_back(std::int64_t(v));
    } else {
        std::sort(chosen.begin(), chosen.end());
        chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
        std::vector<std::int64_t> missing;
        for (const std::int64_t l : chosen)
            if (!std::binary_search(values.begin(), values.end(), float(l)) || std::abs(double(l)) >= kMaxFloatLabel)
                missing.push_back(l);
        if (!missing.empty())
            throw Error(std::string("extract_labels: ") + (missing.size() == 1 ? "label " : "labels ") + list(missing) +
                        (missing.size() == 1 ? " is" : " are") + " not in the volume");
    }
    std::vector<float> labels;
    for (const std::int64_t l : chosen) labels.push_back(float(l));

    std::vector<Mesh> meshes;
    cpu::LabelCounts counts;
    const bool reference = spec.kind == DeviceSpec::Kind::reference;
    if (reference) meshes = reference::extract_labels(volume, labels, options.shared_faces);
    else meshes = cpu::extract_labels(volume, values, labels, options.shared_faces, 0, &counts);
    std::map<std::int64_t, Mesh> out;
    for (std::size_t l = 0; l < chosen.size(); ++l) {
        transform_mesh(meshes[l], volume.frame);
        if (options.inside == Inside::above) reverse_facing(meshes[l]);
        out.emplace(chosen[l], std::move(meshes[l]));
    }
    if (info) {
        *info = ExtractInfo{};
        info->device = reference ? "reference" : "cpu";
        if (spec.kind == DeviceSpec::Kind::automatic)
            info->fallback = "label maps have no Vulkan path yet; extracted on cpu";
        info->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        info->counts = {{"labels", chosen.size()}};
        if (!reference)
            info->counts.insert(info->counts.end(), {{"cells_two_values", counts.cells_two_values},
                                                     {"cells_three_values", counts.cells_three_values},
                                                     {"label_cells_loops", counts.label_cells_loops},
                                                     {"label_cells_lower_face", counts.label_cells_lower_face}});
    }
    return out;
}

}  // namespace vkiso
