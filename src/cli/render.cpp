// vkiso render: a shaded picture of a mesh file or of an object's extraction,
// headless. An object is extracted on the device that draws it and drawn from
// the extraction's buffers as they are; only the picture comes back.
#include "commands.hpp"
#include "json_out.hpp"
#include "driver_select.hpp"

#include <io/mesh/mesh_readers.hpp>
#include <objects/objects.hpp>
#include <render/render.hpp>
#include <core/device.hpp>
#include <vkiso/gpu.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace vkiso::cli {

namespace {

struct RenderArgs {
    std::string mesh, object, method = "mc", grid = "64", device = "auto", out, size = "800x600";
    float iso = 0.0f;
    std::string eye, target;
    float azimuth = 35.0f, elevation = 25.0f, distance = 0.0f, fov = 30.0f;
    std::uint32_t samples = 4;
    bool wireframe = false, json = false;
};

// "X,Y,Z" as a point; `what` names the flag in the error.
glm::vec3 parse_point(const std::string& text, const char* what) {
    std::istringstream in(text);
    glm::vec3 p;
    char c1 = 0, c2 = 0;
    if (!(in >> p.x >> c1 >> p.y >> c2 >> p.z) || c1 != ',' || c2 != ',' || !(in >> std::ws).eof())
        throw Error(std::string("render: ") + what + " '" + text + "' is not X,Y,Z");
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error(std::string("render: ") + what + " '" + text + "' must be finite");
    return p;
}

// "WxH", each 1 to 16384.
std::pair<std::uint32_t, std::uint32_t> parse_size(const std::string& text) {
    std::istringstream in(text);
    long w = 0, h = 0;
    char x = 0;
    if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || !(in >> std::ws).eof() || w < 1 || h < 1 || w > 16384 ||
        h > 16384)
        throw Error("render: --size '" + text + "' is not WIDTHxHEIGHT with each from 1 to 16384");
    return {std::uint32_t(w), std::uint32_t(h)};
}

using Clock = std::chrono::steady_clock;

void run_render(const RenderArgs& a) {
    const auto start = Clock::now();
    load_only_drivers_for({a.device});
    if (a.mesh.empty() == a.object.empty()) throw Error("render: give exactly one of MESH or --object NAME[:key=value,...]");
    if (a.out.empty()) throw Error("render: -o OUT.png is required");
    if (std::filesystem::path(a.out).extension() != ".png")
        throw Error("render: output '" + a.out + "' must end in .png");
    if (!parse_device(a.device).vulkan())
        throw Error("render: it draws with Vulkan; --device must be auto, lavapipe, gpu or gpu:K, not '" + a.device + "'");
    render::RenderOptions options;
    std::tie(options.width, options.height) = parse_size(a.size);
    if (a.samples < 1 || a.samples > 64) throw Error("render: --samples must be 1 to 64");
    options.samples = a.samples;
    options.wireframe = a.wireframe;
    options.camera.azimuth_deg = a.azimuth;
    options.camera.elevation_deg = a.elevation;
    options.camera.fov_y_deg = a.fov;
    if (!(a.fov >= render::kMinFovDeg && a.fov <= render::kMaxFovDeg))
        throw Error("render: --fov " + std::to_string(a.fov) + " must lie between " + std::to_string(render::kMinFovDeg) +
                    " and " + std::to_string(render::kMaxFovDeg) + " degrees");
    if (!std::isfinite(a.azimuth) || !std::isfinite(a.elevation))
        throw Error("render: --azimuth and --elevation must be finite");
    if (a.distance != 0.0f) {
        if (!(a.distance > 0.0f && std::isfinite(a.distance))) throw Error("render: --distance must be positive and finite");
        options.camera.distance = a.distance;
    }
    if (!a.eye.empty()) options.camera.eye = parse_point(a.eye, "--eye");
    if (!a.target.empty()) options.camera.target = parse_point(a.target, "--target");
    if (options.camera.eye && options.camera.target && *options.camera.eye == *options.camera.target)
        throw Error("render: --eye and --target are the same point, so there is no direction to look in");
    render::check_camera(options.camera);  // and whatever else the library refuses, before any work
    const Method method = parse_method(a.method);

    // The input first: a bad file or object fails before a device starts.
    Mesh mesh;
    Volume volume;
    if (!a.mesh.empty()) mesh = io::read_mesh(a.mesh);
    else volume = objects::sample_object(objects::parse_object(a.object), objects::parse_grid(a.grid));

    gpu::ContextOptions co;
    co.device = a.device;
    co.graphics = true;
    gpu::Context context(co);
    render::Renderer renderer(context);
    render::Image image;
    if (!a.mesh.empty()) {
        image = render::render_mesh(renderer, mesh, options);
    } else {
        gpu::Extractor extractor(context);
        if (!extractor.pipeline_cache_note().empty())
            std::fprintf(stderr, "vkiso: note: %s\n", extractor.pipeline_cache_note().c_str());
        const gpu::ResidentVolume resident = extractor.upload(volume.view());
        image = render::render_extraction(renderer, extractor, resident, a.iso, method, options);
    }
    render::write_png(image, a.out);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const std::string input = a.mesh.empty() ? a.object : a.mesh;
    const std::string device = gpu::device_label(context.info());
    if (a.json) {
        nlohmann::json j = {{"input", input},  {"output", a.out}, {"width", image.width}, {"height", image.height},
                            {"device", device}, {"wireframe", a.wireframe}, {"seconds", seconds}};
        if (a.mesh.empty()) j["method"] = a.method, j["iso"] = a.iso;
        print_json(j);
    } else {
        std::printf("%s%s%s: %ux%u on %s, %.3f s -> %s\n", input.c_str(), a.mesh.empty() ? " " : "",
                    a.mesh.empty() ? a.method.c_str() : "", image.width, image.height, device.c_str(), seconds,
                    a.out.c_str());
    }
}

}  // namespace

void add_render(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Draw a mesh or an object's extraction to a PNG, headless");
    cmd->add_option("MESH", a->mesh, "A mesh file (.ply)");
    cmd->add_option("--object", a->object, "A paper object, NAME[:key=value,...], extracted on the drawing device");
    cmd->add_option("--method", a->method, "mc, mt5, mt6 or ccl (with --object)")->capture_default_str();
    cmd->add_option("--iso", a->iso, "The iso-value (with --object)")->capture_default_str();
    cmd->add_option("--grid", a->grid, "Grid for --object: N or NX,NY,NZ")->capture_default_str();
    cmd->add_option("--device", a->device, "auto, lavapipe, gpu or gpu:K")->capture_default_str();
    cmd->add_option("-o,--output", a->out, "The picture (.png)");
    cmd->add_option("--size", a->size, "WIDTHxHEIGHT in pixels")->capture_default_str();
    cmd->add_option("--azimuth", a->azimuth, "Degrees about +y, from +z towards +x")->capture_default_str();
    cmd->add_option("--elevation", a->elevation, "Degrees above the xz-plane")->capture_default_str();
    cmd->add_option("--distance", a->distance, "From the target, world units (default: frames the mesh)");
    cmd->add_option("--eye", a->eye, "X,Y,Z: the camera's position (instead of azimuth, elevation, distance)");
    cmd->add_option("--target", a->target, "X,Y,Z: where it looks (default: the mesh's bounding-box centre)");
    cmd->add_option("--fov", a->fov, "Vertical field of view, degrees")->capture_default_str();
    cmd->add_option("--samples", a->samples, "Multisampling (the device's nearest offered count; 1: none)")
        ->capture_default_str();
    cmd->add_flag("--wireframe", a->wireframe, "Draw the triangles' edges over the surface");
    cmd->add_flag("--json", a->json, "Print one JSON object with the figures");
    cmd->callback([a] { run_render(*a); });
}

}  // namespace vkiso::cli
