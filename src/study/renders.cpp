// The study's pictures beside its plots: the paper's figure 4 (each object
// under each method) and figure 6 (the cube's edges under each method, with
// the triangles drawn), each a grid of tiles drawn headless by src/render/ on
// a Vulkan device, from the extraction's GPU buffers.
#include "study.hpp"

#include <core/device.hpp>
#include <objects/objects.hpp>
#include <render/render.hpp>
#include <vkiso/gpu.hpp>

#include <glm/trigonometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>

namespace vkiso::study {

namespace {

constexpr std::uint32_t kTileWidth = 320, kTileHeight = 240, kGap = 4;
constexpr std::uint8_t kGapGrey = 200;

// Tiles (all one size) in rows and columns, with grey gaps between them.
render::Image compose(const std::vector<std::vector<render::Image>>& rows) {
    const std::uint32_t cols = std::uint32_t(rows.front().size()), nrows = std::uint32_t(rows.size());
    render::Image out;
    out.width = cols * kTileWidth + (cols - 1) * kGap;
    out.height = nrows * kTileHeight + (nrows - 1) * kGap;
    out.rgb.assign(std::size_t(out.width) * out.height * 3, kGapGrey);
    for (std::uint32_t r = 0; r < nrows; ++r)
        for (std::uint32_t c = 0; c < cols; ++c)
            for (std::uint32_t y = 0; y < kTileHeight; ++y)
                std::memcpy(&out.rgb[((std::size_t(r) * (kTileHeight + kGap) + y) * out.width + c * (kTileWidth + kGap)) * 3],
                            &rows[r][c].rgb[std::size_t(y) * kTileWidth * 3], kTileWidth * 3);
    return out;
}

}  // namespace

const std::vector<std::string>& render_files() {
    static const std::vector<std::string> files = {"fig04_surfaces.png", "fig06_cube_edges.png"};
    return files;
}

nlohmann::json draw_renders(const StudyOptions& o, const std::vector<std::string>& specs, std::ostream& progress) {
    // The study's device where it names a Vulkan one, else the first that draws.
    const bool vulkan = parse_device(o.device).vulkan();
    gpu::ContextOptions co;
    co.device = vulkan ? o.device : "auto";
    co.graphics = true;
    std::optional<gpu::Context> context;
    try {
        context.emplace(co);
    } catch (const Error& e) {
        return {{"skipped", std::string("no Vulkan device to draw on (") + e.what() + ")"}};
    }
    render::Renderer renderer(*context);
    gpu::Extractor extractor(*context, std::filesystem::path());
    render::RenderOptions options;
    options.width = kTileWidth;
    options.height = kTileHeight;
    const std::array<std::size_t, 3> grid = {o.grid, o.grid, o.grid};
    std::vector<std::string> methods;
    for (Method m : kAllMethods) methods.emplace_back(method_name(m));  // methods.txt's, in its order

    // Figure 4: a row per object, a column per method, the default camera.
    std::vector<std::vector<render::Image>> rows;
    for (const std::string& spec : specs) {
        progress << "study: drawing " << spec << std::endl;
        const gpu::ResidentVolume volume = extractor.upload(objects::sample_object(objects::parse_object(spec), grid));
        rows.emplace_back();
        for (Method m : kAllMethods)
            rows.back().push_back(render::render_extraction(renderer, extractor, volume, 0.0f, m, options));
    }
    render::write_png(compose(rows), o.out / render_files()[0]);

    // Figure 6: one corner of the cube (the study's own cube, else the
    // paper's) and its three edges, close up along the diagonal, with the
    // triangles drawn: where the methods cut the edges differently.
    std::string cube = "cube";
    for (const std::string& spec : specs)
        if (spec.rfind("cube", 0) == 0) cube = spec;
    const objects::Object object = objects::parse_object(cube);
    const glm::dvec3 half = 0.5 * glm::dvec3(object.param("a"), object.param("b"), object.param("c"));
    const glm::vec3 corner = glm::vec3(objects::grid_centre(grid) + half);
    render::RenderOptions close = options;
    close.wireframe = true;
    close.camera.target = corner;
    close.camera.azimuth_deg = 45.0f;
    close.camera.elevation_deg = 35.264f;  // along the body diagonal
    // About a dozen cells of the paper's cube across the picture: its triangles show.
    close.camera.distance = float(0.3 * std::min({half.x, half.y, half.z}) / std::tan(glm::radians(15.0)));
    progress << "study: drawing " << cube << "'s edges" << std::endl;
    const gpu::ResidentVolume volume = extractor.upload(objects::sample_object(object, grid));
    std::vector<render::Image> edges;
    for (Method m : kAllMethods) edges.push_back(render::render_extraction(renderer, extractor, volume, 0.0f, m, close));
    render::write_png(compose({edges}), o.out / render_files()[1]);

    return {{"device", gpu::device_label(context->info())},
            {"fig04", {{"file", render_files()[0]}, {"rows", specs}, {"columns", methods}}},
            {"fig06", {{"file", render_files()[1]}, {"object", cube}, {"columns", methods}}}};
}

}  // namespace vkiso::study
