#include "triangle_distance.hpp"

#include <glm/geometric.hpp>

#include <algorithm>

namespace vkiso::measure {

namespace {

glm::dvec3 closest_point_on_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
    const glm::dvec3 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    if (len2 <= 0.0) return a;
    return a + std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) * ab;
}

double squared(const glm::dvec3& v) { return glm::dot(v, v); }

}  // namespace

glm::dvec3 closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                     const glm::dvec3& c) {
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;  // vertex region a
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return b;  // vertex region b
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + d1 / (d1 - d3) * ab;  // edge ab
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return c;  // vertex region c
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + d2 / (d2 - d6) * ac;  // edge ac
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    const double sum = va + vb + vc;
    if (!(sum > 0.0)) {
        // A triangle of zero area is its three edges: the nearest of them.
        const glm::dvec3 q[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                                 closest_point_on_segment(p, c, a)};
        const double d[3] = {squared(p - q[0]), squared(p - q[1]), squared(p - q[2])};
        return q[d[1] < d[0] ? (d[2] < d[1] ? 2 : 1) : (d[2] < d[0] ? 2 : 0)];
    }
    const double v = vb / sum, w = vc / sum;  // inside the face
    return a + v * ab + w * ac;
}

double squared_distance_to_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                    const glm::dvec3& c) {
    return squared(p - closest_point_on_triangle(p, a, b, c));
}

}  // namespace vkiso::measure
