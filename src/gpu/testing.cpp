// The test hooks of gpu/testing.hpp: forwarded to the Engine, which the
// public Extractor keeps private but for this friend.
#include "testing.hpp"

#include "extractor.hpp"

namespace vkiso::gpu {

struct EngineOf {
    static Engine& get(Extractor& extractor) { return *extractor.engine_; }
};

namespace testing {

void set_max_slab_points(Extractor& extractor, std::size_t points) { EngineOf::get(extractor).set_max_slab_points(points); }
void set_binding_limit(Extractor& extractor, std::size_t bytes) { EngineOf::get(extractor).set_binding_limit(bytes); }
void set_mesh_part_bytes(Extractor& extractor, std::size_t bytes) { EngineOf::get(extractor).set_mesh_part_bytes(bytes); }
void set_upload_piece_bytes(Extractor& extractor, std::size_t bytes) { EngineOf::get(extractor).set_upload_piece_bytes(bytes); }

}  // namespace testing
}  // namespace vkiso::gpu
