// What `vkiso info` says about a volume's values: range, quantiles and a
// suggested iso-value.
#pragma once

#include <vkiso/vkiso.hpp>

#include <array>

namespace vkiso::io {

inline constexpr std::array<double, 7> kQuantileLevels = {0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99};

struct VolumeStats {
    float min = 0, max = 0;
    double mean = 0;
    // At kQuantileLevels, linearly interpolated between order statistics
    // (numpy's default, "type 7").
    std::array<double, kQuantileLevels.size()> quantiles{};
    // Otsu's threshold on a 256-bin histogram over [min, max]: the split that
    // maximizes the between-class variance (bin means from the samples
    // themselves), reported as the midpoint between the largest sample below
    // the split and the smallest above it, so no sample equals it (on integer
    // data it is a half-integer). Equals min when all samples are equal.
    double otsu = 0;
};

// Throws vkiso::Error for an empty volume.
VolumeStats volume_stats(const VolumeView& volume);

}  // namespace vkiso::io
