#include "triangle_distance.hpp"

#include <glm/geometric.hpp>

#include <algorithm>

namespace vkiso::geometry {

namespace {

glm::dvec3 closest_point_on_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
    const glm::dvec3 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    if (len2 <= 0.0) return a;
    return a + std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) * ab;
}

double squared(const glm::dvec3& v) { return glm::dot(v, v); }

// The nearest point of the triangle's three edges.
glm::dvec3 closest_point_on_edges(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 q[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                             closest_point_on_segment(p, c, a)};
    const double d[3] = {squared(p - q[0]), squared(p - q[1]), squared(p - q[2])};
    return q[d[1] < d[0] ? (d[2] < d[1] ? 2 : 1) : (d[2] < d[0] ? 2 : 0)];
}

// Ericson's Voronoi-region walk: fast, but its region tests are differences
// of products of dot products, which cancel to noise on a thin triangle (their
// relative error grows as 1 / sin^2 of the smallest angle), and its edge
// formulas divide 0 / 0 when two corners are equal.
glm::dvec3 ericson(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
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
    const double v = vb / sum, w = vc / sum;  // inside the face
    return a + v * ab + w * ac;
}

}  // namespace

// Three ways by how thin the triangle is. |ab x ac| = |e1| |e2| sin(angle) for
// any two edges, so |n|^2 / (the largest product of two squared edge lengths)
// is sin^2 of the smallest angle.
glm::dvec3 closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                     const glm::dvec3& c) {
    const glm::dvec3 ab = b - a, ac = c - a, bc = c - b;
    const glm::dvec3 n = glm::cross(ab, ac);
    const double n2 = squared(n), lab = squared(ab), lac = squared(ac), lbc = squared(bc);
    const double widest = std::max({lab * lac, lab * lbc, lac * lbc});
    if (n2 > 1e-8 * widest) return ericson(p, a, b, c);  // sin > 1e-4: errors ~1e-8 of the size
    // A thin triangle: the plane's normal has relative error ~1e-16 / sin, so
    // the projection onto the plane is as good as the triangle is wide, down
    // to sin = 1e-8. Thinner (and for two equal corners or collinear ones,
    // where n is 0) it is its edges: it lies within 1e-8 of its size from its
    // longest edge, below the resolution of float positions.
    if (n2 > 1e-16 * widest) {
        const glm::dvec3 q = p - glm::dot(p - a, n) / n2 * n;
        if (glm::dot(glm::cross(ab, q - a), n) >= 0.0 && glm::dot(glm::cross(bc, q - b), n) >= 0.0 &&
            glm::dot(glm::cross(a - c, q - c), n) >= 0.0)
            return q;
    }
    return closest_point_on_edges(p, a, b, c);
}

double squared_distance_to_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                    const glm::dvec3& c) {
    return squared(p - closest_point_on_triangle(p, a, b, c));
}

}  // namespace vkiso::geometry
