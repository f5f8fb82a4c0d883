// BOUNDS: the bounding box of the vertices an extraction wrote, reduced on the
// device (subgroup min/max, then one atomic per subgroup) for the camera.
#version 450
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_GOOGLE_include_directive : require
#include "frame.glsl"

layout(local_size_x = 128) in;

layout(std430, set = 0, binding = 0) readonly buffer Vertices { float vertices[]; };
layout(std430, set = 0, binding = 3) readonly buffer Status { uint overflow, vertex_count, triangle_count, pad; } status;
layout(std430, set = 0, binding = 4) buffer FrameBlock { Frame frame; };
layout(push_constant) uniform Push { uint capacity; } pc;  // vertices the buffer holds

void main() {
    // The status counts what the mesh needed; past the capacity nothing was written.
    const uint count = min(status.vertex_count, pc.capacity);
    uvec3 lo = uvec3(0xffffffffu), hi = uvec3(0u);
    // Strided: the host caps the groups, so each invocation loops a few times
    // at most (lavapipe stops a loop after about 65,535 iterations).
    const uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    for (uint i = gl_GlobalInvocationID.x; i < count; i += stride) {
        const uvec3 o = uvec3(ordered(vertices[6u * i]), ordered(vertices[6u * i + 1u]), ordered(vertices[6u * i + 2u]));
        lo = min(lo, o);
        hi = max(hi, o);
    }
    lo = subgroupMin(lo);
    hi = subgroupMax(hi);
    if (subgroupElect()) {
        for (int a = 0; a < 3; ++a) {
            atomicMin(frame.lo[a], lo[a]);
            atomicMax(frame.hi[a], hi[a]);
        }
    }
}
