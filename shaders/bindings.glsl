// The buffers and push constants of the per-point passes (classify, generate).
#ifndef VKISO_BINDINGS_GLSL
#define VKISO_BINDINGS_GLSL

#include "config.h"

layout(push_constant) uniform Push { PointPass pc; };

layout(std430, binding = VKISO_BINDING_SAMPLES) readonly buffer Samples { float samples[]; };
layout(std430, binding = VKISO_BINDING_CUT) buffer Cut { uint cut[]; };
layout(std430, binding = VKISO_BINDING_PREFIX) buffer Prefix { uvec2 prefix[]; };

// The grid point this invocation handles: one invocation per point of the
// planes from `first_plane` on, x along the workgroup (a 3-D dispatch, so no
// per-invocation divisions, which llvmpipe does lane by lane). False past the
// end of a row.
bool dispatch_point(uint first_plane, out ivec3 p) {
    p = ivec3(gl_GlobalInvocationID.x, gl_GlobalInvocationID.y, first_plane + gl_GlobalInvocationID.z);
    return gl_GlobalInvocationID.x < pc.nx;
}

#endif
