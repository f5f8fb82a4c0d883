#version 460
// SCAN, step 1 of each level: every workgroup turns its block of
// VKISO_SCAN_BLOCK elements into an exclusive prefix sum, in place, and writes
// the block's total to `sums`. Levels repeat on the totals until one block is
// left; scan_add.comp then carries the totals back down. No workgroup waits
// for another (Vulkan promises no forward progress between them), and every
// loop is a handful of iterations.
//
// Subgroups do the work inside a workgroup, whatever their size: invocations
// are ranked in subgroup order (which need not follow the local index), and
// that rank picks the elements, so the scan is right for any subgroup layout.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "config.h"

layout(local_size_x = VKISO_SCAN_GROUP) in;
layout(push_constant) uniform Push { ScanPass sp; };
layout(std430, binding = VKISO_SCAN_BINDING_DATA) buffer Data { uvec2 data[]; };
layout(std430, binding = VKISO_SCAN_BINDING_WORK) readonly buffer WorkBlock { Work work; };
layout(std430, binding = VKISO_SCAN_BINDING_SUMS) writeonly buffer Sums { uvec2 sums[]; };
// Whether the level is read through its texel view (1; llvmpipe gathers a
// fetch's lanes but loads a storage buffer lane by lane) or as storage (0).
layout(constant_id = 1) const int DATA_TEXELS = 0;
layout(binding = VKISO_SCAN_BINDING_DATA_TEXELS) uniform usamplerBuffer data_texels;

shared uint subgroup_size[VKISO_SCAN_GROUP];
shared uvec2 subgroup_total[VKISO_SCAN_GROUP];

void main() {
    const uint count = work.scan_count[sp.level];
    const uint block = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    if (block * VKISO_SCAN_BLOCK >= count) return;  // past the end of a folded dispatch (whole group)

    // Rank: invocations of lower subgroups first, then by subgroup lane.
    const uint lane_rank = subgroupExclusiveAdd(1u);
    const uint lanes = subgroupAdd(1u);
    if (subgroupElect()) subgroup_size[gl_SubgroupID] = lanes;
    barrier();
    uint rank = lane_rank;
    for (uint s = 0u; s < gl_SubgroupID; ++s) rank += subgroup_size[s];

    const uint base = block * VKISO_SCAN_BLOCK + rank * VKISO_SCAN_PER_INVOCATION;
    uvec2 v[VKISO_SCAN_PER_INVOCATION];
    uvec2 mine = uvec2(0u);
    for (uint i = 0u; i < VKISO_SCAN_PER_INVOCATION; ++i) {
        v[i] = base + i >= count ? uvec2(0u) : DATA_TEXELS != 0 ? texelFetch(data_texels, int(base + i)).xy : data[base + i];
        mine += v[i];
    }

    const uvec2 before_in_subgroup = subgroupExclusiveAdd(mine);
    const uvec2 total_of_subgroup = subgroupAdd(mine);
    if (subgroupElect()) subgroup_total[gl_SubgroupID] = total_of_subgroup;
    barrier();
    if (gl_LocalInvocationIndex == 0u) {  // at most VKISO_SCAN_GROUP subgroups
        uvec2 run = uvec2(0u);
        for (uint s = 0u; s < gl_NumSubgroups; ++s) {
            const uvec2 t = subgroup_total[s];
            subgroup_total[s] = run;
            run += t;
        }
        sums[block] = run;
    }
    barrier();

    uvec2 run = subgroup_total[gl_SubgroupID] + before_in_subgroup;
    for (uint i = 0u; i < VKISO_SCAN_PER_INVOCATION; ++i) {
        if (base + i < count) data[base + i] = run;
        run += v[i];
    }
}
