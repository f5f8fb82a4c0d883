// The study's pictures beside its plots: the paper's figure 4 (each object
// under each method) and figure 6 (a few cells at the cube's corner under
// each method, with the triangles drawn). Each picture is a tile drawn
// headless by src/render/ on a Vulkan device, from the extraction's GPU
// buffers, and written to renders/; plots.py lays the tiles out with the
// names of their rows and columns (results.json's "renders").
#include "study.hpp"

#include <core/device.hpp>
#include <objects/objects.hpp>
#include <render/render.hpp>
#include <vkiso/gpu.hpp>

#include <glm/trigonometric.hpp>

#include <array>
#include <cmath>
#include <optional>
#include <string>

namespace vkiso::study {

namespace {

using json = nlohmann::json;

constexpr std::uint32_t kTileWidth = 320, kTileHeight = 240;  // figure 4: a whole object
constexpr std::uint32_t kCornerTile = 400;                    // figure 6: square, a few cells
// Figure 6's view: this many cells across the picture's height at the
// corner, seen from a little off the body diagonal so that the three faces
// take three shades under the headlight and the edges between them show.
constexpr double kCornerCells = 3.5;
constexpr float kCornerFovDeg = 20.0f;  // narrow: the far cells shrink little
constexpr float kCornerAzimuthDeg = 40.0f, kCornerElevationDeg = 32.0f;
// Grey-blue lines, lighter than the default near-black ones, so the many
// triangles of mt6 and ccl show without hiding the shaded surface.
constexpr glm::vec3 kCornerLines{0.32f, 0.35f, 0.42f};

// Where the tiles go, relative to the study's directory.
const std::filesystem::path kTileDir = "renders";

std::string tile_path(const std::string& stem) { return (kTileDir / (stem + ".png")).generic_string(); }

}  // namespace

const std::vector<std::string>& render_files() {
    static const std::vector<std::string> files = {"fig04_surfaces.png", "fig06_cube_edges.png"};
    return files;
}

json draw_renders(const StudyOptions& o, const std::vector<std::string>& specs, std::ostream& progress) {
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
    std::filesystem::create_directories(o.out / kTileDir);
    const std::array<std::size_t, 3> grid = {o.grid, o.grid, o.grid};
    std::vector<std::string> methods;
    for (Method m : kAllMethods) methods.emplace_back(method_name(m));  // methods.txt's, in its order

    // Figure 4: a row per object, a column per method, the default camera.
    render::RenderOptions whole;
    whole.width = kTileWidth;
    whole.height = kTileHeight;
    json fig04_tiles = json::array();
    for (std::size_t row = 0; row < specs.size(); ++row) {
        progress << "study: drawing " << specs[row] << std::endl;
        const gpu::ResidentVolume volume =
            extractor.upload(objects::sample_object(objects::parse_object(specs[row]), grid));
        json tiles = json::array();
        for (Method m : kAllMethods) {
            const std::string file = tile_path("fig04_" + std::to_string(row) + "_" + std::string(method_name(m)));
            render::write_png(render::render_extraction(renderer, extractor, volume, 0.0f, m, whole), o.out / file);
            tiles.push_back(file);
        }
        fig04_tiles.push_back(tiles);
    }

    // Figure 6: the corner of the cube (the study's own cube, else the
    // paper's) on the study's grid, close enough that each method's
    // triangles in the few cells there can be told apart: where the methods
    // cut the cube's edges differently.
    std::string cube = "cube";
    for (const std::string& spec : specs)
        if (spec.rfind("cube", 0) == 0) cube = spec;
    const objects::Object object = objects::parse_object(cube);
    const glm::dvec3 half = 0.5 * glm::dvec3(object.param("a"), object.param("b"), object.param("c"));
    const glm::vec3 corner = glm::vec3(objects::grid_centre(grid) + half);
    render::RenderOptions close;
    close.width = close.height = kCornerTile;
    close.wireframe = true;
    close.lines = kCornerLines;
    close.camera.target = corner;
    close.camera.azimuth_deg = kCornerAzimuthDeg;
    close.camera.elevation_deg = kCornerElevationDeg;
    close.camera.fov_y_deg = kCornerFovDeg;
    close.camera.distance = float(0.5 * kCornerCells / std::tan(glm::radians(0.5 * double(kCornerFovDeg))));
    progress << "study: drawing " << cube << "'s corner" << std::endl;
    const gpu::ResidentVolume volume = extractor.upload(objects::sample_object(object, grid));
    json fig06_tiles = json::array();
    for (Method m : kAllMethods) {
        const std::string file = tile_path("fig06_" + std::string(method_name(m)));
        render::write_png(render::render_extraction(renderer, extractor, volume, 0.0f, m, close), o.out / file);
        fig06_tiles.push_back(file);
    }

    return {{"device", gpu::device_label(context->info())},
            {"grid", o.grid},  // the renders' own: --from-results draws them anew
            {"fig04",
             {{"file", render_files()[0]},
              {"rows", specs},
              {"columns", methods},
              {"tiles", fig04_tiles},
              {"tile_size", {kTileWidth, kTileHeight}}}},
            {"fig06",
             {{"file", render_files()[1]},
              {"object", cube},
              {"corner", {corner.x, corner.y, corner.z}},
              {"cells_across", kCornerCells},
              {"columns", methods},
              {"tiles", fig06_tiles},
              {"tile_size", {kCornerTile, kCornerTile}}}}};
}

}  // namespace vkiso::study
