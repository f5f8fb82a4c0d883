// What a ResidentVolume (vkiso/gpu.hpp) holds on the device: its samples in
// chunks of z-planes, each in one buffer no larger than a storage binding,
// with their min/max structure. Chunks overlap by the three sample planes a
// slab reads beyond the planes it owns (slab_plan.hpp), so every slab of an
// extraction reads from one chunk.
#pragma once

#include "vulkan.hpp"
#include "slab_texels.hpp"

#include <config.h>

#include <cstdint>
#include <vector>

namespace vkiso::gpu {

struct ResidentData {
    struct Chunk {
        std::uint64_t own_begin = 0, own_end = 0;        // the planes its slabs own
        std::uint64_t sample_begin = 0, sample_end = 0;  // the planes it holds
        Buffer samples;                                  // in the volume's own type
        Buffer ranges, neighbourhood;                    // its min/max structure (ranges.comp, neighbourhood.comp, bricks.comp)
        SlabTexels texels;                               // its buffers as texels, where the device can (else empty)
    };
    std::vector<Chunk> chunks;
    std::uint64_t planes_per_chunk = 1;
    int sample_type = VKISO_SAMPLE_F32;

    // The chunk whose slabs own plane k.
    const Chunk& chunk_of(std::uint64_t k) const { return chunks[k / planes_per_chunk]; }
};

}  // namespace vkiso::gpu
