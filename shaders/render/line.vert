// The wireframe: each triangle's three edges as a line list, fetched from the
// extraction's index and vertex buffers (bound as storage), so it needs no
// device feature (fillModeNonSolid) and no buffer of its own.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "frame.glsl"

layout(std430, set = 0, binding = 0) readonly buffer Vertices { float vertices[]; };
layout(std430, set = 0, binding = 1) readonly buffer Indices { uint indices[]; };
layout(std430, set = 0, binding = 4) readonly buffer FrameBlock { Frame frame; };

const uint kCorner[6] = uint[](0u, 1u, 1u, 2u, 2u, 0u);

void main() {
    const uint triangle = uint(gl_VertexIndex) / 6u, k = uint(gl_VertexIndex) % 6u;
    const uint v = indices[3u * triangle + kCorner[k]];
    const vec3 p = vec3(vertices[6u * v], vertices[6u * v + 1u], vertices[6u * v + 2u]);
    gl_Position = frame.view_proj * vec4(placed(p, frame.placement), 1.0);
}
