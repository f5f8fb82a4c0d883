// The paper's triangles position difference (§4.2): "Firstly, a triangle
// center of gravity is computed. [...] we can compute the distance of the
// center of gravity of the triangle from the appropriate object":
//     P_ERR = sum_{i=1..n} |objDist(O, T_i)| / n.
#include "measure.hpp"

#include <cmath>

namespace vkiso::measure {

double position_error(const Mesh& mesh, const DistanceFn& distance) {
    const std::size_t n = mesh.triangle_count();
    if (n == 0) return 0.0;
    double sum = 0.0;
    for (std::size_t t = 0; t < n; ++t) {
        const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
            c(mesh.positions[mesh.indices[3 * t + 2]]);
        sum += std::abs(distance((a + b + c) / 3.0));
    }
    return sum / double(n);
}

}  // namespace vkiso::measure
