// Triangle and vertex counts (the paper's Fig. 12), both as extracted and
// with the zero-area triangles of samples equal to the iso removed (SPEC §1).
#include "measure.hpp"

namespace vkiso::measure {

Counts counts(const Mesh& mesh) {
    const Mesh clean = drop_degenerate(mesh);
    return {mesh.triangle_count(), mesh.vertex_count(), clean.triangle_count(), clean.vertex_count()};
}

}  // namespace vkiso::measure
