// The front door of label maps (issue 28, vkiso.hpp's extract_labels): the
// checks of a label map and the labels chosen; Device::extract_labels
// (src/extract.cpp) runs them on its backend.
#include "labels.hpp"

#include <core/samples.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace vkiso::backend {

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

LabelRequest label_request(const VolumeView& volume, const LabelOptions& options) {
    LabelRequest r;
    r.values = distinct_values(volume);
    r.chosen = options.labels;
    if (r.chosen.empty()) {
        for (const float v : r.values)
            if (v != 0.0f) r.chosen.push_back(std::int64_t(v));
    } else {
        std::sort(r.chosen.begin(), r.chosen.end());
        r.chosen.erase(std::unique(r.chosen.begin(), r.chosen.end()), r.chosen.end());
        std::vector<std::int64_t> missing;
        for (const std::int64_t l : r.chosen)
            if (!std::binary_search(r.values.begin(), r.values.end(), float(l)) || std::abs(double(l)) >= kMaxFloatLabel)
                missing.push_back(l);
        if (!missing.empty())
            throw Error(std::string("extract_labels: ") + (missing.size() == 1 ? "label " : "labels ") + list(missing) +
                        (missing.size() == 1 ? " is" : " are") + " not in the volume");
    }
    for (const std::int64_t l : r.chosen) r.labels.push_back(float(l));
    return r;
}

}  // namespace vkiso::backend

namespace vkiso {

std::vector<std::int64_t> labels_present(const VolumeView& volume) {
    std::vector<std::int64_t> out;
    for (const float v : backend::label_request(volume, {}).values) out.push_back(std::int64_t(v));
    return out;
}

std::map<std::int64_t, Mesh> extract_labels(const VolumeView& volume, const LabelOptions& options, ExtractInfo* info) {
    volume.validate("label map");  // before a Vulkan context is made for nothing
    Device device(options.device);
    return device.extract_labels(volume, options, info);
}

}  // namespace vkiso
