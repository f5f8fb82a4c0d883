#version 460
// RANGES, the first half of the min/max structure (the paper's "speed up"
// of the active-cell search), once per volume whatever the iso-value: for
// each segment of each sample row, the least and greatest sample from
// kNearSampleLow before it to kNearSampleHigh past its last point (so the
// neighbourhood's x-extent is in it already), read as every other pass
// reads them (sample_value).
//
// One invocation per segment, in a plain loop: no barrier, which llvmpipe
// pays for dearly, and neighbouring lanes still read neighbouring segments.
// Where the samples are texels, a fetch reads a block of 4 to 16 of them
// (llvmpipe gathers a fetch's lanes, so the fetches are what costs).
#extension GL_GOOGLE_include_directive : require
#include "lattice.glsl"
#include "vkiso/tables.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    const uint segment = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    const uint rows = (pc.sample_end - pc.sample_begin) * pc.ny;
    if (segment >= rows * pc.segments) return;
    const uint row = segment / pc.segments;
    const int x0 = int(segment - row * pc.segments) * VKISO_SEGMENT;
    const int first = max(x0 + kNearSampleLow, 0);
    const int last = min(x0 + VKISO_SEGMENT - 1 + kNearSampleHigh, int(pc.nx) - 1);
    float low = sample_value(uint(first) + pc.nx * row), high = low;
    if (SAMPLE_TEXELS != 0) {
        // Samples g0..g1 of the binding, in the blocks that hold them.
        const uint g0 = pc.sample_offset + pc.nx * row + uint(first), g1 = g0 + uint(last - first);
        for (uint b = g0 / kSamplesPerBlock; b <= g1 / kSamplesPerBlock; ++b) {
            const uvec4 block = texelFetch(sample_blocks, int(b));
            for (uint j = 0u; j < kSamplesPerBlock; ++j) {
                const uint g = b * kSamplesPerBlock + j;
                const float v = sample_from_bits(word_sample_bits(block[j / kSamplesPerWord], j % kSamplesPerWord));
                if (g > g0 && g <= g1) {
                    low = min(low, v);
                    high = max(high, v);
                }
            }
        }
    } else {
        for (int x = first + 1; x <= last; ++x) {
            const float v = sample_value(uint(x) + pc.nx * row);
            low = min(low, v);
            high = max(high, v);
        }
    }
    ranges[segment] = vec2(low, high);
}
