// Headless offscreen drawing of an extraction's GPU buffers to a picture
// (vkiso render, the study's figures 4 and 6): on the same gpu::Context as
// the extraction, from the DrawTarget as the extractor wrote it. The surface
// is drawn with vkCmdDrawIndexedIndirect from the extraction's own draw
// command; the camera is computed on the device from the vertices' bounding
// box; only the finished image comes back to the host.
#pragma once

#include <vkiso/gpu.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace vkiso::render {

// The camera. By default it frames the mesh: it looks at the centre of the
// vertices' bounding box from `azimuth`/`elevation`, at the distance where
// the box's bounding sphere (radius: half the box's diagonal), enlarged by
// kFrameMargin, just fits the narrower of the two fields of view:
//     distance = kFrameMargin * radius / sin(min(fov_y, fov_x) / 2).
// The eye is target + distance * (cos(el) (sin(az) side + cos(az) front) +
// sin(el) up), side = up x front: by default (up +y, front +z, side +x)
// target + distance * (cos(el) sin(az), sin(el), cos(el) cos(az)). The
// picture's up is `up` (`pole_up` when looking along up, within 2.6
// degrees), perspective with vertical field `fov_y`. Any of eye, target and
// distance may be given instead. A scan's anatomical camera (vkiso render
// --view) is up = superior, front = anterior, pole_up = anterior.
struct Camera {
    std::optional<glm::vec3> eye;     // given: azimuth, elevation and distance are not used
    std::optional<glm::vec3> target;  // default: the bounding box's centre
    std::optional<float> distance;    // default: framed as above
    float azimuth_deg = 35.0f, elevation_deg = 25.0f;
    float fov_y_deg = 30.0f;
    // The frame azimuth and elevation are taken in, and the picture's up;
    // any lengths; front and pole_up are made perpendicular to up (they must
    // not be parallel to it).
    glm::vec3 up{0.0f, 1.0f, 0.0f}, front{0.0f, 0.0f, 1.0f}, pole_up{0.0f, 0.0f, -1.0f};
};
inline constexpr float kFrameMargin = 1.05f;
// The fields of view drawn: a narrower one would frame the mesh from so far
// that the camera's float products overflow. Renderer::draw refuses a
// non-finite angle, point or distance, and an eye at a given target
// (check_camera); an eye given at the box's centre with no target looks
// along azimuth and elevation.
inline constexpr float kMinFovDeg = 0.001f, kMaxFovDeg = 179.9f;

// Throws vkiso::Error for a camera that would draw nothing, and say nothing:
// a field of view outside [kMinFovDeg, kMaxFovDeg], a non-finite angle, point
// or distance, a distance <= 0, an eye at the given target, or an up, front
// or pole_up that is not finite, is zero or (front, pole_up) parallel to up.
void check_camera(const Camera& camera);

struct RenderOptions {
    std::uint32_t width = 800, height = 600;
    Camera camera;
    bool wireframe = false;  // the triangles' edges drawn over the surface
    // Multisampling: 4 where the device offers it for colour and depth
    // (Vulkan requires 4), 1 otherwise; 1 asks for none.
    std::uint32_t samples = 4;
    glm::vec3 surface{0.72f, 0.76f, 0.84f};
    glm::vec3 lines{0.10f, 0.12f, 0.16f};
    glm::vec3 background{1.0f, 1.0f, 1.0f};
};

// A run of the target's indices drawn in a colour of its own (render_meshes).
struct SurfacePart {
    std::uint32_t first_index = 0, index_count = 0;
    glm::vec3 colour{};
};

// An 8-bit RGB picture, rows top to bottom.
struct Image {
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
};

// Draws on one Context whose queue family has graphics (gpu::ContextOptions::graphics,
// or an adopted device's graphics-and-compute family); throws vkiso::Error
// otherwise. Pipelines are built once; attachments for each picture.
class Renderer {
public:
    explicit Renderer(gpu::Context& context);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Draws `target` (written by Extractor::record or by the host) and waits.
    // `before`, when given, records first into the same command buffer: an
    // extraction, so that it and the drawing are one submission. Throws
    // vkiso::Error on a size of 0 or past the device's limits (its image
    // dimensions, one allocation, its largest heap), or a camera drawn as
    // nothing (check_camera), and gpu::OutOfDeviceMemory
    // naming the picture's size when the device gives out all the same.
    // `parts`, when given, draws those runs of indices (within the target's
    // written indices), each in its colour, instead of the target's own
    // command in options.surface; the wireframe still draws them all.
    Image draw(const gpu::DrawTarget& target, const RenderOptions& options,
               const std::function<void(VkCommandBuffer)>& before = {}, std::span<const SurfacePart> parts = {});

    gpu::Context& context() { return context_; }

private:
    struct Impl;
    gpu::Context& context_;
    std::unique_ptr<Impl> impl_;
};

// The extraction of `volume` at `iso` with `method`, recorded and drawn in
// one submission. Output buffers are sized from the volume, and once more
// from the status word (16 bytes, the only thing read back before the image)
// when the mesh did not fit.
Image render_extraction(Renderer& renderer, gpu::Extractor& extractor, const gpu::ResidentVolume& volume, float iso,
                        Method method, const RenderOptions& options);

// A mesh from the host (a mesh file), copied into buffers laid out as an
// extraction's DrawTarget, then drawn the same way. Throws vkiso::Error
// naming the first index past the vertices.
Image render_mesh(Renderer& renderer, const Mesh& mesh, const RenderOptions& options);

// Several meshes in one picture, each in its colour, framed together (a
// label map's surfaces). The same checks as render_mesh, on each.
struct ColouredMesh {
    const Mesh* mesh = nullptr;
    glm::vec3 colour{};
};
Image render_meshes(Renderer& renderer, std::span<const ColouredMesh> meshes, const RenderOptions& options);

// A label's colour, the same for a label in every picture: hues a golden
// angle apart (label times 137.5 degrees), saturation 0.6, value 0.95, so
// neighbouring labels differ most.
glm::vec3 label_colour(std::int64_t label);

// The image as a PNG (libpng, fixed settings, no time stamp: the same image
// is the same bytes).
std::vector<std::uint8_t> encode_png(const Image& image);
// Writes encode_png(image) to `path`, complete or not at all (io::write_atomically).
void write_png(const Image& image, const std::filesystem::path& path);

// Pixels that differ from `background` (the silhouette's area, for tests).
std::size_t covered_pixels(const Image& image, glm::vec3 background);

}  // namespace vkiso::render
