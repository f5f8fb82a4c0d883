// vkiso — iso-surface extraction on regular grids (SPEC.md is the contract).
//
// The data's way: file or object -> Volume (float samples, checked once) ->
// extract -> Mesh (welded, indexed) -> writer, measure or renderer.
//
// Errors: every function here reports failure by throwing vkiso::Error with a
// one-line message that names the input and what is wrong.
#pragma once

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vkiso {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// What a volume may hold; Volume::validate refuses anything beyond. Each bound
// keeps every float the extractors compute (reference/lattice.cpp, mirrored by
// the shaders) finite, so finite input never gives a non-finite vertex.
//
// |sample| <= 2^124: a CCL centre sums 8 samples (8 * 2^124 = 2^127 < FLT_MAX).
inline constexpr float kMaxSample = 0x1p124f;
// (max sample - min sample) / spacing <= 2^60 on every axis: a normal's length
// squares interpolated gradients (3 * (3 * 2^60)^2 < FLT_MAX).
inline constexpr double kMaxGradient = 0x1p60;
// |origin| + spacing * (n - 1) <= 2^60 on every axis: positions, differences
// of two (2^61) and squared distances (3 * 2^122) stay finite in float.
inline constexpr double kMaxCoordinate = 0x1p60;
// At most 2^23 samples per axis: doubled lattice coordinates (2i, and 2i + 1
// for centres) stay exact in a float and in an int.
inline constexpr std::size_t kMaxAxisSamples = std::size_t(1) << 23;

// A regular grid of float samples, x fastest in memory. A sample's world
// position is origin + spacing * (i, j, k).
struct Volume {
    std::size_t nx = 0, ny = 0, nz = 0;
    glm::vec3 spacing{1.0f};
    glm::vec3 origin{0.0f};
    std::vector<float> samples;  // nx * ny * nz

    std::size_t index(std::size_t i, std::size_t j, std::size_t k) const { return i + nx * (j + ny * k); }
    float at(std::size_t i, std::size_t j, std::size_t k) const { return samples[index(i, j, k)]; }
    std::size_t size() const { return nx * ny * nz; }

    // Throws unless every axis has 2 to kMaxAxisSamples samples, the sample
    // count matches, the spacing is finite and positive, every sample is
    // finite (naming the first bad index), and the bounds above hold.
    void validate(std::string_view name = "volume") const;
    // The checks of validate that read no sample: the axes, the sample
    // count, the spacing, the origin and the coordinate bounds.
    void validate_shape(std::string_view name = "volume") const;
};

// Throws Error unless `iso` is finite and |iso| <= kMaxSample (an iso beyond
// cuts no volume, and the bound keeps iso - sample finite). Every extraction
// calls it with Volume::validate.
void validate_iso(float iso);

// The four methods of the paper (SPEC §2).
enum class Method { mc, mt5, mt6, ccl };
inline constexpr Method kAllMethods[] = {Method::mc, Method::mt5, Method::mt6, Method::ccl};

std::string_view method_name(Method m);
// Throws Error for anything but "mc", "mt5", "mt6", "ccl".
Method parse_method(std::string_view name);

// A welded, indexed triangle mesh: one vertex per cut lattice edge, three
// 32-bit indices per triangle, wound so the geometric normal points toward
// increasing values.
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // unit length, or zero where the gradient vanishes
    std::vector<std::uint32_t> indices;

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t triangle_count() const { return indices.size() / 3; }
    bool operator==(const Mesh&) const = default;
};

// Collapses the edges whose ends coincide and removes the zero-area triangles
// on them (SPEC §1, --drop-degenerate), each only where the link condition
// holds, so a closed 2-manifold mesh stays one (README, Conventions): vertices
// that coincide without such an edge stay apart, and the zero-area triangles
// of a collapse that would break the manifold stay. The area is unchanged;
// vertex order is kept (first occurrence).
Mesh drop_degenerate(const Mesh& mesh);

}  // namespace vkiso

namespace vkiso {

// How to extract. `device`: "cpu" (the fast CPU path, all cores, byte for
// byte the reference's mesh), "reference" (the one-thread oracle), "lavapipe",
// "gpu", "gpu:K" (the K-th real GPU) or "auto" (a real GPU, else lavapipe,
// else "cpu" where the machine has no Vulkan driver or device). A GPU
// call makes its own Vulkan context; to reuse one across extractions, use
// gpu::Extractor (src/gpu/extractor.hpp).
struct ExtractOptions {
    Method method = Method::mc;
    float iso = 0.0f;
    std::string device = "cpu";
    bool drop_degenerate = false;  // collapse edges whose ends coincide (see drop_degenerate)
};

// What an extraction did besides its mesh.
struct ExtractInfo {
    std::string device;    // the device that ran it, e.g. "cpu"
    std::string fallback;  // for "auto" on the CPU: why no Vulkan device was used; else empty
    double seconds = 0;        // wall time of the extraction on a ready device (upload and readback included)
    double setup_seconds = 0;  // making the Vulkan context and the method's pipelines (0 on the CPU)
};

// Extracts the iso-surface of `volume` (validated first). Throws vkiso::Error
// for a bad volume, a non-finite iso or an unknown device.
Mesh extract(const Volume& volume, const ExtractOptions& options, ExtractInfo* info = nullptr);

}  // namespace vkiso
