// vkiso bench: throughput of every pass and end to end, per device and
// method, on the sphere and on a dense random field, or on a volume file.
// Figures, not asserts: the machines are shared and noisy, so compare
// ratios from one run.
#include "commands.hpp"
#include "json_out.hpp"
#include "load_average.hpp"
#include "driver_select.hpp"
#include "raw_args.hpp"

#include <core/threads.hpp>
#include <objects/objects.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

namespace vkiso::cli {

namespace {

// Every method, comma-separated: --methods' default.
std::string all_methods() {
    std::string s;
    for (std::string_view name : kMethodNames) s += (s.empty() ? "" : ",") + std::string(name);
    return s;
}

struct BenchArgs {
    std::string file;  // a volume to time instead of the sphere and the random field
    RawArgs raw;
    float iso = 0.0f;
    std::string grid = "256";
    std::string devices = "reference,cpu,lavapipe";
    std::string methods = all_methods();
    int repeat = 3;
    int iso_sweep = 0;
    double radius = 0;  // --iso-sweep's sphere: 0 means 0.4 of the grid's x size
    unsigned threads = 0;  // cpu's worker threads; 0: one per hardware thread
    bool json = false;
};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

// Uniform noise everywhere: nearly every cell is active, the worst case.
Volume dense_random(std::array<std::size_t, 3> dims) {
    Volume v;
    v.nx = dims[0], v.ny = dims[1], v.nz = dims[2];
    v.samples.resize(v.size());
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (float& s : v.samples) s = u(rng);
    return v;
}

double seconds_of(const std::function<void()>& f) {
    const auto start = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The device `device` names; "auto" without Vulkan is an error here, not
// the CPU: a benchmark names what it times.
Device bench_device(const std::string& device, unsigned threads) {
    return Device(DeviceOptions{device, false, false, threads});
}

// One extraction on a ready device, timed as `extract --json` times it
// (ExtractInfo::seconds: set-up and the heap's trim apart).
Mesh timed(Device& device, const auto& volume, float iso, Method method, ExtractInfo& info) {
    ExtractOptions options;
    options.method = method;
    options.iso = iso;
    return device.extract(volume, options, &info);
}
double extraction_seconds(Device& device, const auto& volume, float iso, Method method) {
    ExtractInfo info;
    timed(device, volume, iso, method, info);
    return info.seconds;
}

// --iso-sweep N: the cost of a new iso-value on a volume already on the
// device, beside a cold extraction (the samples uploaded with it). The
// sphere's field is the distance to its surface, so iso-values in [-r/2, r/2]
// are concentric spheres. On `cpu` the resident volume keeps a copy of the
// samples and their min/max structure (made once: "upload"); on `reference`
// a copy of the samples only, so the two columns measure the same.
void run_iso_sweep(const BenchArgs& a) {
    LoadAverage load;
    load.before = load_average();
    const auto dims = objects::parse_grid(a.grid);
    const double r = a.radius > 0 ? a.radius : 0.4 * double(dims[0]);
    const Volume volume = objects::sample_object(objects::parse_object("sphere:r=" + std::to_string(r)), dims);
    nlohmann::json rows = nlohmann::json::array();
    for (const std::string& device : split(a.devices)) {
        Device backend = bench_device(device, a.threads);
        for (const std::string& mname : split(a.methods)) {
            const Method m = parse_method(mname);
            backend.prepare(m, volume.type);
            ResidentVolume resident;
            const double upload_s = seconds_of([&] { resident = backend.upload(volume); });
            // The same iso-values both ways, the fastest of --repeat runs each.
            double cold_s = 0, sweep_s = 0;
            for (int i = 0; i < a.iso_sweep; ++i) {
                const float iso = float(r * (double(i) / std::max(1, a.iso_sweep - 1) - 0.5));
                double c = 1e300, w = 1e300;
                for (int rep = 0; rep < a.repeat; ++rep) {
                    c = std::min(c, extraction_seconds(backend, volume, iso, m));
                    w = std::min(w, extraction_seconds(backend, resident, iso, m));
                }
                cold_s += c / a.iso_sweep;
                sweep_s += w;
            }
            const double per_iso = sweep_s / a.iso_sweep;
            const std::string& label = backend.label();
            nlohmann::json row = {{"device", label}, {"method", mname}, {"grid", {dims[0], dims[1], dims[2]}},
                                  {"cold_seconds", cold_s}, {"upload_seconds", upload_s}, {"iso_values", a.iso_sweep},
                                  {"seconds_per_iso", per_iso}, {"ratio_to_cold", per_iso / cold_s}};
            if (!a.json)
                std::printf("%-9s %-4s cold %.4f s  upload %.4f s  new iso %.4f s  (%.2f of cold, %d iso-values)\n",
                            label.c_str(), mname.c_str(), cold_s, upload_s, per_iso, per_iso / cold_s, a.iso_sweep);
            rows.push_back(row);
        }
    }
    load.after = load_average();
    if (a.json) print_json(nlohmann::json{{"iso_sweep", rows}, {"load_average", load.json()}});
    else std::printf("%s\n", load.line().c_str());
}

// The fields to time: FILE (at --iso), or the sphere and the random field
// on --grid (at 0).
std::vector<std::pair<std::string, Volume>> bench_fields(const BenchArgs& a) {
    std::vector<std::pair<std::string, Volume>> fields;
    if (!a.file.empty()) {
        const io::RawOptions raw = a.raw.parse();
        fields.emplace_back(std::filesystem::path(a.file).filename().string(),
                            io::read_volume_file(a.file, io::given(raw), {}, a.raw.series).volume);
        return fields;
    }
    if (a.raw.given()) throw Error("bench: --raw-dims, --raw-type and --spacing describe a raw FILE; none was given");
    const auto dims = objects::parse_grid(a.grid);
    fields.emplace_back("sphere", objects::sample_object(objects::parse_object("sphere:r=" + std::to_string(0.4 * double(dims[0]))), dims));
    fields.emplace_back("random", dense_random(dims));
    return fields;
}

void run_bench(const BenchArgs& a) {
    load_only_drivers_for(split(a.devices));
    if (a.repeat < 1) throw Error("bench: --repeat must be at least 1");
    checked_thread_count(a.threads, "bench", "--threads");
    if (a.iso_sweep < 0) throw Error("bench: --iso-sweep must be a count of iso-values");
    if (a.iso_sweep > 0 && !a.file.empty())
        throw Error("bench: --iso-sweep sweeps the sphere field on --grid; it takes no FILE");
    if (a.iso_sweep > 0) return run_iso_sweep(a);
    LoadAverage load;
    load.before = load_average();
    const std::vector<std::pair<std::string, Volume>> fields = bench_fields(a);
    const float iso = a.file.empty() ? 0.0f : a.iso;
    nlohmann::json rows = nlohmann::json::array();
    for (const std::string& device : split(a.devices)) {
        Device backend = bench_device(device, a.threads);
        for (const auto& [field, volume] : fields)
            for (const std::string& mname : split(a.methods)) {
                const Method m = parse_method(mname);
                const std::array<std::size_t, 3> dims{volume.nx, volume.ny, volume.nz};
                const double mcells = double(dims[0] - 1) * double(dims[1] - 1) * double(dims[2] - 1) / 1e6;
                // The pipelines first: set-up is not the extraction (as
                // `extract --json` keeps setup_seconds apart).
                backend.prepare(m, volume.type);
                nlohmann::json best;
                double best_total = 1e300, first_total = 0;
                std::size_t triangles = 0;
                for (int r = 0; r < a.repeat; ++r) {
                    nlohmann::json row;
                    ExtractInfo info;
                    triangles = timed(backend, volume, iso, m, info).triangle_count();
                    for (const auto& [pass, seconds] : info.passes) row["passes"][pass] = seconds;
                    for (const auto& [what, count] : info.counts) row[what] = count;
                    const double total = info.seconds;
                    if (r == 0) first_total = total;
                    if (total < best_total) {
                        best_total = total;
                        best = row;
                    }
                }
                best["device"] = backend.label();
                best["field"] = field;
                best["method"] = mname;
                best["grid"] = {dims[0], dims[1], dims[2]};
                best["triangles"] = triangles;
                best["iso"] = iso;
                best["seconds"] = best_total;        // the fastest run
                best["first_seconds"] = first_total;  // the first, in this process's fresh memory
                best["mcells_per_s"] = mcells / best_total;
                nlohmann::json per_pass;
                for (auto& [pass, secs] : best["passes"].items())
                    per_pass[pass] = secs.get<double>() > 0 ? mcells / secs.get<double>() : 0.0;
                best["pass_mcells_per_s"] = per_pass;
                if (!a.json) {
                    std::printf("%-9s %-7s %-4s %10zu tris  end-to-end %8.1f Mcells/s (%.3f s)  passes:", best["device"].get<std::string>().c_str(),
                                field.c_str(), mname.c_str(), triangles, mcells / best_total, best_total);
                    for (auto& [pass, rate] : per_pass.items()) std::printf(" %s %.0f", pass.c_str(), rate.get<double>());
                    std::printf(" Mcells/s\n");
                    std::fflush(stdout);
                }
                rows.push_back(best);
            }
    }
    load.after = load_average();
    if (a.json) print_json(nlohmann::json{{"bench", rows}, {"load_average", load.json()}});
    else std::printf("%s\n", load.line().c_str());
}

}  // namespace

void add_bench(CLI::App& app) {
    auto args = std::make_shared<BenchArgs>();
    CLI::App* cmd = app.add_subcommand("bench", "Throughput per pass and end to end, per device and method");
    cmd->add_option("FILE", args->file,
                    "A volume file to time instead of the sphere and the random field: " + io::volume_extensions() +
                        ", or raw with --raw-dims");
    add_raw_options(cmd, args->raw);
    CLI::Option* iso = cmd->add_option("--iso", args->iso, "FILE's iso-value (the built-in fields take 0)")->capture_default_str();
    cmd->add_option("--grid", args->grid, "N or NX,NY,NZ: the built-in fields' grid")->capture_default_str();
    cmd->add_option("--devices", args->devices, "Comma-separated: reference, cpu, lavapipe, gpu, gpu:K, auto")->capture_default_str();
    cmd->add_option("--methods", args->methods, "Comma-separated methods")->capture_default_str();
    cmd->add_option("--repeat", args->repeat, "Runs per case; the fastest is reported")->capture_default_str();
    cmd->add_option("--iso-sweep", args->iso_sweep,
                    "N iso-values on a volume kept on the device, beside a cold extraction (the sphere field)");
    cmd->add_option("--radius", args->radius,
                    "--iso-sweep: the sphere's radius (default 0.4 of the grid; compare_vtk.py's sphere is 25, a sparse surface)");
    cmd->add_option("--threads", args->threads, "cpu's worker threads; 0: one per hardware thread")->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->callback([args, iso] {
        if (iso->count() > 0 && args->file.empty()) throw Error("bench: --iso is FILE's iso-value; no FILE was given");
        run_bench(*args);
    });
}

}  // namespace vkiso::cli
