// objDist: "the distance of point X from an object O surface" (the paper's
// §4.2), exact for every object, numerical for the sombrero.
#include "objects.hpp"
#include "sombrero.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace vkiso::objects {

namespace {

double box_surface_distance(const glm::dvec3& p, const glm::dvec3& h) {
    const glm::dvec3 q = glm::abs(p) - h;
    const double outside = glm::length(glm::max(q, glm::dvec3(0.0)));
    return outside > 0.0 ? outside : -std::max(q.x, std::max(q.y, q.z));
}

// csph = box minus ball: its surface is the box faces outside the ball (each
// face a square minus the disc the sphere cuts from it) and the sphere inside
// the box (the sphere minus the caps beyond the faces).
double csph_distance(const Object& o, const glm::dvec3& p) {
    const glm::dvec3 h = 0.5 * glm::dvec3(o.param("a"), o.param("b"), o.param("c"));
    const double r = o.param("r");
    double rim[3];  // the radius of the disc cut from the faces of each axis; 0: none
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        if (r * r >= h[a] * h[a] + h[u] * h[u] || r * r >= h[u] * h[u] + h[v] * h[v])
            throw Error("csph: the sphere (r=" + std::to_string(r) + ") reaches the box's edges; objDist and "
                        "the closed forms here need it to cut only the faces");
        rim[a] = r > h[a] ? std::sqrt(r * r - h[a] * h[a]) : 0.0;
    }
    // The sphere inside the box. Along the sphere the distance to p grows with
    // the angle from p's direction, so where that direction leaves the box
    // through a cap, the nearest point is on that cap's rim.
    double best;
    const double len = glm::length(p);
    if (len == 0.0) {
        best = r;
    } else {
        const glm::dvec3 q = (r / len) * p;
        int cap = -1;
        for (int a = 0; a < 3; ++a)
            if (std::abs(q[a]) > h[a]) cap = a;
        if (cap < 0) {
            best = std::abs(len - r);
        } else {
            const int u = (cap + 1) % 3, v = (cap + 2) % 3;
            const double radial = std::hypot(p[u], p[v]) - rim[cap];
            best = std::hypot(radial, std::abs(p[cap]) - h[cap]);
        }
    }
    // The six faces, each a square minus its disc.
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const double in_plane_r = std::hypot(p[u], p[v]);
        double d2;  // in-plane distance
        if (rim[a] > 0.0 && in_plane_r < rim[a]) {
            d2 = rim[a] - in_plane_r;  // inside the disc: out to its circle, which lies in the square
        } else {
            const double du = std::max(std::abs(p[u]) - h[u], 0.0), dv = std::max(std::abs(p[v]) - h[v], 0.0);
            d2 = std::hypot(du, dv);
        }
        for (double side : {-1.0, 1.0}) best = std::min(best, std::hypot(d2, p[a] - side * h[a]));
    }
    return best;
}

// The closest point on the height field y = h(x, z). h depends on
// rho = sqrt(x^2 + z^2) alone, so the sombrero is a surface of revolution
// about the y axis and its point nearest p lies on the meridian through p,
// on p's side: minimise g(rho) = (rho - rho_p)^2 + (h(rho) - y_p)^2 over
// rho >= 0. The minimum is no farther than the point straight below or above
// p, so rho lies within d0 = |y_p - h(rho_p)| of rho_p. That interval is
// sampled at a tenth of the local ripple's wavelength (pi / (b rho)) or 1/50
// cell, whichever is finer, and every sampled dip is polished by safeguarded
// Newton steps on g' = 0 inside its bracket. The accuracy this gives,
// kSombreroDistanceAccuracy, is what objects_reference_test checks against a
// two-dimensional brute-force search.
double sombrero_distance(const Object& o, const glm::dvec3& p) {
    const SombreroHeight s(o);
    const double rho_p = std::hypot(p.x, p.z), y = p.y;
    auto g = [&](double rho) {
        const double dy = s.radial(rho).h - y;
        return (rho - rho_p) * (rho - rho_p) + dy * dy;
    };
    auto dg = [&](double rho, double& second) {
        const SombreroHeight::Radial r = s.radial(rho);
        second = 2.0 + 2.0 * r.dh * r.dh + 2.0 * (r.h - y) * r.ddh;
        return 2.0 * (rho - rho_p) + 2.0 * (r.h - y) * r.dh;
    };
    const double d0 = std::abs(y - s.radial(rho_p).h);
    if (d0 == 0.0) return 0.0;
    const double lo = std::max(0.0, rho_p - d0), hi = rho_p + d0;
    const double ripple = std::abs(s.b) > 0.0 ? std::numbers::pi / (std::abs(s.b) * hi + 1e-300) : INFINITY;
    const double step = std::min(0.02, 0.1 * ripple);
    const int n = std::max(16, int(std::ceil((hi - lo) / step)));
    std::vector<double> rho(n + 1), value(n + 1);
    for (int i = 0; i <= n; ++i) {
        rho[i] = lo + (hi - lo) * i / n;
        value[i] = g(rho[i]);
    }
    double best = value[0];
    for (int i = 0; i <= n; ++i) {
        best = std::min(best, value[i]);
        if ((i > 0 && value[i] > value[i - 1]) || (i < n && value[i] > value[i + 1])) continue;
        // A dip at sample i: Newton on g' within [rho[i-1], rho[i+1]],
        // bisecting wherever a step would leave the bracket.
        double a = rho[std::max(0, i - 1)], b = rho[std::min(n, i + 1)], x = rho[i], unused;
        double ga = dg(a, unused), gb = dg(b, unused);
        if (!(ga < 0.0 && gb > 0.0)) continue;  // the minimum is at a bracket end, already sampled
        for (int it = 0; it < 100; ++it) {
            double second;
            const double d = dg(x, second);
            if (d < 0.0) a = x, ga = d;
            else b = x, gb = d;
            double next = second > 0.0 ? x - d / second : 0.5 * (a + b);
            if (!(next > a && next < b)) next = 0.5 * (a + b);
            if (std::abs(next - x) < 1e-15 * (1.0 + x) || b - a < 1e-15 * (1.0 + x)) {
                x = next;
                break;
            }
            x = next;
        }
        best = std::min(best, g(x));
    }
    return std::sqrt(best);
}

}  // namespace

glm::dvec3 grid_centre(std::array<std::size_t, 3> dims) {
    return {0.5 * double(dims[0] - 1), 0.5 * double(dims[1] - 1), 0.5 * double(dims[2] - 1)};
}

double surface_distance(const Object& object, const glm::dvec3& p) {
    const std::string& id = object.id;
    if (id == "sphere" || id == "noisedsph") return std::abs(glm::length(p) - object.param("r"));
    if (id == "cube") return box_surface_distance(p, 0.5 * glm::dvec3(object.param("a"), object.param("b"), object.param("c")));
    if (id == "csph") return csph_distance(object, p);
    if (id == "torus") {
        const double c = object.param("c"), a = object.param("a");
        if (a >= c)
            throw Error("torus: a=" + std::to_string(a) + " >= c=" + std::to_string(c) +
                        " intersects itself; objDist is defined here for a ring torus (a < c)");
        return std::abs(std::hypot(c - std::hypot(p.x, p.y), p.z) - a);
    }
    if (id == "sombrero") return sombrero_distance(object, p);
    throw Error("unknown object '" + id + "'");
}

}  // namespace vkiso::objects
