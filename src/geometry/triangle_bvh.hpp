// A bounding-volume hierarchy over a mesh's triangles, for the one question
// Metro asks of the other surface: how far is this point from it (the
// paper's d(p, S') = min ||p - p'||, §3.1). Metro uses a uniform grid; a BVH
// answers the same exact minimum and does not degrade on thin shells.
// Decimation asks it too, to hold the result within a distance of its input.
#pragma once

#include <vkiso/vkiso.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace vkiso::geometry {

class TriangleBvh {
public:
    // Builds the hierarchy (median splits on the longest axis, at most 4
    // triangles a leaf). Throws vkiso::Error for a mesh with no triangles.
    explicit TriangleBvh(const Mesh& mesh);

    struct Hit {
        double squared_distance;
        std::uint32_t triangle;  // index into the mesh's triangles
    };

    // The triangle nearest p and its exact squared distance. `hint`, a
    // triangle likely to be near (the previous query's answer, for samples
    // that come in order), only speeds the search up; the answer is exact
    // whatever it is.
    Hit nearest(const glm::dvec3& p, std::uint32_t hint = 0) const;

    // Whether some triangle lies within `radius` of p: the first one found,
    // trying `hint` first and updating it to the triangle found. Cheaper than
    // nearest() where only a bound is asked, since the search stops there.
    bool any_within(const glm::dvec3& p, double radius, std::uint32_t& hint) const;

    std::size_t triangle_count() const { return tri_.size(); }

private:
    struct Node {
        float lo[3], hi[3];
        std::uint32_t first;  // leaf: first triangle; interior: index of the left child (right = left + 1)
        std::uint32_t count;  // leaf: triangles (> 0); interior: 0
    };
    struct Triangle {
        glm::vec3 a, b, c;
        std::uint32_t id;  // index in the mesh
    };

    double triangle_distance2(std::uint32_t slot, const glm::dvec3& p) const;

    std::vector<Node> nodes_;
    std::vector<Triangle> tri_;          // in leaf order
    std::vector<std::uint32_t> slot_of_;  // mesh triangle -> position in tri_
};

}  // namespace vkiso::geometry
