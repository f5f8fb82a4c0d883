// Test hooks of gpu::Extractor, kept out of the public header: caps that
// make a small volume take the paths a large volume or a smaller device
// takes (slabs, bindings split, the mesh read back in parts).
#pragma once

#include <vkiso/gpu.hpp>

#include <cstddef>

namespace vkiso::gpu::testing {

// Caps the points of one slab's extended planes, as a smaller device would;
// 0 restores the device's own limit.
void set_max_slab_points(Extractor& extractor, std::size_t points);
// Caps the bytes one storage binding may cover, as a device with a smaller
// maxStorageBufferRange would; 0 restores the device's own limit.
void set_binding_limit(Extractor& extractor, std::size_t bytes);
// Caps the mesh bytes one part of GENERATE writes and brings back (at least
// one z-plane's); 0 restores the default of 4 MiB.
void set_mesh_part_bytes(Extractor& extractor, std::size_t bytes);
// Caps the bytes of one piece of an upload through staging buffers (where
// working memory is not mapped), so a small volume takes many pieces in
// turn; 0 restores the default of 16 MiB.
void set_upload_piece_bytes(Extractor& extractor, std::size_t bytes);

}  // namespace vkiso::gpu::testing
