// Volume checks: done once, when a volume enters the library (SPEC §1).
#include <vkiso/vkiso.hpp>

#include <cmath>
#include <string>

namespace vkiso {

namespace {
// Doubled lattice coordinates (2i, and 2i+1 for centres) must stay exact in a
// float, so an axis may hold at most 2^23 samples.
constexpr std::size_t kMaxAxis = std::size_t(1) << 23;
}  // namespace

void Volume::validate(std::string_view name) const {
    const std::string who(name);
    const std::size_t n[3] = {nx, ny, nz};
    for (int a = 0; a < 3; ++a) {
        if (n[a] < 2)
            throw Error(who + ": axis " + "xyz"[a] + " has " + std::to_string(n[a]) +
                        " sample(s); every axis needs at least 2");
        if (n[a] > kMaxAxis)
            throw Error(who + ": axis " + "xyz"[a] + " has " + std::to_string(n[a]) + " samples; at most " +
                        std::to_string(kMaxAxis) + " are supported");
        if (!std::isfinite(spacing[a]) || !(spacing[a] > 0.0f))
            throw Error(who + ": spacing along " + "xyz"[a] + " is " + std::to_string(spacing[a]) +
                        "; it must be finite and positive");
        if (!std::isfinite(origin[a])) throw Error(who + ": origin is not finite");
    }
    if (samples.size() != nx * ny * nz)
        throw Error(who + ": holds " + std::to_string(samples.size()) + " samples but " + std::to_string(nx) + "x" +
                    std::to_string(ny) + "x" + std::to_string(nz) + " needs " + std::to_string(nx * ny * nz));
    for (std::size_t s = 0; s < samples.size(); ++s)
        if (!std::isfinite(samples[s])) {
            const std::size_t i = s % nx, j = s / nx % ny, k = s / (nx * ny);
            throw Error(who + ": sample (" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
                        ") is " + (std::isnan(samples[s]) ? "NaN" : "infinite") + "; samples must be finite");
        }
}

}  // namespace vkiso
