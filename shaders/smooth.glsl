// SMOOTH's bindings and helpers (src/gpu/smooth.cpp): Taubin smoothing of a
// mesh that stays on the device, as vkiso::smooth_taubin (src/post/smooth.cpp)
// computes it, operation for operation, so lavapipe gives its bytes. The
// passes that compute in double define VKISO_SMOOTH_DOUBLES first.
#ifndef VKISO_SMOOTH_GLSL
#define VKISO_SMOOTH_GLSL

#include "config.h"

layout(local_size_x = VKISO_SMOOTH_GROUP) in;
layout(push_constant) uniform Push { SmoothPass sp; };

struct Vertex {
    float p[3], n[3];  // 24 bytes, as gpu::DrawTarget
};
layout(std430, binding = VKISO_SMOOTH_BINDING_VERTICES) buffer Vertices { Vertex vertices[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_INDICES) readonly buffer Indices { uint indices[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_STATUS) readonly buffer Status { uint status[4]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_WORK) buffer WorkBlock { SmoothWork work; };
layout(std430, binding = VKISO_SMOOTH_BINDING_COUNTS) buffer Counts { uvec2 counts[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_FILL) buffer Fill { uvec2 fill[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_NEIGHBOURS) buffer Neighbours { uint neighbours[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_AROUND) buffer Around { uint around[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_FACES) buffer Faces { uint faces[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_BOUNDS) buffer Bounds { uint bounds[8]; };
#ifdef VKISO_SMOOTH_DOUBLES
layout(std430, binding = VKISO_SMOOTH_BINDING_POSITIONS) buffer Positions { double positions[]; };
layout(std430, binding = VKISO_SMOOTH_BINDING_FACTORS) readonly buffer Factors { double factors[]; };
#endif
layout(std430, binding = VKISO_SMOOTH_BINDING_PARAMS) readonly buffer Params { SmoothParams params; };

// This invocation's vertex or triangle, in a dispatch folded into y past
// VKISO_MAX_GROUPS_X.
uint item() { return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * VKISO_SMOOTH_GROUP + gl_LocalInvocationID.x; }

// A float as a key whose unsigned order is the floats' (-0 before +0), and back.
uint float_key(float f) {
    const uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : u | 0x80000000u;
}
float key_float(uint k) { return uintBitsToFloat((k & 0x80000000u) != 0u ? k & 0x7fffffffu : ~k); }

vec3 position_of(uint v) { return vec3(vertices[v].p[0], vertices[v].p[1], vertices[v].p[2]); }

// Row v of the neighbours: [counts[v].x, + fill[v].x) once rows are sorted
// (smooth_rows.comp); of the triangles around it: [counts[v].y, + fill[v].y).

#ifdef VKISO_SMOOTH_DOUBLES
// The box's centre, as smooth.cpp's box_centre: 0.5 * (lo + hi) in double.
dvec3 box_centre() {
    precise dvec3 lo = dvec3(key_float(bounds[0]), key_float(bounds[1]), key_float(bounds[2]));
    precise dvec3 hi = dvec3(key_float(bounds[4]), key_float(bounds[5]), key_float(bounds[6]));
    precise dvec3 c = 0.5lf * (lo + hi);
    return c;
}
dvec3 iterate(uint which, uint v) {
    const uint b = (which * work.vertex_count + v) * 3u;
    return dvec3(positions[b], positions[b + 1u], positions[b + 2u]);
}
void set_iterate(uint which, uint v, dvec3 x) {
    const uint b = (which * work.vertex_count + v) * 3u;
    positions[b] = x.x;
    positions[b + 1u] = x.y;
    positions[b + 2u] = x.z;
}
// smooth.cpp's umbrella on iterate `which` at v (x: its value there): the
// mean of the neighbours, summed in increasing index order from 0, minus x;
// zero for a vertex with none.
dvec3 umbrella(uint which, uint v, dvec3 x) {
    const uint nb = counts[v].x, n = fill[v].x;
    if (n == 0u) return dvec3(0.0lf);
    precise dvec3 sum = dvec3(0.0lf);
    for (uint i = 0u; i < n; ++i) sum += iterate(which, neighbours[nb + i]);
    precise dvec3 u = sum / double(n) - x;
    return u;
}
#endif

#endif
