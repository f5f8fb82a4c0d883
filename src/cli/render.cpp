// vkiso render: a shaded picture of a mesh file, of an object's extraction or
// of a volume file's (an iso-surface, or a label map's surfaces in one colour
// each), headless. An object is extracted on the device that draws it and
// drawn from the extraction's buffers as they are; only the picture comes
// back. A volume file is placed in its world (RAS, or --space) and extracted
// on the drawing device to a mesh in that world, which is then drawn; its
// camera is anatomical (--view), superior up.
#include "commands.hpp"
#include "frame_report.hpp"
#include "json_out.hpp"
#include "driver_select.hpp"
#include "labels.hpp"
#include "raw_args.hpp"

#include <io/mesh/mesh_readers.hpp>
#include <io/volume/volume_readers.hpp>
#include <objects/objects.hpp>
#include <render/render.hpp>
#include <core/device.hpp>
#include <vkiso/gpu.hpp>

#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace vkiso::cli {

namespace {

struct RenderArgs {
    std::string input, object, method = "mc", grid = "64", device = "auto", out, size = "800x600";
    float iso = 0.0f;
    std::string eye, target;
    float azimuth = 35.0f, elevation = 25.0f, distance = 0.0f, fov = 30.0f;
    std::uint32_t samples = 4;
    bool wireframe = false, json = false;
    // A volume FILE's.
    RawArgs raw;
    OutputSpace space;
    std::string inside, labels, view;
    // Which options were given (set by the callback from CLI11's counts).
    bool iso_given = false, azimuth_given = false, elevation_given = false;
};

// A scan's anatomical directions in the world its mesh is drawn in: the
// file's RAS (R +x, A +y, S +z), or LPS with --space lps (L +x, P +y, S +z).
struct Anatomy {
    glm::vec3 anterior, left, superior;
};
Anatomy anatomy_of(const OutputSpace& space) {
    if (space.name == "lps") return {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
    return {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}};
}

constexpr const char* kViewNames = "anterior, posterior, left, right, superior, inferior";
// A file's camera when no --view, --azimuth, --elevation or --eye is given.
constexpr const char* kDefaultView = "anterior-left-superior";

// --view: direction names joined by '-'; the camera lies from the target in
// the direction of their normalized sum (anterior-left: 45 degrees between).
glm::vec3 parse_view(const std::string& text, const Anatomy& a) {
    const std::array<std::pair<const char*, glm::vec3>, 6> names = {{{"anterior", a.anterior},
                                                                      {"posterior", -a.anterior},
                                                                      {"left", a.left},
                                                                      {"right", -a.left},
                                                                      {"superior", a.superior},
                                                                      {"inferior", -a.superior}}};
    const std::string hint = std::string(" (each of ") + kViewNames +
                             ", or an oblique view joining some with '-', e.g. anterior-left-superior)";
    std::vector<std::string> seen;
    glm::vec3 sum(0.0f);
    std::istringstream in(text);
    for (std::string word; std::getline(in, word, '-');) {
        std::string lower = word;
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        const auto it = std::find_if(names.begin(), names.end(), [&](const auto& n) { return lower == n.first; });
        if (it == names.end())
            throw Error("render: --view '" + text + "': '" + word + "' is not a direction" + hint);
        if (std::find(seen.begin(), seen.end(), lower) != seen.end())
            throw Error("render: --view '" + text + "' names " + lower + " twice" + hint);
        seen.push_back(lower);
        sum += it->second;
    }
    if (seen.empty()) throw Error("render: --view is empty" + hint);
    // Each name is a unit axis: the sum keeps one unit per name unless two cancel.
    if (std::abs(sum.x) + std::abs(sum.y) + std::abs(sum.z) < float(seen.size()))
        throw Error("render: --view '" + text + "' names opposite directions" + hint);
    return glm::normalize(sum);
}

// The anatomical camera: superior up (anterior up when looking along
// superior), azimuth about superior from anterior towards left, elevation
// towards superior; `towards_eye`, when given, sets azimuth and elevation.
void anatomical_camera(render::Camera& camera, const Anatomy& a, const glm::vec3* towards_eye) {
    camera.up = a.superior;
    camera.front = a.anterior;
    camera.pole_up = a.anterior;
    if (!towards_eye) return;
    const glm::vec3 d = *towards_eye;
    camera.azimuth_deg = glm::degrees(std::atan2(glm::dot(d, a.left), glm::dot(d, a.anterior)));
    camera.elevation_deg = glm::degrees(std::asin(std::clamp(glm::dot(d, a.superior), -1.0f, 1.0f)));
}

bool is_mesh_path(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return !ext.empty() && io::mesh_reader_extensions().find(ext) != std::string::npos;
}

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
    if (a.input.empty() == a.object.empty())
        throw Error("render: give exactly one of MESH or --object NAME[:key=value,...] (or a volume FILE with --iso "
                    "or --labels)");
    // What is drawn: a mesh file, an object, or a volume file's surfaces.
    const bool from_volume = !a.input.empty() && (a.iso_given || !a.labels.empty());
    const bool from_mesh = !a.input.empty() && !from_volume;
    if (from_mesh && !is_mesh_path(a.input))
        throw Error("render: '" + a.input + "' is not a mesh (" + io::mesh_reader_extensions() +
                    "); a volume FILE needs --iso V (or --labels for a label map)");
    if (from_volume && is_mesh_path(a.input))
        throw Error("render: '" + a.input + "' is a mesh; --iso and --labels are for a volume FILE or an --object");
    if (!from_volume) {
        const char* what = from_mesh ? "a mesh file" : "an --object";
        if (a.raw.given() || !a.raw.series.empty())
            throw Error(std::string("render: --raw-dims, --raw-type, --spacing and --series describe a volume FILE, not ") + what);
        if (!a.space.name.empty()) throw Error(std::string("render: --space places a volume FILE, not ") + what);
        if (!a.inside.empty()) throw Error(std::string("render: --inside is for a volume FILE, not ") + what);
        if (!a.labels.empty()) throw Error("render: --labels reads a label map FILE, not an --object");
        if (!a.view.empty())
            throw Error(std::string("render: --view names anatomical directions, which ") + what +
                        " has none of (use --azimuth, --elevation or --eye)");
    } else {
        check_space(a.space, true);
        if (!a.labels.empty() && a.iso_given)
            throw Error("render: --labels takes no --iso (each label's surface lies between it and the rest)");
        if (!a.labels.empty() && a.method != "mc")
            throw Error("render: --labels extracts with discrete Marching Cubes only, not --method " + a.method);
        if (a.space.name == "index" && !a.view.empty())
            throw Error("render: --view names anatomical directions, which --space index has none of (use "
                        "--azimuth, --elevation or --eye)");
        if (!a.view.empty() && (a.azimuth_given || a.elevation_given || !a.eye.empty()))
            throw Error("render: --view places the camera; give it or --azimuth/--elevation/--eye, not both");
    }
    const bool anatomical = from_volume && a.space.name != "index";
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
    // A scan's camera: superior up; --view, or the default oblique view
    // unless --azimuth, --elevation or --eye say otherwise (then about superior).
    std::string view = a.view;
    if (anatomical) {
        const Anatomy anatomy = anatomy_of(a.space);
        if (view.empty() && !a.azimuth_given && !a.elevation_given && a.eye.empty()) view = kDefaultView;
        if (!view.empty()) {
            const glm::vec3 towards_eye = parse_view(view, anatomy);
            anatomical_camera(options.camera, anatomy, &towards_eye);
        } else {
            anatomical_camera(options.camera, anatomy, nullptr);
            if (!a.azimuth_given || !a.elevation_given) {  // the other angle from the default view
                const glm::vec3 towards_eye = parse_view(kDefaultView, anatomy);
                render::Camera c;
                anatomical_camera(c, anatomy, &towards_eye);
                if (!a.azimuth_given) options.camera.azimuth_deg = c.azimuth_deg;
                if (!a.elevation_given) options.camera.elevation_deg = c.elevation_deg;
            }
        }
    }
    render::check_camera(options.camera);  // and whatever else the library refuses, before any work
    const Method method = parse_method(a.method);
    const Inside inside = a.inside.empty() ? Inside::above : parse_inside(a.inside);
    const LabelSelection selection = a.labels.empty() ? LabelSelection{} : parse_label_list(a.labels);

    // The input first: a bad file or object fails before a device starts.
    Mesh mesh;
    Volume volume;
    if (from_mesh) mesh = io::read_mesh(a.input);
    else if (!from_volume) volume = objects::sample_object(objects::parse_object(a.object), objects::parse_grid(a.grid));
    std::map<std::int64_t, Mesh> label_meshes;
    if (from_volume) {
        const io::RawOptions raw = a.raw.parse();
        io::VolumeFile file = io::read_volume_file(a.input, io::given(raw), {}, a.raw.series);
        volume = std::move(file.volume);
        place_in_space(volume, &file.world, a.space);
        if (!a.labels.empty()) {
            // Label maps' surfaces are made on the host's cores (the same
            // bytes as a Vulkan device's, and drawn from the host's meshes
            // either way), in the world, facing out of each label.
            LabelOptions lo;
            lo.device = "cpu";
            lo.inside = inside;
            lo.labels = resolve_labels(selection, labels_present(volume), a.labels);
            label_meshes = extract_labels(volume, lo);
            volume = Volume{};
            if (label_meshes.empty()) throw Error("render: '" + a.input + "' holds no label but 0");
        }
    }

    gpu::ContextOptions co;
    co.device = a.device;
    co.graphics = true;
    gpu::Context context(co);
    render::Renderer renderer(context);
    render::Image image;
    std::size_t triangles = 0;
    if (from_mesh) {
        image = render::render_mesh(renderer, mesh, options);
    } else if (!label_meshes.empty()) {
        std::vector<render::ColouredMesh> parts;
        for (const auto& [label, m] : label_meshes) {
            parts.push_back({&m, render::label_colour(label)});
            triangles += m.triangle_count();
        }
        image = render::render_meshes(renderer, parts, options);
    } else if (from_volume) {
        // On the drawing device, on the grid; into the world after, facing
        // out of the object (extract's rule).
        gpu::Extractor extractor(context);
        if (!extractor.pipeline_cache_note().empty())
            std::fprintf(stderr, "vkiso: note: %s\n", extractor.pipeline_cache_note().c_str());
        VolumeView grid_view = volume;
        grid_view.frame = glm::dmat4(1.0);
        mesh = extractor.extract(grid_view, a.iso, method);
        transform_mesh(mesh, volume.frame);
        if (inside == Inside::above) reverse_facing(mesh);
        volume = Volume{};
        triangles = mesh.triangle_count();
        if (mesh.indices.empty())
            std::fprintf(stderr, "vkiso: note: the surface at --iso %g is empty: the picture is the background\n",
                         double(a.iso));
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
    const std::string input = a.object.empty() ? a.input : a.object;
    const std::string device = gpu::device_label(context.info());
    const bool labelled = !label_meshes.empty();
    if (a.json) {
        nlohmann::json j = {{"input", input},  {"output", a.out}, {"width", image.width}, {"height", image.height},
                            {"device", device}, {"wireframe", a.wireframe}, {"seconds", seconds}};
        if (!from_mesh && !labelled) j["method"] = a.method, j["iso"] = a.iso;
        if (from_volume) {
            j["space"] = a.space.note(true);
            j["inside"] = inside_name(inside);
            j["view"] = view.empty() ? nlohmann::json(nullptr) : nlohmann::json(view);
            j["triangles"] = triangles;
            if (labelled) {
                j["labels"] = nlohmann::json::array();
                for (const auto& [label, m] : label_meshes) {
                    const glm::vec3 c = render::label_colour(label);
                    j["labels"].push_back({{"label", label},
                                           {"triangles", m.triangle_count()},
                                           {"colour", {std::lround(c.r * 255.0f), std::lround(c.g * 255.0f),
                                                       std::lround(c.b * 255.0f)}}});
                }
            }
        }
        print_json(j);
    } else {
        std::string what = from_mesh ? "" : labelled ? " " + std::to_string(label_meshes.size()) + " labels" : " " + a.method;
        if (!view.empty()) what += ", view " + view;
        std::printf("%s%s: %ux%u on %s, %.3f s -> %s\n", input.c_str(), what.c_str(), image.width, image.height,
                    device.c_str(), seconds, a.out.c_str());
    }
}

}  // namespace

void add_render(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Draw a mesh, or an object's or a volume file's extraction, to a PNG, headless");
    cmd->add_option("FILE", a->input,
                    "A mesh file (" + io::mesh_reader_extensions() + "), or with --iso or --labels a volume file: " +
                        io::volume_extensions() + ", a DICOM folder or file, or raw with --raw-dims");
    add_raw_options(cmd, a->raw);
    cmd->add_option("--object", a->object, "A paper object, NAME[:key=value,...], extracted on the drawing device");
    cmd->add_option("--method", a->method, std::string(kMethodChoices) + " (with --object or a volume FILE)")->capture_default_str();
    cmd->add_option("--iso", a->iso, "The iso-value (with --object, or a volume FILE: then it is required)")
        ->capture_default_str();
    cmd->add_option("--labels", a->labels,
                    "A label map FILE: each label's surface in a colour of its own, all in one picture: all (every "
                    "label but 0), or labels and ranges, e.g. 2,41 or 1-10");
    cmd->add_option("--space", a->space.name, "A volume FILE's world: ras (default) or lps (drawn alike), or index");
    cmd->add_option("--inside", a->inside, "A volume FILE's object: above (default: bright) or below the iso-value");
    cmd->add_option("--view", a->view,
                    std::string("A volume FILE's camera, from the target: ") + kViewNames +
                        ", or an oblique view joining some with '-' (e.g. anterior-left); superior up (anterior up "
                        "looking along superior). Default " + kDefaultView);
    cmd->add_option("--grid", a->grid, "Grid for --object: N or NX,NY,NZ")->capture_default_str();
    cmd->add_option("--device", a->device, "auto, lavapipe, gpu or gpu:K")->capture_default_str();
    cmd->add_option("-o,--output", a->out, "The picture (.png)");
    cmd->add_option("--size", a->size, "WIDTHxHEIGHT in pixels")->capture_default_str();
    cmd->add_option("--azimuth", a->azimuth,
                    "Degrees about +y, from +z towards +x (a volume FILE: about superior, from anterior towards left)")
        ->capture_default_str();
    cmd->add_option("--elevation", a->elevation, "Degrees above the xz-plane (a volume FILE: towards superior)")
        ->capture_default_str();
    cmd->add_option("--distance", a->distance, "From the target, world units (default: frames the mesh)");
    cmd->add_option("--eye", a->eye, "X,Y,Z: the camera's position (instead of azimuth, elevation, distance)");
    cmd->add_option("--target", a->target, "X,Y,Z: where it looks (default: the mesh's bounding-box centre)");
    cmd->add_option("--fov", a->fov, "Vertical field of view, degrees")->capture_default_str();
    cmd->add_option("--samples", a->samples, "Multisampling (the device's nearest offered count; 1: none)")
        ->capture_default_str();
    cmd->add_flag("--wireframe", a->wireframe, "Draw the triangles' edges over the surface");
    cmd->add_flag("--json", a->json, "Print one JSON object with the figures");
    cmd->callback([a, cmd] {
        a->iso_given = cmd->count("--iso") > 0;
        a->azimuth_given = cmd->count("--azimuth") > 0;
        a->elevation_given = cmd->count("--elevation") > 0;
        run_render(*a);
    });
}

}  // namespace vkiso::cli
