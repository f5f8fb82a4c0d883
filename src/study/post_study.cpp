// The study after extracting (issue 30, part 6): the question a user has,
// "which method should I use when I smooth and decimate anyway?". For each
// object and method: the paper's measures against the exact object (area and
// volume errors, P_ERR, distance from the mesh to the object: Hausdorff,
// mean, RMS) as extracted, after 10 Taubin iterations, after 20 windowed-sinc
// iterations, and after those 20 and decimation to the same triangle count
// for every method (a quarter of mc's).
#include "study.hpp"

#include <io/atomic_file.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/post.hpp>
#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

namespace vkiso::study {

namespace {

using json = nlohmann::json;

json measures(const Mesh& mesh, const Volume& volume, const objects::ReferenceValues& ref,
              const measure::DistanceFn& distance, const StudyOptions& o) {
    json row;
    row["triangles"] = mesh.triangle_count();
    const double area = measure::surface_area(mesh);
    row["area_error"] = (area - ref.area) / ref.area;
    try {
        const double v = measure::enclosed_volume(mesh, volume, 0.0f);
        row["volume_error"] = (v - ref.volume) / ref.volume;
    } catch (const Error&) {
        row["volume_error"] = nullptr;  // open off the box (decimation may leave it so)
    }
    row["p_err"] = measure::position_error(mesh, distance);
    const measure::OneSided d = measure::distance_to(mesh, distance, o.samples_per_area, o.threads);
    row["hausdorff"] = d.max;
    row["mean"] = d.mean;
    row["rms"] = d.rms;
    row["non_manifold_edges"] = measure::edge_counts(mesh).nonmanifold;
    return row;
}

std::string pct(const json& v) {
    if (v.is_null()) return "—";
    std::ostringstream s;
    s << std::showpos << std::fixed << std::setprecision(3) << 100.0 * v.get<double>() << " %";
    return s.str();
}

std::string num(const json& v, int digits = 4) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << v.get<double>();
    return s.str();
}

const char* const kStages[] = {"extracted", "taubin 10", "sinc 20", "sinc 20 + decimated"};

}  // namespace

json run_post_study(const StudyOptions& o, std::ostream& progress) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::string> specs = o.objects.empty() ? objects::object_ids() : o.objects;
    std::filesystem::create_directories(o.out);
    json rows = json::array();
    for (const std::string& spec : specs) {
        const objects::Object object = objects::parse_object(spec);
        const std::array<std::size_t, 3> dims{o.grid, o.grid, o.grid};
        const Volume volume = objects::sample_object(object, dims);
        const objects::ReferenceValues ref = objects::reference_values(object, dims);
        const glm::dvec3 centre = objects::grid_centre(dims);
        const measure::DistanceFn distance = [&](const glm::dvec3& p) { return objects::surface_distance(object, p - centre); };
        const GridFaces faces = grid_faces(volume);
        std::size_t target = 0;
        for (Method method : kAllMethods) {
            // Degenerate triangles collapsed first (--drop-degenerate): they
            // stop meshoptimizer short of the count (docs/postprocess.md).
            const Mesh mesh = drop_degenerate(extract(volume, ExtractOptions{method, 0.0f, o.device}));
            if (target == 0) target = std::max<std::size_t>(mesh.triangle_count() / 4, 1);  // mc's, the first
            Mesh taubin = mesh, sinc = mesh;
            smooth_taubin(taubin, TaubinOptions{10, 0.5, 0.1, o.threads}, &faces);
            smooth_windowed_sinc(sinc, SincOptions{20, 0.1, o.threads}, &faces);
            DecimateInfo info;
            const Mesh decimated =
                decimate(sinc, DecimateOptions{std::min(1.0, double(target) / double(std::max<std::size_t>(sinc.triangle_count(), 1)))}, &info);
            const Mesh* stages[] = {&mesh, &taubin, &sinc, &decimated};
            for (int s = 0; s < 4; ++s) {
                json row = measures(*stages[s], volume, ref, distance, o);
                row["object"] = object.id;
                row["spec"] = spec;
                row["method"] = std::string(method_name(method));
                row["stage"] = kStages[s];
                if (s == 3) row["decimation_error"] = info.error, row["target_triangles"] = target;
                progress << "study --post: " << spec << " " << method_name(method) << " " << kStages[s] << ": "
                         << row["triangles"].get<std::size_t>() << " triangles, RMS to the object "
                         << row["rms"].get<double>() << std::endl;
                rows.push_back(std::move(row));
            }
        }
    }
    json results = {{"grid", o.grid}, {"rows", rows}, {"device", o.device}};

    // post.csv: one line per object, method and stage.
    std::ostringstream csv;
    csv << std::setprecision(10)
        << "object,method,stage,triangles,area_error,volume_error,p_err,hausdorff,mean,rms,non_manifold_edges\n";
    for (const json& r : rows)
        csv << r["spec"].get<std::string>() << "," << r["method"].get<std::string>() << "," << r["stage"].get<std::string>()
            << "," << r["triangles"].get<std::size_t>() << "," << r["area_error"].get<double>() << ","
            << (r["volume_error"].is_null() ? std::string() : std::to_string(r["volume_error"].get<double>())) << ","
            << r["p_err"].get<double>() << "," << r["hausdorff"].get<double>() << "," << r["mean"].get<double>() << ","
            << r["rms"].get<double>() << "," << r["non_manifold_edges"].get<std::size_t>() << "\n";
    io::write_atomically(o.out / "post.csv", [&](std::ostream& out) { out << csv.str(); });

    // post.md: a table per object, and the answer: each method's rank by RMS
    // distance to the object after smoothing and decimating, averaged.
    std::ostringstream md;
    md << "# After smoothing and decimating: which method?\n\n"
       << "Each object on a " << o.grid << "³ grid (`vkiso study --post`), every method's mesh with its degenerate "
       << "triangles collapsed, then 10 Taubin iterations, or 20 windowed-sinc iterations, and those 20 "
       << "decimated (meshoptimizer, every vertex held within the mesh's mean edge) to a quarter of mc's triangle count. Distances are from Metro's samples of "
       << "the mesh to the exact object; errors against the exact area and volume.\n\n";
    std::map<std::string, double> rank_sum;
    std::map<std::string, int> ranked;
    std::string current;
    std::vector<std::pair<double, std::string>> final_rms;
    auto close_object = [&] {
        std::sort(final_rms.begin(), final_rms.end());
        // Equal figures share their ranks' mean (mc33 is mc wherever no cell is ambiguous).
        for (std::size_t i = 0; i < final_rms.size();) {
            std::size_t j = i;
            while (j < final_rms.size() && final_rms[j].first == final_rms[i].first) ++j;
            for (std::size_t k = i; k < j; ++k) rank_sum[final_rms[k].second] += 0.5 * double(i + 1 + j), ++ranked[final_rms[k].second];
            i = j;
        }
        if (!final_rms.empty()) md << "\nAfter decimating, the lowest RMS distance: **" << final_rms.front().second << "**.\n\n";
        final_rms.clear();
    };
    for (const json& r : rows) {
        if (r["spec"] != current) {
            if (!current.empty()) close_object();
            current = r["spec"].get<std::string>();
            md << "## " << current << "\n\n| method | stage | triangles | area error | volume error | P_ERR | Hausdorff | mean | RMS |\n"
               << "|---|---|--:|--:|--:|--:|--:|--:|--:|\n";
        }
        md << "| " << r["method"].get<std::string>() << " | " << r["stage"].get<std::string>() << " | "
           << r["triangles"].get<std::size_t>() << " | " << pct(r["area_error"]) << " | " << pct(r["volume_error"]) << " | "
           << num(r["p_err"], 5) << " | " << num(r["hausdorff"]) << " | " << num(r["mean"], 5) << " | " << num(r["rms"], 5)
           << " |\n";
        if (r["stage"] == "sinc 20 + decimated") final_rms.emplace_back(r["rms"].get<double>(), r["method"].get<std::string>());
    }
    close_object();
    std::vector<std::pair<double, std::string>> order;
    for (const auto& [m, sum] : rank_sum) order.emplace_back(sum / ranked[m], m);
    std::sort(order.begin(), order.end());
    md << "## The answer\n\nMean rank by RMS distance to the object after smoothing and decimating to the same "
          "count (1 is best), over the objects above:\n\n| method | mean rank |\n|---|--:|\n";
    for (const auto& [rank, m] : order) md << "| " << m << " | " << num(json(rank), 2) << " |\n";
    results["mean_rank"] = json::object();
    for (const auto& [rank, m] : order) results["mean_rank"][m] = rank;
    io::write_atomically(o.out / "post.md", [&](std::ostream& out) { out << md.str(); });
    results["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    io::write_atomically(o.out / "post.json", [&](std::ostream& out) { out << results.dump(1) << "\n"; });
    return results;
}

}  // namespace vkiso::study
