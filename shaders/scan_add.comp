#version 460
// SCAN, step 2 of each level: add the scanned block totals of the level above
// to every element of their block.
#extension GL_GOOGLE_include_directive : require
#include "config.h"

layout(local_size_x = VKISO_SCAN_GROUP) in;
layout(push_constant) uniform Push { ScanPass sp; };
layout(std430, binding = VKISO_SCAN_BINDING_DATA) buffer Data { uvec2 data[]; };
layout(std430, binding = VKISO_SCAN_BINDING_WORK) readonly buffer WorkBlock { Work work; };
layout(std430, binding = VKISO_SCAN_BINDING_SUMS) readonly buffer Sums { uvec2 sums[]; };
layout(constant_id = 1) const int DATA_TEXELS = 0;  // as in scan_blocks.comp
layout(binding = VKISO_SCAN_BINDING_DATA_TEXELS) uniform usamplerBuffer data_texels;

void main() {
    const uint count = work.scan_count[sp.level];
    const uint block = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    if (block * VKISO_SCAN_BLOCK >= count) return;  // past the end of a folded dispatch
    const uvec2 add = sums[block];
    const uint base = block * VKISO_SCAN_BLOCK + gl_LocalInvocationIndex;
    for (uint i = 0u; i < VKISO_SCAN_PER_INVOCATION; ++i) {
        const uint idx = base + i * VKISO_SCAN_GROUP;
        if (idx < count) data[idx] = add + (DATA_TEXELS != 0 ? texelFetch(data_texels, int(idx)).xy : data[idx]);
    }
}
