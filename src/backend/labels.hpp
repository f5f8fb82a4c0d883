// A label map's request (src/backend/labels.cpp): its distinct values and
// the labels LabelOptions chooses among them, checked.
#pragma once

#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <vector>

namespace vkiso::backend {

struct LabelRequest {
    std::vector<float> values;         // every distinct value, ascending
    std::vector<std::int64_t> chosen;  // the labels to extract, ascending
    std::vector<float> labels;         // the same as samples read them
};

// Throws vkiso::Error for a bad or non-integer volume, or a chosen label
// the volume does not hold (naming it).
LabelRequest label_request(const VolumeView& volume, const LabelOptions& options);

}  // namespace vkiso::backend
