// A volume uploaded to the device once, for any number of extractions at new
// iso-values and methods (Extractor::upload, Extractor::extract), with its
// min/max structure: the paper's "speed up" of the active-cell search, which
// neither moves the samples again nor recomputes their ranges.
//
// The samples are held in chunks of z-planes, each in one buffer no larger
// than a storage binding. Chunks overlap by the three sample planes a slab
// reads beyond the planes it owns (slab_plan.hpp), so every slab of an
// extraction reads from one chunk.
#pragma once

#include "buffer.hpp"

#include <config.h>

#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <vector>

namespace vkiso::gpu {

class ResidentVolume {
public:
    struct Chunk {
        std::uint64_t own_begin = 0, own_end = 0;        // the planes its slabs own
        std::uint64_t sample_begin = 0, sample_end = 0;  // the planes it holds
        Buffer samples;  // in the volume's own type
        Buffer ranges, neighbourhood;  // its min/max structure (ranges.comp, neighbourhood.comp)
    };

    std::size_t nx = 0, ny = 0, nz = 0;
    glm::vec3 spacing{1.0f}, origin{0.0f};

    // The chunk whose slabs own plane k.
    const Chunk& chunk_of(std::uint64_t k) const { return chunks_[k / planes_per_chunk_]; }
    std::size_t chunk_count() const { return chunks_.size(); }
    // Device memory its samples take.
    std::uint64_t device_bytes() const;

private:
    friend class Extractor;
    std::vector<Chunk> chunks_;
    std::uint64_t planes_per_chunk_ = 1;
    int sample_type_ = VKISO_SAMPLE_F32;
};

}  // namespace vkiso::gpu
