#include "measure.hpp"

#include <glm/geometric.hpp>

namespace vkiso::measure {

double enclosed_volume(const Mesh& mesh) {
    double six_v = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
            c(mesh.positions[mesh.indices[3 * t + 2]]);
        six_v += glm::dot(a, glm::cross(b, c));
    }
    return six_v / 6.0;
}

}  // namespace vkiso::measure
