// report.md: each of the paper's findings (Patera & Skala, §4.2, §4.3, §5)
// quoted, set beside what our numbers say, with a verdict computed from the
// numbers and the reason we see for any difference. Nothing here is typed in
// by hand but the paper's words and the explanations; every figure and every
// verdict comes from results.json.
#include "study.hpp"

#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace vkiso::study {

namespace {

using json = nlohmann::json;

// Every method (src/tables/methods.txt), and those measured against MC's surface.
const std::vector<std::string> kMethods(std::begin(kMethodNames), std::end(kMethodNames));
const std::vector<std::string> kTetMethods = [] {
    std::vector<std::string> m;
    for (const std::string& name : kMethods)
        if (name != "mc") m.push_back(name);
    return m;
}();

std::string fmt(double v, const char* f = "%.4g") {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}
std::string pct(double v) { return fmt(100.0 * v, "%+.3f%%"); }

class Results {
public:
    explicit Results(const json& r) : r_(r) {
        for (const json& row : r["objects"]) {
            const std::string spec = row["spec"];
            if (std::find(objects_.begin(), objects_.end(), spec) == objects_.end()) objects_.push_back(spec);
            rows_[{spec, row["method"].get<std::string>()}] = &row;
        }
    }
    const std::vector<std::string>& objects() const { return objects_; }
    bool has(const std::string& obj) const { return std::find(objects_.begin(), objects_.end(), obj) != objects_.end(); }
    const json& row(const std::string& obj, const std::string& m) const { return *rows_.at({obj, m}); }

    double p_err(const std::string& o, const std::string& m) const { return row(o, m)["p_err"]; }
    double rms(const std::string& o, const std::string& m) const { return row(o, m)["vs_mc"]["forward"]["rms"]; }
    double hausdorff(const std::string& o, const std::string& m) const { return row(o, m)["vs_mc"]["hausdorff"]; }
    double area_error(const std::string& o, const std::string& m) const { return row(o, m)["area_error"]; }
    double area(const std::string& o, const std::string& m) const { return row(o, m)["area"]; }
    // The paper's tetrahedral volume where it exists, the bounded one for mc.
    double volume_error(const std::string& o, const std::string& m) const {
        const json& v = row(o, m)["volume_tetrahedral_error"];
        return v.is_null() ? row(o, m)["volume_error"].get<double>() : v.get<double>();
    }
    double triangles(const std::string& o, const std::string& m) const { return row(o, m)["triangles"]; }
    double triangles_clean(const std::string& o, const std::string& m) const {
        return row(o, m)["triangles_nondegenerate"];
    }

    template <class F>
    std::string argbest(const std::string& o, const std::vector<std::string>& methods, F value, bool largest) const {
        std::string best = methods[0];
        for (const std::string& m : methods)
            if (largest ? value(o, m) > value(o, best) : value(o, m) < value(o, best)) best = m;
        return best;
    }

    const json& raw() const { return r_; }

private:
    const json& r_;
    std::vector<std::string> objects_;
    std::map<std::pair<std::string, std::string>, const json*> rows_;
};

struct Finding {
    std::string figure, paper, ours;
    bool agrees;
    std::string why;
};

// "value by method" for one object, e.g. "mc 0.0087, mt5 0.0061, ...".
template <class F>
std::string line_of(const std::string& o, const std::vector<std::string>& methods, F value,
                    const char* f = "%.4g") {
    std::string s;
    for (const std::string& m : methods) s += (s.empty() ? "" : ", ") + m + " " + fmt(value(o, m), f);
    return s;
}

std::vector<Finding> findings(const Results& r) {
    std::vector<Finding> out;
    auto P = [&](const std::string& o, const std::string& m) { return r.p_err(o, m); };
    auto RMS = [&](const std::string& o, const std::string& m) { return r.rms(o, m); };
    auto H = [&](const std::string& o, const std::string& m) { return r.hausdorff(o, m); };
    auto AE = [&](const std::string& o, const std::string& m) { return std::abs(r.area_error(o, m)); };
    auto A = [&](const std::string& o, const std::string& m) { return r.area(o, m); };
    auto VE = [&](const std::string& o, const std::string& m) { return r.volume_error(o, m); };
    auto T = [&](const std::string& o, const std::string& m) { return r.triangles(o, m); };
    auto T_clean = [&](const std::string& o, const std::string& m) { return r.triangles_clean(o, m); };

    if (r.has("cube")) {
        const std::string worst = r.argbest("cube", kMethods, P, true);
        out.push_back({"Fig. 5", "\"For a cube the CCL method gives the worst results\" (position difference).",
                       "cube P_ERR: " + line_of("cube", kMethods, P) + "; worst: " + worst + ".", worst == "ccl",
                       "CCL's centre samples, the means of 8 corners, round the cube's edges: the centre of a cell "
                       "astride an edge reads a value that the distance field does not have there, so its "
                       "triangles cut the corner (the paper's Fig. 6)."});
    }
    if (r.has("csph")) {
        const bool monotone = P("csph", "mc") < P("csph", "mt5") && P("csph", "mt5") < P("csph", "mt6") &&
                              P("csph", "mt6") < P("csph", "ccl");
        out.push_back({"Fig. 5", "csph: \"The more tetrahedra we create the worse results we get.\"",
                       "csph P_ERR: " + line_of("csph", kMethods, P) + ".", monotone,
                       monotone ? "The order follows the number of tetrahedra per cell (MC none, 5, 6, 12)."
                                : "Only CCL is clearly worse; MT5 and MT6 come out better than MC here. Away from the "
                                  "rims csph is a plane and a sphere, where finer tetrahedra put centroids closer to "
                                  "the surface; the error that grows with the tetrahedra is the rim's, where the "
                                  "sphere meets the faces at a 33 degree wedge no method resolves on a unit grid, "
                                  "and CCL's averaged centres blur that wedge most."});
    }
    if (r.has("torus")) {
        const std::string worst = r.argbest("torus", kMethods, P, true);
        out.push_back({"Fig. 5", "\"Surprisingly for a torus the MT6 method gives the greatest position difference.\"",
                       "torus P_ERR: " + line_of("torus", kMethods, P) + "; greatest: " + worst + ".",
                       worst == "mt6",
                       worst == "mt6"
                           ? "The paper's reason: MT6 interpolates on the cell's body diagonal, the longest edge."
                           : "Our torus is the ring c = 20, a = 8 (the printed a = 42 intersects itself), so the "
                             "shapes differ. On its exact distance field P_ERR falls with the size of the triangles "
                             "(MT5 and MT6 make 2.5 and 3 times as many as MC), and CCL's corner-mean centres, which "
                             "are not distances, hold CCL back; the body diagonal the paper blames does not show."});
    }
    if (r.has("sombrero") && r.has("sphere")) {
        std::string s;
        int similar = 0;
        for (const std::string& m : kMethods) {
            s += (s.empty() ? "" : "; ") + m + " " + fmt(P("sombrero", m)) + " vs " + fmt(P("sphere", m));
            similar += P("sombrero", m) < 1.5 * P("sphere", m);
        }
        out.push_back({"Fig. 5",
                       "\"The position difference for a sombrero object was slightly smaller and similar to the "
                       "results obtained for a sphere.\"",
                       "P_ERR sombrero vs sphere: " + s + ".", similar == 4,
                       similar == 4 ? "Both are smooth; the error is the linear interpolation's."
                                    : "The sombrero's field is a height field, not a distance: y - h(x, z) changes "
                                      "by more than the distance where the surface is steep (|grad h| up to about 2 "
                                      "near the crown), so linear interpolation along the lattice edges misplaces "
                                      "vertices more than on the sphere's exact distance field. The paper's sphere "
                                      "and sombrero resolution is not stated; ours are both on 64^3."});
    }
    {
        int best_mc = 0;
        std::string list;
        for (const std::string& o : r.objects()) {
            const std::string b = r.argbest(o, kMethods, P, false);
            best_mc += b == "mc";
            list += (list.empty() ? "" : ", ") + o + " " + b;
        }
        out.push_back({"§5", "\"If we look at a position difference, the MC method seems to be generally the best one.\"",
                       "lowest P_ERR per object: " + list + ".", 2 * best_mc > int(r.objects().size()),
                       2 * best_mc > int(r.objects().size())
                           ? "MC's vertices all lie on cell edges, where the samples are exact distances."
                           : "With exact distance fields, P_ERR is set by how far the centroid of a flat triangle "
                             "lies from a curved surface; MT5 and MT6 make smaller triangles than MC (2.4 and 3 "
                             "times as many) whose centroids sit closer to it. CCL, with the most triangles, is held "
                             "back by its centre samples, corner means that are not distances, except on the noised "
                             "sphere, where that mean filters the noise."});
    }
    if (r.has("sphere") && r.has("torus") && r.has("sombrero")) {
        auto mean_rms = [&](const std::string& o) {
            double s = 0;
            for (const std::string& m : kTetMethods) s += RMS(o, m);
            return s / 3.0;
        };
        const bool agrees = mean_rms("sphere") < mean_rms("sombrero") && mean_rms("torus") < mean_rms("sombrero");
        out.push_back({"Fig. 7",
                       "\"For a sphere and a torus the obtained results [RMS to MC] were slightly less than results "
                       "for a sombrero.\"",
                       "mean RMS to MC over mt5, mt6, ccl: sphere " + fmt(mean_rms("sphere")) + ", torus " +
                           fmt(mean_rms("torus")) + ", sombrero " + fmt(mean_rms("sombrero")) + ".",
                       agrees, "The sombrero's steep, non-distance field spreads the methods' vertices the most."});
    }
    for (const char* o : {"cube", "csph"}) {
        if (!r.has(o)) continue;
        const std::string worst = r.argbest(o, kTetMethods, RMS, true);
        out.push_back({"Fig. 7", std::string("\"When the object has edges the CCL method is the worst from the view of "
                                             "RMS distance\" (") + o + ").",
                       std::string(o) + " RMS to MC: " + line_of(o, kTetMethods, RMS) + "; worst: " + worst + ".",
                       worst == "ccl",
                       worst == "ccl"
                           ? "At the edges CCL's averaged centres round the surface off, away from MC's."
                           : "Our cube's faces (x = 10.5 on 64^3) fall exactly on CCL's centre planes: the mean of "
                             "corners at -0.5 and +0.5 is exactly 0, so CCL's centres lie on the faces (and most of "
                             "its triangles there have zero area), which puts CCL's faces exactly where MC's are. "
                             "What remains are the rounded edges and corners, where MT6's vertices on the long body "
                             "diagonal stray farthest from MC's. The paper's cube need not have sat on those planes."});
    }
    if (r.has("noisedsph")) {
        const std::string best = r.argbest("noisedsph", kTetMethods, RMS, false);
        out.push_back({"Fig. 7", "\"For noisedsph object the CCL method gives the best results\" (RMS to MC).",
                       "noisedsph RMS to MC: " + line_of("noisedsph", kTetMethods, RMS) + "; best: " + best + ".",
                       best == "ccl",
                       best == "ccl"
                           ? "The paper's reason holds: the centre sample, the mean of 8 noisy corners, filters the "
                             "noise."
                           : "Our RMS is sqrt(sum x^2 / n) over Metro's samples of the method's mesh. CCL's centre "
                             "means do filter the noise (CCL has the lowest area and P_ERR on noisedsph), but that "
                             "smoother surface lies farther from MC's unfiltered one, and distance to MC is what "
                             "this figure measures. The paper's printed formula sqrt(sum x^2) / n shrinks as n grows "
                             "and so favours CCL, the method with the most points."});
    }
    {
        int worst_mt6 = 0;
        std::string list;
        for (const std::string& o : r.objects()) {
            const std::string w = r.argbest(o, kTetMethods, H, true);
            worst_mt6 += w == "mt6";
            list += (list.empty() ? "" : ", ") + o + " " + w;
        }
        out.push_back({"Fig. 8", "\"From the view of Hausdorff distance the MT6 method gives the worst results for all "
                                 "tested objects.\"",
                       "largest Hausdorff to MC per object: " + list + ".", worst_mt6 == int(r.objects().size()),
                       "MT6 is the only method whose vertices lie on the cell's body diagonal, the longest lattice "
                       "edge (sqrt(3)), where linear interpolation strays farthest from MC's vertices on the cell "
                       "edges. Where it is not the worst, CCL's averaged centres stray farther."});
    }
    if (r.has("noisedsph")) {
        const std::string best = r.argbest("noisedsph", kTetMethods, H, false);
        out.push_back({"Fig. 8", "\"For noisedsph the CCL method is the best choice\" (Hausdorff to MC).",
                       "noisedsph Hausdorff to MC: " + line_of("noisedsph", kTetMethods, H) + "; best: " + best +
                           ".",
                       best == "ccl",
                       best == "ccl"
                           ? "CCL's centre samples, means of 8 noisy corners, smooth the surface, so its worst "
                             "excursion from MC's mesh is the smallest."
                           : "The Hausdorff distance is the single worst sample; on noise it is set by the few cells "
                             "where a method's topology differs from MC's, as much a matter of the seed as of the "
                             "method."});
    }
    for (const char* o : {"cube", "csph"}) {
        if (!r.has(o)) continue;
        const bool grows = A(o, "mc") < A(o, "mt5") && A(o, "mt5") < A(o, "mt6") && A(o, "mt6") < A(o, "ccl");
        out.push_back({"Fig. 9", std::string("\"The more tetrahedra is used the larger area is extracted for all tested "
                                             "objects that have edges\" (") + o + ").",
                       std::string(o) + " area error: " + line_of(o, kMethods, [&](auto& a, auto& b) {
                           return 100.0 * r.area_error(a, b);
                       }, "%+.3f%%") + ".",
                       grows,
                       grows ? "Finer tetrahedra follow the edge more closely, restoring area MC cuts off."
                             : "Every method loses area at the edges (all errors are negative: a sharp edge is "
                               "rounded off). MT5 and MT6 lose less than MC, as in the paper; CCL, with the most "
                               "tetrahedra, rounds the edge most because its centre values are averages, and so "
                               "breaks the order."});
    }
    {
        int best_mc = 0;
        std::string list;
        for (const std::string& o : r.objects()) {
            const std::string b = r.argbest(o, kMethods, AE, false);
            best_mc += b == "mc";
            list += (list.empty() ? "" : ", ") + o + " " + b;
        }
        out.push_back({"Fig. 9", "\"For the area approximation purposes the best choice is MC method.\"",
                       "smallest |area error| per object: " + list + ".", 2 * best_mc > int(r.objects().size()),
                       2 * best_mc > int(r.objects().size())
                           ? "MC's triangles are the fewest and largest, so they add the least spurious area."
                           : "On our objects the tetrahedral methods' extra vertices follow the surface better and "
                             "their area errors are smaller than MC's; on the noised sphere CCL's filtered centres "
                             "add the least spurious area."});
    }
    {
        int mt5_better = 0, below = 0, ccl_above = 0, n = 0;
        std::string list;
        for (const std::string& o : r.objects()) {
            if (o == "noisedsph") continue;  // its reference is the noiseless sphere
            ++n;
            mt5_better += std::abs(VE(o, "mt5")) < std::abs(VE(o, "mt6"));
            below += (VE(o, "mt5") < 0) + (VE(o, "mt6") < 0);
            ccl_above += VE(o, "ccl") > 0;
            list += (list.empty() ? "" : "; ") + o + ": " +
                    line_of(o, kTetMethods, [&](auto& a, auto& b) { return 100.0 * VE(a, b); }, "%+.4f%%");
        }
        out.push_back({"Fig. 10", "\"The MT5 method is in most cases slightly better than MT6 method\" (volume).",
                       "tetrahedral volume error (" + list + "): MT5 closer than MT6 on " + std::to_string(mt5_better) +
                           " of " + std::to_string(n) + " objects.",
                       2 * mt5_better > n,
                       "MT5 and MT6 differ by a few thousandths of a percent; which of the two is closer depends on "
                       "the object (MT6 is the closer on our cube and csph, the objects with flat faces)."});
        out.push_back({"Fig. 10", "\"[...] and both methods are approaching to the original volume from below.\"",
                       "MT5 and MT6 below the reference on " + std::to_string(below) + " of " + std::to_string(2 * n) +
                           " object volumes.",
                       below == 2 * n,
                       "Linear interpolation of a convex distance field puts the vertices, and the chords between "
                       "them, inside the surface, so the volume comes out low."});
        out.push_back({"Fig. 10", "\"The CCL method in the other hand is in most cases approaching mathematically "
                                  "computed volume from above.\"",
                       "CCL above the reference on " + std::to_string(ccl_above) + " of " + std::to_string(n) +
                           " objects.",
                       2 * ccl_above > n,
                       2 * ccl_above > n
                           ? "The centre samples push CCL's surface outward."
                           : "Our CCL volumes are below the reference, like the other methods', and by more: the "
                             "centre value, the mean of the 8 corners of a convex field (negative inside), is at "
                             "least the field at the centre (Jensen's inequality), so the centres read 'more "
                             "outside' and the surface shrinks. The paper's CCL may have weighted its centres "
                             "differently (\"the arithmetic mean or weighted mean\")."});
    }
    const json& sweep = r.raw()["sphere_sweep"];
    if (!sweep.empty()) {
        std::map<std::string, double> mean_abs, above;
        std::map<std::string, int> count, sign_changes;
        std::map<std::string, double> last;
        for (const json& row : sweep) {
            if (row["r"].get<double>() < 5.0) continue;  // the smallest spheres are a few cells across
            const std::string m = row["method"];
            const double e = row.contains("error_tetrahedral") ? row["error_tetrahedral"].get<double>()
                                                               : row["error"].get<double>();
            mean_abs[m] += std::abs(e);
            above[m] += e > 0;
            if (count[m] > 0 && (e > 0) != (last[m] > 0)) ++sign_changes[m];
            last[m] = e;
            ++count[m];
        }
        std::string s;
        for (const std::string& m : kMethods) {
            if (!count[m]) continue;
            mean_abs[m] /= count[m];
            s += (s.empty() ? "" : "; ") + m + ": mean |error| " + pct(mean_abs[m]).substr(1) + ", above zero at " +
                 fmt(100.0 * above[m] / count[m], "%.0f") + "% of radii, " + std::to_string(sign_changes[m]) +
                 " sign changes";
        }
        const bool ccl_best = mean_abs["ccl"] < mean_abs["mt5"] && mean_abs["ccl"] < mean_abs["mt6"] &&
                              mean_abs["ccl"] < mean_abs["mc"];
        out.push_back({"Fig. 11", "\"The CCL method is the best choice for the volume approximation [...] The CCL "
                                  "method error oscillates about zero value.\"",
                       "sphere sweep r >= 5: " + s + ".", ccl_best && sign_changes["ccl"] > 2,
                       "All four errors oscillate with r as the sphere's surface slides through the lattice (Fig. "
                       "11, right: the error times r^2) and fall like 1/r^2. Ours stay below zero for every method: on the exact distance field of a "
                       "sphere (convex), chords lie inside, and CCL's mean-of-corners centres push its surface "
                       "further in, so CCL is the furthest from zero. The paper's sign for CCL would need centre "
                       "values below the corner mean."});
        out.push_back({"Fig. 11", "\"MT5 gives slightly better results than MT6 method.\"",
                       "mt5 mean |error| " + pct(mean_abs["mt5"]).substr(1) + ", mt6 " + pct(mean_abs["mt6"]).substr(1) +
                           " (r >= 5).",
                       mean_abs["mt5"] < mean_abs["mt6"],
                       mean_abs["mt5"] < mean_abs["mt6"]
                           ? "MT5's central tetrahedron is larger but its split alternates, which averages out."
                           : "On the sphere the two are the same to three significant digits and which one is ahead "
                             "changes with r: a tie, not a ranking."});
        out.push_back({"Fig. 11", "\"The progress of error is similar. Both methods are approaching the zero error "
                                  "from below.\"",
                       "above zero: mt5 at " + fmt(100.0 * above["mt5"] / std::max(1, count["mt5"]), "%.0f") +
                           "%, mt6 at " + fmt(100.0 * above["mt6"] / std::max(1, count["mt6"]), "%.0f") +
                           "% of the radii; the errors fall like 1/r^2 (right panel of Fig. 11).",
                       above["mt5"] == 0 && above["mt6"] == 0,
                       "Chords of a convex surface lie inside it: the interpolated sphere is always a little small, "
                       "by an amount that falls like (cell / r)^2."});
    }
    {
        int ordered = 0;
        std::string list;
        for (const std::string& o : r.objects()) {
            ordered += T(o, "mc") < T(o, "mt5") && T(o, "mt5") < T(o, "mt6") && T(o, "mt6") < T(o, "ccl");
            list += (list.empty() ? "" : "; ") + o + ": " + line_of(o, kMethods, T, "%.0f") + " (" +
                    line_of(o, kMethods, T_clean, "%.0f") + " without zero-area ones)";
        }
        out.push_back({"Fig. 12", "\"A number of generated triangles is mainly dependent on the type of the cell "
                                  "division\" (MC < MT5 < MT6 < CCL).",
                       "triangles as extracted (" + list + ").", ordered == int(r.objects().size()),
                       "Up to 5 per cell for MC, 2 per tetrahedron for 5, 6 and on average 12 tetrahedra per cell. "
                       "Without the zero-area triangles of samples equal to the iso, CCL falls below MT6 on our cube "
                       "and csph, whose faces lie on CCL's centre planes."});
    }
    {
        std::string list;
        double widest = 0, widest_other = 0;
        for (const std::string& o : r.objects()) {
            if (o == "noisedsph") continue;
            double lo = 1e300, hi = -1e300;
            for (const std::string& m : kMethods) lo = std::min(lo, VE(o, m)), hi = std::max(hi, VE(o, m));
            list += (list.empty() ? "" : ", ") + o + " " + fmt(100.0 * (hi - lo), "%.3f") + " points";
            if (o == "csph") widest = hi - lo;
            else widest_other = std::max(widest_other, hi - lo);
        }
        out.push_back({"§5", "\"A volume of objects is approximated with the similar difference no matter of method "
                             "used except for csph object.\"",
                       "spread of the volume errors over the four methods: " + list + ".",
                       widest > widest_other,
                       "csph's rims, thin wedges between the faces and the sphere, are where the methods part most."});
    }
    return out;
}

std::string topic_of(const std::string& figure) {
    if (figure == "Fig. 5") return "position error";
    if (figure == "Fig. 7") return "RMS distance";
    if (figure == "Fig. 8") return "Hausdorff distance";
    if (figure == "Fig. 9") return "area";
    if (figure == "Fig. 10") return "volume";
    if (figure == "Fig. 11") return "sphere volume error";
    if (figure == "Fig. 12") return "triangle counts";
    return "conclusions";
}

}  // namespace

namespace {

// mc33 beside mc, object by object: what its topology costs (triangles,
// time) and what it changes (area, volume, position error, distance to mc's
// surface). Where no cell of a field is ambiguous the two are one mesh.
std::string mc33_section(const Results& r) {
    std::ostringstream md;
    md << "## mc33: what its topology costs and buys\n\n"
       << "`mc33` (docs/mc33.md) gives each cell the topology of the trilinear interpolant where a face or the "
          "interior is ambiguous, and `mc`'s triangles everywhere else.\n\n"
       << "| object | triangles mc33 / mc | area error mc → mc33 | volume error mc → mc33 | P_ERR mc → mc33 | "
          "Hausdorff mc33 to mc | seconds mc → mc33 |\n|---|---|---|---|---|---|---|\n";
    std::vector<std::string> same, differ;
    for (const std::string& o : r.objects()) {
        const json &a = r.row(o, "mc"), &b = r.row(o, "mc33");
        const double hausdorff = b["vs_mc"].is_null() ? 0.0 : b["vs_mc"]["hausdorff"].get<double>();
        // (Metro's distance between one mesh and itself is rounding, ~1e-13.)
        (a["triangles"] == b["triangles"] && hausdorff < 1e-9 ? same : differ).push_back(o);
        md << "| " << o << " | " << b["triangles"] << " / " << a["triangles"] << " | " << pct(a["area_error"]) << " → "
           << pct(b["area_error"]) << " | " << pct(r.volume_error(o, "mc")) << " → " << pct(r.volume_error(o, "mc33"))
           << " | " << fmt(a["p_err"]) << " → " << fmt(b["p_err"]) << " | " << fmt(hausdorff) << " | "
           << fmt(a["seconds"], "%.3g") << " → " << fmt(b["seconds"], "%.3g") << " |\n";
    }
    auto names = [](const std::vector<std::string>& v) {
        std::string s;
        for (const std::string& o : v) s += (s.empty() ? "" : ", ") + o;
        return s.empty() ? std::string("none") : s;
    };
    md << "\n- The same mesh as mc (no ambiguous cell): " << names(same)
       << ". On a smooth distance field no face or interior is ambiguous, so mc33 buys nothing there and costs "
          "only its test of each cell's case.\n"
       << "- Another mesh: " << names(differ) << ".";
    for (const std::string& o : differ) {
        const json &a = r.row(o, "mc"), &b = r.row(o, "mc33");
        md << " " << o << ": " << fmt(100.0 * (b["triangles"].get<double>() / a["triangles"].get<double>() - 1.0), "%+.2f")
           << " % triangles, |area error| " << pct(std::abs(a["area_error"].get<double>())) << " → "
           << pct(std::abs(b["area_error"].get<double>())) << ", |volume error| " << pct(std::abs(r.volume_error(o, "mc")))
           << " → " << pct(std::abs(r.volume_error(o, "mc33"))) << ", P_ERR " << fmt(a["p_err"]) << " → "
           << fmt(b["p_err"]) << ".";
    }
    md << (differ.empty() ? "\n\n"
                          : " There the ambiguous cells (noise, or saddles of the field) are cut as the trilinear "
                            "interpolant joins them: a joined face or a tunnel where mc keeps separate sheets, so "
                            "the surface has the interpolant's topology (components and genus).\n\n");
    return md.str();
}

}  // namespace

std::string write_report(const json& results) {
    const Results r(results);
    std::ostringstream md;
    md << "# The comparison study: Patera & Skala's findings beside ours\n\n"
       << "Grid " << results["grid"] << "^3, unit spacing, device " << results["device"].get<std::string>()
       << "; Hausdorff and RMS by Metro's sampling (vertices, edges, similar-triangles face samples; "
       << (results["metro"].contains("samples") ? results["metro"]["samples"].get<std::string>()
                                                : "density " + fmt(results["metro"]["samples_per_area"].get<double>()))
       << ") and exact point-to-triangle distances. The study took " << fmt(results["seconds"].get<double>(), "%.0f")
       << " s. Numbers: results.csv, sphere_sweep.csv, results.json; figures: fig*.png.\n\n"
       << "Conventions: every volume is that of the region below the iso-value (volume_below_iso), which is the "
          "object for the paper's fields (negative inside); volume_above_iso is the grid box minus it. The volume "
          "error uses the paper's tetrahedral volume for mt5, mt6 and ccl and the volume the mesh bounds (closed "
          "against the grid box) for mc; the two agree to 1e-9 wherever both exist (column volumes_differ_by). P_ERR is over the triangles of non-zero area. RMS is sqrt(sum x^2 / n) from the "
          "method's mesh to MC's (the paper's direction); Hausdorff is the symmetrical one. noisedsph is measured "
          "against the noiseless sphere.\n\n";

    md << "## Findings\n\n";
    int agree = 0;
    const auto list = findings(r);
    for (const Finding& f : list) {
        agree += f.agrees;
        md << "### " << f.figure << " (" << topic_of(f.figure) << ") — " << (f.agrees ? "agrees" : "differs") << "\n\n"
           << "- Paper: " << f.paper << "\n- Ours: " << f.ours << "\n- " << (f.agrees ? "Why: " : "Why it differs: ")
           << f.why << "\n\n";
    }
    md << "Of " << list.size() << " findings, " << agree << " agree and " << list.size() - agree << " differ.\n\n";

    if (std::find(kMethods.begin(), kMethods.end(), "mc33") != kMethods.end()) md << mc33_section(r);

    md << "## All objects and methods\n\n"
       << "| object | method | triangles (non-degenerate) | area error | volume error | P_ERR | Hausdorff to MC | RMS "
          "to MC | Hausdorff to object | RMS to object |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const std::string& o : r.objects())
        for (const std::string& m : kMethods) {
            const json& row = r.row(o, m);
            md << "| " << o << " | " << m << " | " << row["triangles"] << " (" << row["triangles_nondegenerate"] << ") | "
               << pct(row["area_error"]) << " | " << pct(r.volume_error(o, m)) << " | " << fmt(row["p_err"]) << " | "
               << (row["vs_mc"].is_null() ? "—" : fmt(row["vs_mc"]["hausdorff"])) << " | "
               << (row["vs_mc"].is_null() ? "—" : fmt(row["vs_mc"]["forward"]["rms"])) << " | "
               << fmt(row["vs_object"]["max"]) << " | " << fmt(row["vs_object"]["rms"]) << " |\n";
        }
    md << "\nReference values: ";
    for (const std::string& o : r.objects()) {
        const json& row = r.row(o, "mc");
        md << o << " area " << fmt(row["area_reference"], "%.6g") << ", volume " << fmt(row["volume_reference"], "%.6g")
           << " (" << row["reference_how"].get<std::string>()
           << (row["reference_tolerance"].get<double>() > 0 ? ", relative tolerance " + fmt(row["reference_tolerance"]) : "")
           << "); ";
    }
    md << "\n\n## Real scan\n\n";
    const json& scan = results["scan"];
    if (scan.contains("skipped")) {
        md << "Skipped: " << scan["skipped"].get<std::string>() << ".\n";
    } else {
        md << "`" << scan["file"].get<std::string>() << "` at iso " << scan["iso"] << ", " << scan["dims"][0] << "x"
           << scan["dims"][1] << "x" << scan["dims"][2] << " samples. Only what needs no mathematical object: the "
           << "paper's own use of Hausdorff and RMS distance (§3.1, §3.2).\n\n"
           << "| method | triangles (non-degenerate) | area | volume below iso | volume above iso | Hausdorff to MC "
              "| RMS to MC | mean to MC |\n"
           << "|---|---|---|---|---|---|---|---|\n";
        for (const json& row : scan["rows"])
            md << "| " << row["method"].get<std::string>() << " | " << row["triangles"] << " ("
               << row["triangles_nondegenerate"] << ") | " << fmt(row["area"], "%.6g") << " | "
               << (row.contains("volume_below_iso") ? fmt(row["volume_below_iso"], "%.6g") : "—") << " | "
               << (row.contains("volume_above_iso") ? fmt(row["volume_above_iso"], "%.6g") : "—") << " | "
               << (row["vs_mc"].is_null() ? "—" : fmt(row["vs_mc"]["hausdorff"])) << " | "
               << (row["vs_mc"].is_null() ? "—" : fmt(row["vs_mc"]["forward"]["rms"])) << " | "
               << (row["vs_mc"].is_null() ? "—" : fmt(row["vs_mc"]["forward"]["mean"])) << " |\n";
        md << "\nAs the paper warns (§5), for real data we do not know the exact surface, so a larger or smaller "
              "distance to MC's mesh says how the methods differ, not which is right.\n";
    }
    md << "\n## Where we differ from the paper's set-up\n\n"
       << "- Torus: c = 20, a = 8 (the printed a = 42 with c = 20 is a self-intersecting spindle torus far larger "
          "than the grid).\n"
       << "- RMS is sqrt(sum x^2 / n); the paper prints sqrt(sum x^2) / n, which is not an RMS and shrinks with n.\n"
       << "- MC's volume is measured too (divergence theorem on its closed mesh); the paper leaves MC out of Fig. 10.\n"
       << "- The noise of noisedsph is uniform in [-10 %, +10 %] of r per sample, seed 1; the paper does not say "
          "which distribution it used.\n"
       << "- The paper does not state its grid size; ours is " << results["grid"] << "^3 with the objects centred.\n";
    return md.str();
}

}  // namespace vkiso::study
