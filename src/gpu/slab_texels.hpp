// A slab's texel views (bindings.glsl): its samples, one texel a sample and
// one a 16-byte block of them (for RANGES), and the ranges and neighbourhoods
// of its segments (for NEIGHBOURHOOD and SELECT). All or none: where the
// passes do not read texels (a GPU by default, or more samples than
// maxTexelBufferElements) they read the storage buffers instead.
#pragma once

#include "vulkan.hpp"

namespace vkiso::gpu {

struct SlabTexels {
    BufferView samples, blocks, ranges, neighbourhood;
    explicit operator bool() const { return bool(samples); }
};

// The per-point buffers' texel views (config.h), made with the slab's.
struct PointTexels {
    BufferView point_words, batch_prefix, list, segment_rank, surface;
};

}  // namespace vkiso::gpu
