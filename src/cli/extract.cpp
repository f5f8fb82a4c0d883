// vkiso extract: a volume (an object or a file) in, a mesh file and its figures out.
#include "commands.hpp"
#include "json_out.hpp"
#include "driver_select.hpp"
#include "frame_report.hpp"
#include "frames.hpp"
#include "labels.hpp"
#include "raw_args.hpp"

#include "progress.hpp"

#include <io/mesh/mesh_writers.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/vkiso.hpp>

#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <string>

namespace vkiso::cli {

namespace {

struct ExtractArgs {
    std::string object;
    std::string method = "mc";
    float iso = 0.0f;
    std::string grid = "64";
    std::string device = "auto";
    std::string out;
    bool json = false;
    bool drop_degenerate = false;
    std::string file;  // a volume file, instead of --object
    RawArgs raw;
    bool quiet = false;
    OutputSpace space;
    std::string inside;  // "above" or "below"; empty: above for a file, below for an object
    LabelArgs labels;  // --labels: a label map's surfaces (labels.cpp)
};

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

void run_extract(const ExtractArgs& a) {
    const auto start = Clock::now();
    load_only_drivers_for({a.device});
    ExtractOptions options;
    options.method = parse_method(a.method);
    options.iso = a.iso;
    options.device = a.device;
    options.drop_degenerate = a.drop_degenerate;
    if (a.object.empty() == a.file.empty())
        throw Error("extract: give exactly one of FILE or --object NAME[:key=value,...]");
    const bool from_file = !a.file.empty();
    check_space(a.space, from_file);
    // A scan's object is bright; the paper's are negative inside.
    const Inside inside = a.inside.empty() ? (from_file ? Inside::above : Inside::below) : parse_inside(a.inside);
    // Drawn only on a terminal and after a second; gone before the figures print.
    auto progress = std::make_unique<Progress>(!a.quiet);
    // What the samples will be first (a file's header; an object's are f32),
    // so that the device and the method's pipelines are made before the
    // samples: compiling shaders (on the host, on lavapipe) has handed its
    // memory back by the time they arrive.
    const io::RawOptions raw = a.file.empty() ? io::RawOptions{} : a.raw.parse();
    const io::RawOptions* raw_ptr = io::given(raw);
    SampleType type = SampleType::f32;
    objects::Object object;
    std::array<std::size_t, 3> object_grid{};
    io::FrameChoice volume_index;  // of a time series (--volume T)
    if (!a.file.empty()) {
        if (a.raw.all_volumes())  // one mesh per volume: frames.cpp
            return run_extract_frames({a.file, a.out, a.method, a.raw, options, a.json, a.quiet, a.space, inside});
        volume_index = a.raw.frame();
        const io::VolumeFile header = io::read_volume_planes(a.file, raw_ptr, {}, a.raw.series, volume_index);
        (void)io::pick_frame(header.frames, volume_index, nullptr, a.file);  // refused before the device is made
        type = header.volume.type;
    } else {
        if (!a.raw.volume.empty()) throw Error("extract: --volume picks a volume of a FILE's time series, not of an --object");
        if (a.raw.given())
            throw Error("extract: --raw-dims, --raw-type and --spacing describe a raw FILE, not an --object");
        object = objects::parse_object(a.object);
        object_grid = objects::parse_grid(a.grid);
    }
    double read_seconds = seconds_since(start);

    progress->stage("setting up " + a.device);
    const auto setup_start = Clock::now();
    Device device(a.device);
    device.prepare(options.method, type);
    const double setup_seconds = seconds_since(setup_start);

    const auto read_start = Clock::now();
    Volume volume;
    nlohmann::json frame;  // a file's world frame, as --json reports it; null for an object
    if (!a.file.empty()) {
        progress->stage("reading " + std::filesystem::path(a.file).filename().string());
        io::VolumeFile file = io::read_volume_file(a.file, raw_ptr, progress->callback(), a.raw.series, volume_index);
        frame = frame_json(file, a.space);
        volume = std::move(file.volume);
        place_in_space(volume, &file.world, a.space);
    } else {
        progress->stage("sampling " + object.id);
        volume = objects::sample_object(object, object_grid);
        place_in_space(volume, nullptr, a.space);
    }
    const std::string& input = a.file.empty() ? a.object : a.file;
    read_seconds += seconds_since(read_start);

    ExtractInfo info;
    progress->stage("extracting (" + a.method + ")");
    const auto extract_start = Clock::now();
    // On the grid, as the figures below are measured; into the world after.
    VolumeView grid_view = volume;
    grid_view.frame = glm::dmat4(1.0);
    Mesh mesh = device.extract(grid_view, options, &info);
    const double extract_seconds = seconds_since(extract_start);
    if (!info.fallback.empty())
        std::fprintf(stderr, "vkiso: no usable Vulkan device (%s); falling back to cpu\n", info.fallback.c_str());
    for (const std::string& note : info.notes) std::fprintf(stderr, "vkiso: note: %s\n", note.c_str());

    // The figures need of the volume only its box and its last sample; it was
    // validated by extract, and goes now, so that the mesh is all that is held
    // while it is measured and written.
    const std::array<std::size_t, 3> grid = {volume.nx, volume.ny, volume.nz};
    const measure::Box box = measure::grid_box(volume);
    const bool hi_corner_below = volume.at(grid[0] - 1, grid[1] - 1, grid[2] - 1) < options.iso;
    const glm::dmat4 world = volume.frame;
    volume = Volume{};

    // Linear passes over the mesh with no table of its edges (volume.cpp).
    // The triangles face away from { value < iso }: that side's volume,
    // closed against the grid box, and the rest of the box is the other side
    // (the object, for a scan whose object is bright). Measured on the grid,
    // where the box is; the frame scales every volume by |det|, and the area
    // is the world mesh's.
    const auto measure_start = Clock::now();
    measure::SurfaceFigures figures = measure::surface_figures(mesh, box, hi_corner_below);
    double measure_seconds = seconds_since(measure_start), write_seconds = 0.0;
    const double det = std::abs(glm::determinant(glm::dmat3(world)));
    const bool framed = world != glm::dmat4(1.0);
    transform_mesh(mesh, world);
    if (inside == Inside::above) reverse_facing(mesh);
    // The world mesh's area on a thread of its own while the mesh is written.
    std::future<double> area_of_world = std::async(std::launch::async, [&] {
        if (!framed) return figures.area;
        const auto area_start = Clock::now();
        const double area = measure::surface_area(mesh);
        measure_seconds += seconds_since(area_start);
        return area;
    });
    if (!a.out.empty()) {
        progress->stage("writing " + a.out + ", measuring");
        const auto write_start = Clock::now();
        io::write_mesh(mesh, a.out, progress->callback(), {a.space.note(from_file)});
        write_seconds = seconds_since(write_start);
    }
    if (area_of_world.wait_for(std::chrono::seconds(0)) != std::future_status::ready) progress->stage("measuring");
    const double area = area_of_world.get();
    progress.reset();
    const double below = figures.volume * det, above = measure::box_volume(box) * det - below;
    if (a.json) {
        nlohmann::json j = {{"object", a.object},
                            {"input", input},
                            {"method", a.method},
                            {"iso", a.iso},
                            {"grid", grid},
                            {"device", info.device},
                            {"triangles", mesh.triangle_count()},
                            {"vertices", mesh.vertex_count()},
                            {"area", area},
                            {"volume_below_iso", below},
                            {"volume_above_iso", above},
                            {"seconds", info.seconds},
                            {"setup_seconds", info.setup_seconds},
                            // Wall time of each phase of this command; measure
                            // and write run at once, so they overlap.
                            {"phase_seconds",
                             {{"setup", setup_seconds},
                              {"read", read_seconds},
                              {"extract", extract_seconds},
                              {"measure", measure_seconds},
                              {"write", write_seconds},
                              {"total", seconds_since(start)}}},
                            {"output", a.out},
                            {"frame", frame},
                            {"space", a.space.note(from_file)},
                            {"inside", inside_name(inside)},
                            {"notes", info.notes}};
        if (!info.fallback.empty()) j["device_fallback"] = info.fallback;
        for (const auto& [pass, seconds] : info.passes) j["pass_seconds"][pass] = seconds;
        print_json(j);
    } else {
        std::printf("%s %s on %zux%zux%zu (%s): %zu triangles, %zu vertices, area %.4f, volume below iso %.4f, "
                    "above %.4f, %.3f s%s%s\n",
                    a.method.c_str(), input.c_str(), grid[0], grid[1], grid[2], info.device.c_str(),
                    mesh.triangle_count(), mesh.vertex_count(), area, below, above, info.seconds,
                    a.out.empty() ? "" : " -> ", a.out.c_str());
    }
}

}  // namespace

void add_extract(CLI::App& app) {
    auto args = std::make_shared<ExtractArgs>();
    CLI::App* cmd = app.add_subcommand("extract", "Extract an iso-surface and write it as a mesh");
    cmd->add_option("FILE", args->file, "A volume file: " + io::volume_extensions() + ", a DICOM folder or file, or raw with --raw-dims");
    add_raw_options(cmd, args->raw);
    add_volume_option(cmd, args->raw, true);
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
    cmd->add_option("--object", args->object, "A paper object, NAME[:key=value,...], e.g. torus:c=20,a=8");
    cmd->add_option("--method", args->method, std::string(kMethodChoices))->capture_default_str();
    cmd->add_option("--iso", args->iso, "The iso-value; inside is value >= iso")->capture_default_str();
    cmd->add_option("--grid", args->grid, "Grid for --object: N or NX,NY,NZ")->capture_default_str();
    cmd->add_option("--device", args->device, "auto, cpu (fast, all cores), reference (the one-thread oracle), lavapipe, gpu or gpu:K")->capture_default_str();
    cmd->add_option("-o,--output", args->out, "Output mesh (" + io::mesh_writer_extensions() + ")");
    cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
    cmd->add_option("--space", args->space.name,
                    "Mesh coordinates: ras (a file's default: NIfTI, FreeSurfer, nibabel), lps (ITK, DICOM) or index "
                    "(grid indices)");
    cmd->add_option("--inside", args->inside,
                    "The object's side of the iso: above (a file's default: a bright object) or below (an object's "
                    "default); triangles and normals face out of it");
    cmd->add_flag("--drop-degenerate", args->drop_degenerate,
                  "Collapse the edges whose ends coincide and drop their zero-area triangles (keeps a closed 2-manifold)");
    add_label_options(cmd, args->labels);
    cmd->callback([args, cmd] {
        // A label map: labels.cpp's branch.
        if (args->labels.given())
            return run_extract_labels(args->labels, {args->file, args->object, args->method, args->device, args->out,
                                                     args->raw, args->json, args->drop_degenerate, cmd->count("--iso") > 0,
                                                      args->space, args->inside});
        if (!args->labels.names.empty()) throw Error("extract: --label-names needs --labels");
        run_extract(*args);
    });
}

}  // namespace vkiso::cli
