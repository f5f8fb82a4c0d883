// The buffers and push constants of the per-point passes (classify, generate).
#ifndef VKISO_BINDINGS_GLSL
#define VKISO_BINDINGS_GLSL

#include "config.h"

layout(push_constant) uniform Push { PointPass pc; };

layout(std430, binding = VKISO_BINDING_SAMPLES) readonly buffer Samples { float samples[]; };
layout(std430, binding = VKISO_BINDING_CUT) buffer Cut { uint cut[]; };
layout(std430, binding = VKISO_BINDING_PREFIX) buffer Prefix { uvec2 prefix[]; };

// The point this invocation handles, as an index into the dispatch's points;
// dispatches wider than VKISO_MAX_GROUPS_X groups fold into y.
uint dispatch_index() {
    return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * VKISO_POINT_GROUP + gl_LocalInvocationIndex;
}

#endif
