// Volume checks: done once, when a volume enters the library (SPEC §1). Both
// the CPU reference and the GPU path call Volume::validate and validate_iso.
#include "sizes.hpp"

#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace vkiso {

namespace {

// %g, which std::to_string lacks: 1e+38 rather than 38 digits.
std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

}  // namespace

void Volume::validate_shape(std::string_view name) const {
    const std::string who(name);
    const std::size_t count = checked_sample_count({nx, ny, nz}, who);
    const std::size_t n[3] = {nx, ny, nz};
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(spacing[a]) || !(spacing[a] > 0.0f))
            throw Error(who + ": spacing along " + "xyz"[a] + " is " + number(spacing[a]) +
                        "; it must be finite and positive");
        if (!std::isfinite(origin[a])) throw Error(who + ": origin is not finite");
        // In double, where neither term can overflow.
        const double reach = std::abs(double(origin[a])) + double(spacing[a]) * double(n[a] - 1);
        if (!(reach <= kMaxCoordinate))
            throw Error(who + ": along " + "xyz"[a] + ", origin " + number(origin[a]) + " + spacing " +
                        number(spacing[a]) + " x " + std::to_string(n[a] - 1) + " reaches " + number(reach) +
                        "; coordinates are limited to +-2^60 (" + number(kMaxCoordinate) +
                        ") so vertex arithmetic stays finite");
    }
    if (samples.size() != count)
        throw Error(who + ": holds " + std::to_string(samples.size()) + " samples but " + std::to_string(nx) + "x" +
                    std::to_string(ny) + "x" + std::to_string(nz) + " needs " + std::to_string(count));
}

void Volume::validate(std::string_view name) const {
    validate_shape(name);
    const std::string who(name);
    float lo = 0.0f, hi = 0.0f;
    for (std::size_t s = 0; s < samples.size(); ++s) {
        const float v = samples[s];
        if (!(std::abs(v) <= kMaxSample)) {
            const std::size_t i = s % nx, j = s / nx % ny, k = s / (nx * ny);
            const std::string at = who + ": sample (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                                   std::to_string(k) + ") is ";
            if (!std::isfinite(v)) throw Error(at + (std::isnan(v) ? "NaN" : "infinite") + "; samples must be finite");
            throw Error(at + number(v) + "; samples are limited to +-2^124 (" + number(kMaxSample) +
                        ") so sums of 8 stay finite");
        }
        lo = s == 0 ? v : std::min(lo, v);
        hi = s == 0 ? v : std::max(hi, v);
    }
    // Gradients are sample differences over the spacing (central or one-sided).
    const double range = double(hi) - double(lo);
    for (int a = 0; a < 3; ++a)
        if (!(range / double(spacing[a]) <= kMaxGradient))
            throw Error(who + ": samples span " + number(range) + " and the spacing along " + "xyz"[a] + " is " +
                        number(spacing[a]) + ", so gradients could reach " + number(range / double(spacing[a])) +
                        "; at most 2^60 (" + number(kMaxGradient) + ") keeps normals finite");
}

void validate_iso(float iso) {
    if (!std::isfinite(iso)) throw Error("iso value must be finite");
    if (!(std::abs(iso) <= kMaxSample))
        throw Error("iso value " + number(iso) + " is beyond +-2^124 (" + number(kMaxSample) +
                    "), the range samples are limited to");
}

}  // namespace vkiso
