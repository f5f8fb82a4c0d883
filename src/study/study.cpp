// The study's driver: every object x every method, measured as the paper
// measures (§4.2), the sphere's volume error over radii (§4.3), a real scan
// compared against MC's mesh (§3.1-3.2), then the tables, the report and the
// figures.
#include "study.hpp"

#include <core/threads.hpp>
#include <io/atomic_file.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/plots_py.hpp>
#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>

namespace vkiso::study {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double relative(double value, double reference) { return (value - reference) / reference; }

json one_sided_json(const measure::OneSided& s) {
    return {{"max", s.max},
            {"mean", s.mean},
            {"rms", s.rms},
            {"samples", s.samples},
            {"vertex_samples", s.vertex_samples},
            {"edge_samples", s.edge_samples},
            {"face_samples", s.face_samples},
            {"samples_per_area", s.samples_per_area}};
}

json comparison_json(const measure::Comparison& c) {
    return {{"hausdorff", c.hausdorff},
            {"forward", one_sided_json(c.forward)},
            {"backward", one_sided_json(c.backward)}};
}

// On `device`, made once per study (per worker of the sweep): a GPU's
// context and pipelines are not made again for every extraction.
Mesh extract_with(const Volume& volume, Method method, float iso, Device& device, double& seconds) {
    ExtractOptions options;
    options.method = method;
    options.iso = iso;
    ExtractInfo info;
    Mesh mesh = device.extract(volume, options, &info);
    seconds = info.seconds;
    return mesh;
}

json counts_json(const measure::Counts& c) {
    return {{"triangles", c.triangles},
            {"vertices", c.vertices},
            {"triangles_nondegenerate", c.triangles_nondegenerate},
            {"vertices_nondegenerate", c.vertices_nondegenerate}};
}

// One object with the four methods: the rows of Fig. 5 and 7-10, 12.
std::vector<json> measure_object(const std::string& spec, const StudyOptions& o, Device& device, std::ostream& progress) {
    const objects::Object object = objects::parse_object(spec);
    const std::array<std::size_t, 3> dims{o.grid, o.grid, o.grid};
    const Volume volume = objects::sample_object(object, dims);
    const objects::ReferenceValues ref = objects::reference_values(object, dims);
    const glm::dvec3 centre = objects::grid_centre(dims);
    const measure::DistanceFn distance = [&](const glm::dvec3& p) {
        return objects::surface_distance(object, p - centre);
    };
    std::vector<json> rows;
    Mesh mc_mesh;
    for (Method method : kAllMethods) {
        const auto start = Clock::now();
        double seconds = 0.0;
        const Mesh mesh = extract_with(volume, method, 0.0f, device, seconds);
        const Mesh clean = drop_degenerate(mesh);
        json row = {{"object", object.id}, {"spec", spec}, {"method", std::string(method_name(method))},
                    {"grid", dims},        {"seconds", seconds}};
        row.update(counts_json(measure::counts(mesh)));
        row["closed"] = measure::edge_counts(mesh).closed();
        const double area = measure::surface_area(mesh);
        // The paper's objects are negative inside: the object is the region below the iso.
        const double bounded = measure::enclosed_volume(mesh, volume, 0.0f);
        row["area"] = area;
        row["area_reference"] = ref.area;
        row["area_error"] = relative(area, ref.area);
        row["volume_below_iso"] = bounded;
        row["volume_above_iso"] = measure::box_volume(measure::grid_box(volume)) - bounded;
        row["volume_reference"] = ref.volume;
        row["volume_error"] = relative(bounded, ref.volume);
        row["reference_tolerance"] = ref.tolerance;
        row["reference_how"] = ref.how;
        if (cuts_tetrahedra(method)) {
            const double tet = tetrahedral_volume(volume, 0.0f, method);
            row["volume_tetrahedral"] = tet;
            row["volume_tetrahedral_error"] = relative(tet, ref.volume);
            row["volumes_differ_by"] = std::abs(tet - bounded) / std::abs(ref.volume);
        } else {
            row["volume_tetrahedral"] = nullptr;
            row["volume_tetrahedral_error"] = nullptr;
            row["volumes_differ_by"] = nullptr;
        }
        // P_ERR over the triangles that are triangles: the zero-area ones of
        // samples equal to the iso are points on the surface (SPEC §1).
        row["p_err"] = measure::position_error(clean, distance);
        row["p_err_all_triangles"] = measure::position_error(mesh, distance);
        const measure::OneSided to_object = measure::distance_to(mesh, distance, o.samples_per_area, o.threads);
        row["vs_object"] = one_sided_json(to_object);
        if (method == Method::mc) {
            mc_mesh = mesh;
            row["vs_mc"] = nullptr;
        } else {
            // The paper's RMS(S, S') takes the points of the method's mesh S'
            // to MC's mesh S: our forward direction.
            const measure::Comparison c = measure::compare(mesh, mc_mesh, {o.samples_per_area, o.threads});
            row["vs_mc"] = comparison_json(c);
        }
        progress << "study: " << spec << " " << method_name(method) << ": " << mesh.triangle_count() << " triangles, area "
                 << std::showpos << std::setprecision(3) << 100.0 * row["area_error"].get<double>() << "%, volume "
                 << 100.0 * row["volume_error"].get<double>() << "%" << std::noshowpos << ", P_ERR "
                 << row["p_err"].get<double>() << " (" << std::setprecision(2) << seconds_since(start) << " s)"
                 << std::setprecision(6) << std::endl;
        rows.push_back(std::move(row));
    }
    return rows;
}

// Fig. 11: Error = (V_TR - V) / V for spheres of radius r. A sphere of radius
// r is sampled on the smallest grid that holds it with a border of 3 (at most
// the study's grid) and of the same parity as the study's grid: the samples
// relative to the centre are then exactly those on the big grid, the mesh
// only moves by whole cells, and the small radii cost little.
// The grid of the sweep's sphere of radius r (above).
std::size_t sweep_grid(double r, std::size_t grid) {
    std::size_t n = std::size_t(std::ceil(2.0 * r)) + 7;
    if ((n ^ grid) & 1) ++n;
    return std::min(n, grid);  // reference_values() refuses a sphere the grid cannot hold
}

std::string number_text(double v) {
    std::ostringstream s;
    s << std::setprecision(6) << v;
    return s.str();
}

// The radii from, from + step, ... <= to, checked before anything is
// measured: finite, a step that moves `from` at all, at most
// kMaxSweepRadii of them, and the largest held by the study's grid.
constexpr double kMaxSweepRadii = 10000;  // the paper's sweep has 113
std::vector<double> sweep_radii(const StudyOptions& o) {
    const double from = o.sweep_from, to = o.sweep_to, step = o.sweep_step;
    const std::string text = number_text(from) + ":" + number_text(to) + ":" + number_text(step);
    if (!std::isfinite(from) || !std::isfinite(to) || !std::isfinite(step) || !(step > 0.0) || !(from > 0.0) ||
        to < from)
        throw Error("study: the sweep " + text + " needs finite 0 < from <= to and a positive step");
    if (from + step == from)
        throw Error("study: the sweep " + text + ": its step is below a double's resolution at " + number_text(from));
    const double count = std::floor((to - from) / step) + 1.0;
    if (!(count <= kMaxSweepRadii))
        throw Error("study: the sweep " + text + " has " + number_text(count) + " radii; at most " +
                    number_text(kMaxSweepRadii));
    std::vector<double> radii;
    for (std::size_t i = 0; i <= std::size_t(count); ++i) {
        const double r = from + double(i) * step;
        if (r > to + 1e-9) break;
        radii.push_back(r);
    }
    // The largest sphere must fit its grid; refused now, not after the objects' minutes.
    const double r = radii.back();
    const std::size_t n = sweep_grid(r, o.grid);
    std::ostringstream spec;
    spec << "sphere:r=" << std::setprecision(17) << r;
    try {
        objects::reference_values(objects::parse_object(spec.str()), {n, n, n});
    } catch (const Error& e) {
        throw Error("study: the sweep's radius " + number_text(r) + ": " + e.what());
    }
    return radii;
}

std::vector<json> sphere_sweep(const StudyOptions& o, const std::vector<double>& radii, unsigned threads,
                               std::ostream& progress) {
    std::vector<json> rows(radii.size() * kMethodCount);
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex progress_lock;
    std::exception_ptr failure;
    auto work = [&] {
        try {
            Device device(o.device);
            for (std::size_t t; (t = next.fetch_add(1)) < radii.size();) {
                const double r = radii[t];
                const std::size_t n = sweep_grid(r, o.grid);
                std::ostringstream spec;
                spec << "sphere:r=" << std::setprecision(17) << r;
                const objects::Object sphere = objects::parse_object(spec.str());
                const std::array<std::size_t, 3> dims{n, n, n};
                const Volume volume = objects::sample_object(sphere, dims);
                const objects::ReferenceValues ref = objects::reference_values(sphere, dims);
                for (std::size_t m = 0; m < kMethodCount; ++m) {
                    const Method method = kAllMethods[m];
                    double seconds = 0.0;
                    const Mesh mesh = extract_with(volume, method, 0.0f, device, seconds);
                    const double bounded = measure::enclosed_volume(mesh, volume, 0.0f);
                    json row = {{"r", r},
                                {"grid", n},
                                {"method", std::string(method_name(method))},
                                {"triangles", mesh.triangle_count()},
                                {"volume_below_iso", bounded},
                                {"volume_reference", ref.volume},
                                {"error", relative(bounded, ref.volume)},
                                {"area_error", relative(measure::surface_area(mesh), ref.area)}};
                    if (cuts_tetrahedra(method)) {
                        const double tet = tetrahedral_volume(volume, 0.0f, method);
                        row["volume_tetrahedral"] = tet;
                        row["error_tetrahedral"] = relative(tet, ref.volume);
                    }
                    rows[kMethodCount * t + m] = std::move(row);
                }
                const std::size_t finished = ++done;
                if (finished % 16 == 0 || finished == radii.size()) {
                    std::lock_guard lock(progress_lock);
                    progress << "study: sphere sweep " << finished << "/" << radii.size() << " radii" << std::endl;
                }
            }
        } catch (...) {
            std::lock_guard lock(progress_lock);
            if (!failure) failure = std::current_exception();
            next = radii.size();
        }
    };
    run_on_threads(threads, "study", work);
    if (failure) std::rethrow_exception(failure);
    return rows;
}

// The real data set (the paper's §4.1 "Real data sets"): only what needs no
// mathematical object, counts, area and the distances to MC's mesh.
json measure_scan(const StudyOptions& o, Device& device, std::ostream& progress) {
    const Volume volume = io::read_volume(o.scan);
    json scan = {{"file", o.scan.string()}, {"iso", o.scan_iso}, {"dims", {volume.nx, volume.ny, volume.nz}},
                 {"spacing", {volume.spacing.x, volume.spacing.y, volume.spacing.z}}};
    json rows = json::array();
    Mesh mc_mesh;
    for (Method method : kAllMethods) {
        const auto start = Clock::now();
        double seconds = 0.0;
        const Mesh mesh = extract_with(volume, method, o.scan_iso, device, seconds);
        json row = {{"method", std::string(method_name(method))}, {"seconds", seconds}};
        row.update(counts_json(measure::counts(mesh)));
        row["area"] = measure::surface_area(mesh);
        // Which side is the object depends on the scan (bright or dark), so both.
        const double below = measure::enclosed_volume(mesh, volume, o.scan_iso);
        row["volume_below_iso"] = below;
        row["volume_above_iso"] = measure::box_volume(measure::grid_box(volume)) - below;
        if (method == Method::mc) {
            mc_mesh = mesh;
            row["vs_mc"] = nullptr;
        } else {
            row["vs_mc"] = comparison_json(measure::compare(mesh, mc_mesh, {o.samples_per_area, o.threads}));
        }
        progress << "study: scan " << method_name(method) << ": " << mesh.triangle_count() << " triangles ("
                 << std::setprecision(3) << seconds_since(start) << " s)" << std::setprecision(6) << std::endl;
        rows.push_back(std::move(row));
    }
    scan["rows"] = rows;
    return scan;
}

std::string csv_number(const json& v) {
    if (v.is_null()) return "";
    std::ostringstream s;
    s << std::setprecision(10) << v.get<double>();
    return s.str();
}

// A field of a row, null when a results.json from before it was added lacks it.
const json& field(const json& row, const char* key) {
    static const json missing;
    const auto it = row.find(key);
    return it == row.end() ? missing : *it;
}

std::string results_csv(const json& rows) {
    std::ostringstream out;
    out << "object,method,triangles,triangles_nondegenerate,vertices,vertices_nondegenerate,area,area_reference,"
           "area_error,volume_below_iso,volume_above_iso,volume_tetrahedral,volume_reference,volume_error,volume_tetrahedral_error,p_err,"
           "hausdorff_vs_mc,forward_vs_mc,backward_vs_mc,rms_vs_mc,mean_vs_mc,hausdorff_vs_object,rms_vs_object,"
           "mean_vs_object,seconds\n";
    for (const json& r : rows) {
        const json& mc = r["vs_mc"];
        out << r["spec"].get<std::string>() << "," << r["method"].get<std::string>() << "," << r["triangles"] << ","
            << r["triangles_nondegenerate"] << "," << r["vertices"] << "," << r["vertices_nondegenerate"] << ","
            << csv_number(r["area"]) << "," << csv_number(r["area_reference"]) << "," << csv_number(r["area_error"])
            << "," << csv_number(field(r, "volume_below_iso")) << "," << csv_number(field(r, "volume_above_iso")) << ","
            << csv_number(r["volume_tetrahedral"]) << ","
            << csv_number(r["volume_reference"]) << "," << csv_number(r["volume_error"]) << ","
            << csv_number(r["volume_tetrahedral_error"]) << "," << csv_number(r["p_err"]) << ","
            << (mc.is_null() ? "" : csv_number(mc["hausdorff"])) << ","
            << (mc.is_null() ? "" : csv_number(mc["forward"]["max"])) << ","
            << (mc.is_null() ? "" : csv_number(mc["backward"]["max"])) << ","
            << (mc.is_null() ? "" : csv_number(mc["forward"]["rms"])) << ","
            << (mc.is_null() ? "" : csv_number(mc["forward"]["mean"])) << "," << csv_number(r["vs_object"]["max"])
            << "," << csv_number(r["vs_object"]["rms"]) << "," << csv_number(r["vs_object"]["mean"]) << ","
            << csv_number(r["seconds"]) << "\n";
    }
    return out.str();
}

std::string sweep_csv(const json& rows) {
    std::ostringstream out;
    out << "r,grid,method,triangles,volume_below_iso,volume_tetrahedral,volume_reference,error,error_tetrahedral,area_error\n";
    for (const json& r : rows)
        out << csv_number(r["r"]) << "," << r["grid"] << "," << r["method"].get<std::string>() << "," << r["triangles"]
            << "," << csv_number(field(r, "volume_below_iso")) << "," << (r.contains("volume_tetrahedral") ? csv_number(r["volume_tetrahedral"]) : "")
            << "," << csv_number(r["volume_reference"]) << "," << csv_number(r["error"]) << ","
            << (r.contains("error_tetrahedral") ? csv_number(r["error_tetrahedral"]) : "") << ","
            << csv_number(r["area_error"]) << "\n";
    return out.str();
}

void write_text(const std::filesystem::path& path, const std::string& text) {
    io::write_atomically(path, [&](std::ostream& out) { out << text; });
}

// The interpreter for plots.py: $VKISO_PYTHON, else Debian's python3 (where
// python3-matplotlib installs), else python3 on the PATH.
std::string python() {
    if (const char* p = std::getenv("VKISO_PYTHON")) return p;
    if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
    return "python3";
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// plots.py's figures, and the renders' where results.json has them (it
// lays out the tiles that draw_renders wrote, with their names).
void draw_figures(const std::filesystem::path& dir, const json& renders) {
    const std::string cmd = "MPLBACKEND=Agg " + shell_quote(python()) + " " + shell_quote((dir / "plots.py").string()) +
                            " " + shell_quote(dir.string()) + " >" + shell_quote((dir / "plots.log").string()) + " 2>&1";
    const int status = std::system(cmd.c_str());
    if (status != 0)
        throw Error("study: drawing the figures failed (python3 with matplotlib is needed; see " +
                    (dir / "plots.log").string() + ")");
    std::vector<std::string> expected = figure_files();
    if (!renders.contains("skipped"))
        expected.insert(expected.end(), render_files().begin(), render_files().end());
    else
        for (const std::string& f : render_files()) std::filesystem::remove(dir / f);  // an earlier run's
    for (const std::string& f : expected)
        if (!std::filesystem::exists(dir / f)) throw Error("study: plots.py did not write " + (dir / f).string());
    std::filesystem::remove(dir / "plots.log");
}

}  // namespace

const std::vector<std::string>& figure_files() {
    static const std::vector<std::string> files = {"fig05_position_error.png", "fig07_rms.png",
                                                   "fig08_hausdorff.png",      "fig09_area.png",
                                                   "fig10_volume.png",         "fig11_sphere_volume_error.png",
                                                   "fig12_triangles.png"};
    return files;
}

std::filesystem::path default_scan() {
    const std::filesystem::path p = "/usr/share/mricron/templates/ch2.nii.gz";
    return std::filesystem::exists(p) ? p : std::filesystem::path();
}

json run_study(const StudyOptions& o, std::ostream& progress) {
    if (o.grid < 8) throw Error("study: the grid must have at least 8 samples per axis");
    const unsigned threads = checked_thread_count(o.threads, "study");
    const std::vector<double> radii = sweep_radii(o);
    const auto start = Clock::now();
    std::filesystem::create_directories(o.out);
    const std::vector<std::string> specs = o.objects.empty() ? objects::object_ids() : o.objects;

    json results;
    if (!o.from_results.empty()) {
        std::ifstream in(o.from_results);
        if (!in) throw Error(o.from_results.string() + ": cannot open the file");
        try {
            results = json::parse(in);
        } catch (const json::exception& e) {
            throw Error(o.from_results.string() + ": not a study's results.json (" + e.what() + ")");
        }
        if (!results.contains("objects") || !results.contains("sphere_sweep"))
            throw Error(o.from_results.string() + ": not a study's results.json (no objects or sphere_sweep)");
        progress << "study: rewriting the outputs from " << o.from_results.string() << std::endl;
    } else {
        results["grid"] = o.grid;
        results["device"] = o.device;
        results["metro"] = o.samples_per_area > 0.0
                               ? json{{"samples_per_area", o.samples_per_area}}
                               : json{{"samples", "Metro's default, 10 samples per face of the larger mesh"}};
        Device device(o.device);
        json rows = json::array();
        for (const std::string& spec : specs)
            for (json& row : measure_object(spec, o, device, progress)) rows.push_back(std::move(row));
        results["objects"] = rows;
        results["sphere_sweep"] = sphere_sweep(o, radii, threads, progress);
        if (!o.scan.empty()) {
            results["scan"] = measure_scan(o, device, progress);
        } else {
            results["scan"] = {{"skipped", "no scan was given (--no-scan, or no --scan and no "
                                                "/usr/share/mricron/templates/ch2.nii.gz)"}};
        }
        results["seconds"] = seconds_since(start);
    }

    write_text(o.out / "results.csv", results_csv(results["objects"]));
    write_text(o.out / "sphere_sweep.csv", sweep_csv(results["sphere_sweep"]));
    write_text(o.out / "results.json", results.dump(2) + "\n");
    write_text(o.out / "report.md", write_report(results));
    write_text(o.out / "plots.py", kPlotsPy);
    if (o.figures) {
        // The renders once the tables stand, then the plots, which lay out
        // the renders' tiles too: results.json says what they show, or why
        // there are none (then there is no figure 4 or 6).
        results["renders"] = draw_renders(o, specs, progress);
        if (results["renders"].contains("skipped"))
            progress << "study: no renders: " << results["renders"]["skipped"].get<std::string>() << std::endl;
        write_text(o.out / "results.json", results.dump(2) + "\n");
        progress << "study: drawing the figures" << std::endl;
        draw_figures(o.out, results["renders"]);
    }
    progress << "study: done in " << std::setprecision(3) << seconds_since(start) << " s; wrote " << o.out.string()
             << std::setprecision(6) << std::endl;
    return results;
}

}  // namespace vkiso::study
