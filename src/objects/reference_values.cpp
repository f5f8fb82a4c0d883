// The objects' own area and volume, against which the paper sets the
// meshes' ("The results in Fig. 9 and Fig. 10 are relative due to
// mathematical results", §4.2; "V is mathematically computed volume", §4.3).
#include "objects.hpp"
#include "sombrero.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

namespace vkiso::objects {

namespace {

constexpr double pi = std::numbers::pi;

std::string grid_text(std::array<std::size_t, 3> d) {
    return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

// Half the grid box: the object is centred in it.
glm::dvec3 half_extent(std::array<std::size_t, 3> dims) { return grid_centre(dims); }

void require_inside(bool fits, const Object& o, std::array<std::size_t, 3> dims) {
    if (!fits)
        throw Error("object '" + o.id + "' does not fit inside the " + grid_text(dims) +
                    " grid, so its closed forms are not what a mesh of it measures");
}

// 8-point Gauss-Legendre on [-1, 1].
constexpr std::array<double, 4> kNodes = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                          0.9602898564975363};
constexpr std::array<double, 4> kWeights = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                            0.1012285362903763};

// The sombrero's surface and the volume under it, inside the box [-e, e]:
// composite Gauss-Legendre over [0, e.x] x [0, e.z] with square-ish panels of
// width at most `panel`, times 4 by the field's symmetry in x and z.
std::array<double, 2> sombrero_integrals(const SombreroHeight& s, const glm::dvec3& e, double panel) {
    auto nodes_on = [&](double length) {
        const int n = std::max(1, int(std::ceil(length / panel)));
        const double w = length / n;
        std::vector<std::array<double, 2>> out;  // (position, weight)
        for (int p = 0; p < n; ++p)
            for (int k = 0; k < 8; ++k) {
                const double t = k < 4 ? -kNodes[3 - k] : kNodes[k - 4];
                const double wt = k < 4 ? kWeights[3 - k] : kWeights[k - 4];
                out.push_back({(p + 0.5 + 0.5 * t) * w, 0.5 * w * wt});
            }
        return out;
    };
    const auto xs = nodes_on(e.x), zs = nodes_on(e.z);
    double area = 0.0, volume = 0.0;
    for (const auto& [z, wz] : zs) {
        double row_area = 0.0, row_volume = 0.0;
        for (const auto& [x, wx] : xs) {
            const SombreroHeight::Jet j = s.jet(x, z);
            row_volume += wx * (std::clamp(j.h, -e.y, e.y) + e.y);
            if (j.h > -e.y && j.h < e.y) row_area += wx * std::sqrt(1.0 + j.hx * j.hx + j.hz * j.hz);
        }
        area += wz * row_area;
        volume += wz * row_volume;
    }
    return {4.0 * area, 4.0 * volume};
}

}  // namespace

ReferenceValues reference_values(const Object& o, std::array<std::size_t, 3> dims) {
    const glm::dvec3 e = half_extent(dims);
    const double emin = std::min(e.x, std::min(e.y, e.z));
    const std::string& id = o.id;
    if (id == "sphere" || id == "noisedsph") {
        const double r = o.param("r");
        require_inside(r < emin, o, dims);
        return {4.0 * pi * r * r, 4.0 / 3.0 * pi * r * r * r, 0.0, "closed form (noiseless sphere)"};
    }
    if (id == "cube" || id == "csph") {
        const glm::dvec3 h = 0.5 * glm::dvec3(o.param("a"), o.param("b"), o.param("c"));
        require_inside(h.x < e.x && h.y < e.y && h.z < e.z, o, dims);
        const double box_area = 8.0 * (h.x * h.y + h.y * h.z + h.z * h.x), box_volume = 8.0 * h.x * h.y * h.z;
        if (id == "cube") return {box_area, box_volume, 0.0, "closed form"};
        // csph: the box keeps what lies outside the sphere. Where the sphere
        // reaches past a face by t = r - h, that face loses a disc of radius
        // sqrt(r^2 - h^2) and the sphere loses a cap of height t (area
        // 2 pi r t, volume pi t^2 (3r - t) / 3), on both sides of the axis.
        (void)surface_distance(o, glm::dvec3(0.0));  // throws where the sphere reaches the box edges
        const double r = o.param("r");
        double area = box_area + 4.0 * pi * r * r, ball = 4.0 / 3.0 * pi * r * r * r;
        for (int a = 0; a < 3; ++a) {
            const double t = r - h[a];
            if (t <= 0.0) continue;
            area -= 2.0 * (pi * (r * r - h[a] * h[a]) + 2.0 * pi * r * t);
            ball -= 2.0 * (pi * t * t * (3.0 * r - t) / 3.0);
        }
        return {area, box_volume - ball, 0.0, "closed form (box minus sphere, six caps removed)"};
    }
    if (id == "torus") {
        const double c = o.param("c"), a = o.param("a");
        if (a >= c) throw Error("torus: a >= c intersects itself; the closed forms are for a ring torus (a < c)");
        require_inside(c + a < std::min(e.x, e.y) && a < e.z, o, dims);
        return {4.0 * pi * pi * c * a, 2.0 * pi * pi * c * a * a, 0.0, "closed form (Pappus)"};
    }
    if (id == "sombrero") {
        const SombreroHeight s(o);
        const auto fine = sombrero_integrals(s, e, 0.125), coarse = sombrero_integrals(s, e, 0.25);
        const double tol = std::max({std::abs(fine[0] - coarse[0]) / fine[0], std::abs(fine[1] - coarse[1]) / fine[1],
                                     1e-15});
        return {fine[0], fine[1], tol,
                "8-point Gauss-Legendre on panels of 1/8 cell inside the grid box; tolerance = change from 1/4-cell panels"};
    }
    throw Error("unknown object '" + id + "'");
}

}  // namespace vkiso::objects
