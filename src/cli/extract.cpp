// vkiso extract: a volume (an object or a file) in, a mesh file and its figures out.
#include "commands.hpp"
#include "json_out.hpp"
#include "driver_select.hpp"
#include "frame_report.hpp"
#include "frames.hpp"
#include "labels.hpp"
#include "raw_args.hpp"
#include "stream_extract.hpp"

#include "progress.hpp"

#include <io/mesh/mesh_writers.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/post.hpp>
#include <vkiso/vkiso.hpp>

#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cctype>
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
    // After extracting (issue 30, docs/postprocess.md), as given; parsed by post_options.
    bool largest = false, fill_cavities = false, optimize = false;
    bool quantize = false;  // --quantize: KHR_mesh_quantization in a .glb
    std::string min_component, smooth, smooth_sinc, decimate, max_error, max_deviation;
    bool post_given() const {
        return largest || fill_cavities || optimize || !min_component.empty() || !smooth.empty() ||
               !smooth_sinc.empty() || !decimate.empty() || !max_error.empty() || !max_deviation.empty();
    }
    std::string memory_limit;  // --memory-limit SIZE: streamed (stream_extract.cpp)
};

// The most iterations --smooth and --smooth-sinc take (docs/bounds.md).
constexpr unsigned long kMaxSmoothIterations = 10000;

unsigned long parse_count(const std::string& flag, const std::string& text, unsigned long lo, unsigned long hi,
                          const char* what) {
    std::size_t used = 0;
    unsigned long value = 0;
    bool ok = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    if (ok) try {
            value = std::stoul(text, &used);
        } catch (const std::exception&) {
            ok = false;
        }
    if (!ok || used != text.size() || value < lo || value > hi)
        throw Error("extract: " + flag + " '" + text + "': " + what + " must be a whole number from " +
                    std::to_string(lo) + " to " + std::to_string(hi));
    return value;
}

double parse_real(const std::string& flag, const std::string& text, const char* what) {
    std::size_t used = 0;
    double value = 0;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (text.empty() || used != text.size() || !std::isfinite(value))
        throw Error("extract: " + flag + " '" + text + "': " + what + " is not a number");
    return value;
}

// The largest stretch of the frame (its 3x3's largest singular value, by
// power iteration on M^T M): world units per unit of the grid's mesh.
double largest_stretch(const glm::dmat4& frame) {
    const glm::dmat3 m(frame);
    const glm::dmat3 mtm = glm::transpose(m) * m;
    glm::dvec3 v(1.0, 0.7, 0.3);
    double s = 1.0;
    for (int i = 0; i < 200; ++i) {
        const glm::dvec3 w = mtm * v;
        s = glm::length(w);
        if (s == 0) return 1.0;
        v = w / s;
    }
    return std::sqrt(s);
}

PostOptions post_options(const ExtractArgs& a, const glm::dmat4& world) {
    PostOptions o;
    o.largest = a.largest;
    o.fill_cavities = a.fill_cavities;
    o.optimize = a.optimize;
    if (!a.min_component.empty())
        o.min_component = parse_count("--min-component", a.min_component, 1, 0xffffffffUL, "the triangle count");
    if (!a.smooth.empty() && !a.smooth_sinc.empty())
        throw Error("extract: --smooth and --smooth-sinc are two ways to smooth: give one");
    if (!a.smooth.empty())
        o.smooth = unsigned(parse_count("--smooth", a.smooth, 1, kMaxSmoothIterations, "the iteration count"));
    if (!a.smooth_sinc.empty()) {
        const std::size_t colon = a.smooth_sinc.find(':');
        o.smooth_sinc = unsigned(parse_count("--smooth-sinc", a.smooth_sinc.substr(0, colon), 1, kMaxSmoothIterations,
                                             "the iteration count (before ':')"));
        if (colon != std::string::npos) {
            const std::string band = a.smooth_sinc.substr(colon + 1);
            o.sinc_pass_band = parse_real("--smooth-sinc", band, "the pass band (after ':')");
            if (!(o.sinc_pass_band > 0 && o.sinc_pass_band < 2))
                throw Error("extract: --smooth-sinc '" + a.smooth_sinc + "': the pass band (after ':') must be greater than 0 and less than 2 (VTK's PassBand; 0.1 by default)");
        }
    }
    if (!a.decimate.empty()) {
        o.decimate = parse_real("--decimate", a.decimate, "the ratio");
        if (!(o.decimate > 0 && o.decimate <= 1))
            throw Error("extract: --decimate '" + a.decimate + "': the ratio of triangles to keep must be greater than 0 and at most 1");
    }
    if (!a.max_error.empty()) {
        o.max_error = parse_real("--max-error", a.max_error, "the error");
        if (!(o.max_error > 0))
            throw Error("extract: --max-error '" + a.max_error + "': the error (world units) must be greater than 0");
    }
    if (!a.max_deviation.empty()) {
        if (a.decimate.empty() && a.max_error.empty())
            throw Error("extract: --max-deviation '" + a.max_deviation + "' bounds decimation: give --decimate or --max-error too");
        if (a.max_deviation == "auto") {
            o.max_deviation = DecimateOptions::kMeanEdge;
        } else if (a.max_deviation == "off") {
            o.max_deviation = 0.0;
        } else {
            o.max_deviation = parse_real("--max-deviation", a.max_deviation, "the distance");
            if (!(o.max_deviation > 0))
                throw Error("extract: --max-deviation '" + a.max_deviation +
                            "': the distance (world units) must be greater than 0, or 'auto' (the mesh's mean edge) or 'off'");
        }
    }
    o.unit_scale = largest_stretch(world);
    return o;
}

nlohmann::json post_json(const PostOptions& o, const PostInfo& info) {
    nlohmann::json j;
    nlohmann::json order = nlohmann::json::array();
    if (o.largest || o.min_component > 0 || o.fill_cavities) {
        order.push_back("components");
        j["components"] = {{"fill_cavities", o.fill_cavities},
                           {"min_component", o.min_component},
                           {"largest", o.largest},
                           {"before", info.components_before},
                           {"after", info.components_after}};
    }
    if (o.smooth > 0) {
        order.push_back("smooth");
        j["smooth"] = {{"method", "taubin"}, {"iterations", o.smooth}, {"lambda", 0.5}, {"mu", taubin_mu(0.5, 0.1)}, {"pass_band", 0.1}};
    }
    if (o.smooth_sinc > 0) {
        order.push_back("smooth");
        j["smooth"] = {{"method", "windowed_sinc"}, {"iterations", o.smooth_sinc}, {"pass_band", o.sinc_pass_band}, {"window", "hamming"}};
    }
    if (info.decimated) {
        order.push_back("decimate");
        j["decimate"] = {{"ratio", o.decimate},
                         {"max_error", o.max_error > 0 ? nlohmann::json(o.max_error) : nlohmann::json(nullptr)},
                         {"triangles_before", info.decimation.triangles_before},
                         {"triangles_after", info.decimation.triangles_after},
                         {"error", info.decimation.error},
                         {"relative_error", info.decimation.relative_error},
                         {"max_deviation", info.decimation.max_deviation > 0 ? nlohmann::json(info.decimation.max_deviation)
                                                                              : nlohmann::json(nullptr)},
                         {"deviation_met", info.decimation.deviation_met},
                         {"passes", info.decimation.passes},
                         {"locked_vertices", info.decimation.locked_vertices},
                         {"pieces", info.decimation.pieces}};
    }
    if (info.optimized) {
        order.push_back("optimize");
        j["optimize"] = {{"acmr_before", info.optimization.before.acmr},
                         {"acmr_after", info.optimization.after.acmr},
                         {"atvr_before", info.optimization.before.atvr},
                         {"atvr_after", info.optimization.after.atvr},
                         {"cache_size", 16}};
    }
    j["order"] = order;
    j["seconds"] = info.seconds;
    return j;
}

std::string post_text(const PostOptions& o, const PostInfo& info) {
    char buf[256];
    std::string s = "  after extracting:";
    if (o.largest || o.min_component > 0 || o.fill_cavities) {
        std::snprintf(buf, sizeof buf, " components %zu -> %zu;", info.components_before, info.components_after);
        s += buf;
    }
    if (o.smooth > 0) s += " smoothed (Taubin, " + std::to_string(o.smooth) + " iterations);";
    if (o.smooth_sinc > 0) {
        std::snprintf(buf, sizeof buf, " smoothed (windowed sinc, %u iterations, pass band %g);", o.smooth_sinc, o.sinc_pass_band);
        s += buf;
    }
    if (info.decimated) {
        std::snprintf(buf, sizeof buf, " decimated %zu -> %zu triangles, error reached %.6g;", info.decimation.triangles_before,
                      info.decimation.triangles_after, info.decimation.error);
        s += buf;
        if (info.decimation.max_deviation > 0) {
            std::snprintf(buf, sizeof buf, " every vertex within %.6g%s (%u passes%s, %zu vertices kept in place);",
                          info.decimation.max_deviation, info.decimation.deviation_met ? "" : ": NOT MET", info.decimation.passes,
                          info.decimation.pieces > 1 ? (" over " + std::to_string(info.decimation.pieces) + " pieces").c_str() : "",
                          info.decimation.locked_vertices);
            s += buf;
        }
    }
    if (info.optimized) {
        std::snprintf(buf, sizeof buf, " optimized: ACMR %.3f -> %.3f, ATVR %.3f -> %.3f;", info.optimization.before.acmr,
                      info.optimization.after.acmr, info.optimization.before.atvr, info.optimization.after.atvr);
        s += buf;
    }
    std::snprintf(buf, sizeof buf, " %.3f s", info.seconds);
    return s + buf;
}

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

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
    if (a.post_given()) (void)post_options(a, glm::dmat4(1.0));  // flags refused before any work
    if (a.quantize) {
        std::string ext = std::filesystem::path(a.out).extension().string();
        for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (ext != ".glb")
            throw Error("extract: --quantize stores positions and normals as integers in a .glb (KHR_mesh_quantization); "
                        "the output '" + a.out + "' is not one");
    }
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
    // Streamed within --memory-limit, or by default where the samples alone
    // would pass the default limit and the mesh goes to a PLY file (or
    // nowhere): docs/streaming.md.
    StreamExtract streamed{a.file, a.object, a.grid, a.out, a.method, a.raw, options, a.json, a.quiet, a.space, inside,
                           0, !a.memory_limit.empty()};
    if (streamed.limit_given) {
        if (a.raw.all_volumes()) throw Error("extract: --memory-limit streams one volume; --volume all is not streamed");
        if (a.post_given() || a.quantize)
            throw Error("extract: --largest, --smooth, --decimate, --quantize and the other steps after extracting need the "
                        "whole mesh; they cannot be streamed (--memory-limit)");
        streamed.memory_limit = parse_memory_size(a.memory_limit, "--memory-limit");
        return run_extract_streamed(streamed);
    }
    if (!a.file.empty()) {
        if (a.raw.all_volumes() && a.post_given())
            throw Error("extract: --largest, --smooth, --decimate and the other steps after extracting take one volume, not --volume all");
        if (a.raw.all_volumes())  // one mesh per volume: frames.cpp
            return run_extract_frames({a.file, a.out, a.method, a.raw, options, a.json, a.quiet, a.space, inside});
        volume_index = a.raw.frame();
        const io::VolumeFile header = io::read_volume_planes(a.file, raw_ptr, {}, a.raw.series, volume_index);
        (void)io::pick_frame(header.frames, volume_index, nullptr, a.file);  // refused before the device is made
        type = header.volume.type;
        const double held = double(header.grid[0]) * double(header.grid[1]) * double(header.grid[2]) *
                            double(sample_size(type) + 1);
        const std::string ext = lower_extension(a.out);
        if (held > double(default_memory_limit()) && !a.drop_degenerate && !a.post_given() && !a.quantize &&
            (a.out.empty() || ext == ".ply") &&
            (!header.compressed || header.inflated)) {
            streamed.memory_limit = default_memory_limit();
            return run_extract_streamed(streamed);
        }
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
    // Taubin smoothing as the first step after extracting runs on a Vulkan
    // device itself (gpu::Extractor::extract_smoothed, the same bytes), the
    // mesh leaving the device smoothed; components before it keep it on the host.
    PostOptions post = post_options(a, volume.frame);
    const PostOptions asked = post;  // what the report says was done
    const measure::Box grid_box = measure::grid_box(volume);
    const GridFaces grid_faces{grid_box.lo, grid_box.hi};
    Mesh mesh;
    bool smoothed_on_device = false;
    std::string smooth_note;
    if ((post.smooth > 0 || post.smooth_sinc > 0) && !post.largest && post.min_component == 0 && !post.fill_cavities &&
        !options.drop_degenerate && device.smooths_on_device()) {
        try {
            // post_process's options for each (src/post/post.cpp).
            if (post.smooth > 0)
                mesh = device.extract_smoothed(grid_view, options, TaubinOptions{post.smooth, 0.5, 0.1, post.threads}, &grid_faces, &info);
            else
                mesh = device.extract_smoothed(grid_view, options, SincOptions{post.smooth_sinc, post.sinc_pass_band, post.threads},
                                               &grid_faces, &info);
            smoothed_on_device = true;
            smooth_note = post.smooth > 0 ? "smoothed on the device (Taubin, " + std::to_string(post.smooth) + " iterations)"
                                          : "smoothed on the device (windowed sinc, " + std::to_string(post.smooth_sinc) + " iterations)";
            post.smooth = post.smooth_sinc = 0;
        } catch (const Error& e) {  // a volume of more than one slab: smoothed on the host after all
            smooth_note = std::string("smoothed on the host: ") + e.what();
        }
    }
    if (!smoothed_on_device) mesh = device.extract(grid_view, options, &info);
    if (!smooth_note.empty()) info.notes.push_back(smooth_note);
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

    // After extracting (docs/postprocess.md): on the grid's mesh, whose box
    // is the grid's; components, smoothing, decimation, render-ready order.
    PostInfo post_info;
    const bool post_ran = asked.any();
    if (post.any()) {
        progress->stage("after extracting");
        mesh = post_process(std::move(mesh), post, &grid_faces, &post_info);
    }

    // Linear passes over the mesh with no table of its edges (volume.cpp).
    // The triangles face away from { value < iso }: that side's volume,
    // closed against the grid box, and the rest of the box is the other side
    // (the object, for a scan whose object is bright). Measured on the grid,
    // where the box is; the frame scales every volume by |det|, and the area
    // is the world mesh's.
    const auto measure_start = Clock::now();
    measure::SurfaceFigures figures;
    bool volumes_known = true;
    try {
        figures = measure::surface_figures(mesh, box, hi_corner_below);
    } catch (const Error& e) {
        // Decimation may leave the mesh open off the box (meshoptimizer keeps
        // the topology as far as it can, docs/postprocess.md): no volumes then.
        if (!post_ran) throw;
        figures.area = measure::surface_area(mesh);
        volumes_known = false;
        info.notes.push_back(std::string("volumes not measured after post-processing: ") + e.what());
        std::fprintf(stderr, "vkiso: note: %s\n", info.notes.back().c_str());
    }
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
        io::write_mesh(mesh, a.out, progress->callback(), {a.space.note(from_file), a.quantize});
        write_seconds = seconds_since(write_start);
    }
    if (area_of_world.wait_for(std::chrono::seconds(0)) != std::future_status::ready) progress->stage("measuring");
    const double area = area_of_world.get();
    progress.reset();
    const double below = figures.volume * det, above = measure::box_volume(box) * det - below;
    const nlohmann::json below_json = volumes_known ? nlohmann::json(below) : nlohmann::json(nullptr);
    const nlohmann::json above_json = volumes_known ? nlohmann::json(above) : nlohmann::json(nullptr);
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
                            {"volume_below_iso", below_json},
                            {"volume_above_iso", above_json},
                            {"seconds", info.seconds},
                            {"setup_seconds", info.setup_seconds},
                            // Wall time of each phase of this command; measure
                            // and write run at once, so they overlap.
                            {"phase_seconds",
                             {{"setup", setup_seconds},
                              {"read", read_seconds},
                              {"extract", extract_seconds},
                              {"post", post_info.seconds},
                              {"measure", measure_seconds},
                              {"write", write_seconds},
                              {"total", seconds_since(start)}}},
                            {"output", a.out},
                            {"frame", frame},
                            {"space", a.space.note(from_file)},
                            {"inside", inside_name(inside)},
                            {"notes", info.notes}};
        if (!info.fallback.empty()) j["device_fallback"] = info.fallback;
        if (post_ran) j["post"] = post_json(asked, post_info);
        if (a.quantize) {
            // The step of the 16-bit grid over the mesh's box, per axis, and
            // the most a position moves (half a step on each axis).
            glm::dvec3 lo(0.0), hi(0.0);
            if (!mesh.positions.empty()) lo = hi = glm::dvec3(mesh.positions[0]);
            for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
            const glm::dvec3 step = (hi - lo) / 65535.0;
            j["quantized"] = {{"extension", "KHR_mesh_quantization"},
                              {"position_bits", 16},
                              {"normal_bits", 8},
                              {"position_step", {step.x, step.y, step.z}},
                              {"max_position_error", 0.5 * glm::length(step)}};
        }
        for (const auto& [pass, seconds] : info.passes) j["pass_seconds"][pass] = seconds;
        print_json(j);
    } else {
        char volumes[128] = "volumes not measured";
        if (volumes_known) std::snprintf(volumes, sizeof volumes, "volume below iso %.4f, above %.4f", below, above);
        std::printf("%s %s on %zux%zux%zu (%s): %zu triangles, %zu vertices, area %.4f, %s, %.3f s%s%s\n",
                    a.method.c_str(), input.c_str(), grid[0], grid[1], grid[2], info.device.c_str(),
                    mesh.triangle_count(), mesh.vertex_count(), area, volumes, info.seconds,
                    a.out.empty() ? "" : " -> ", a.out.c_str());
        if (post_ran) std::printf("%s\n", post_text(asked, post_info).c_str());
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
    cmd->add_flag("--largest", args->largest, "After extracting: keep only the largest component (by area)");
    cmd->add_option("--min-component", args->min_component, "After extracting: drop components of fewer than N triangles")->type_name("N");
    cmd->add_flag("--fill-cavities", args->fill_cavities, "After extracting: drop components inside a closed component");
    cmd->add_option("--smooth", args->smooth, "Taubin lambda|mu smoothing, N iterations (lambda 0.5, pass band 0.1)")->type_name("N");
    cmd->add_option("--smooth-sinc", args->smooth_sinc, "Windowed-sinc smoothing as VTK's, N[:PASSBAND] (pass band 0.1 by default)")->type_name("N[:PASSBAND]");
    cmd->add_option("--decimate", args->decimate, "Decimate (meshoptimizer) to RATIO of the triangles, in (0, 1]")->type_name("RATIO");
    cmd->add_option("--max-error", args->max_error, "Decimate while the error stays under E (world units)")->type_name("E");
    cmd->add_option("--max-deviation", args->max_deviation,
                    "Decimating: keep every input vertex within D (world units) of the result; "
                    "auto (default): the mesh's mean edge length; off: no bound")
        ->type_name("D|auto|off");
    cmd->add_flag("--optimize", args->optimize, "Reorder for the vertex cache and vertex fetch; report ACMR and ATVR");
    cmd->add_flag("--quantize", args->quantize,
                  "In a .glb: 16-bit positions and 8-bit normals (KHR_mesh_quantization): half the vertex bytes");
    cmd->add_option("--memory-limit", args->memory_limit,
                    "Stream the volume a slab of planes at a time and the mesh into a PLY file as it is made, the "
                    "process's memory within SIZE (512M, 2G; default: half of physical memory, streamed only where "
                    "the volume would not fit it): docs/streaming.md");
    add_label_options(cmd, args->labels);
    cmd->callback([args, cmd] {
        // A label map: labels.cpp's branch.
        if (args->labels.given() && !args->memory_limit.empty())
            throw Error("extract: --memory-limit streams an iso-surface; --labels is not streamed");
        if (args->labels.given() && args->quantize && !args->out.empty() &&
            std::filesystem::path(args->out).extension() != ".glb" && std::filesystem::path(args->out).extension() != ".GLB")
            throw Error("extract: --quantize stores positions and normals as integers in a .glb (KHR_mesh_quantization); "
                        "the output '" + args->out + "' is not one");
        if (args->labels.given() && args->post_given())
            throw Error("extract: --largest, --smooth, --decimate and the other steps after extracting take one surface, not --labels");
        if (args->labels.given())
            return run_extract_labels(args->labels, {args->file, args->object, args->method, args->device, args->out,
                                                     args->raw, args->json, args->drop_degenerate, cmd->count("--iso") > 0,
                                                      args->space, args->inside, args->quantize});
        if (!args->labels.names.empty()) throw Error("extract: --label-names needs --labels");
        run_extract(*args);
    });
}

}  // namespace vkiso::cli
