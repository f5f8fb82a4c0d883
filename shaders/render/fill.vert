// The surface: the extraction's vertex and index buffers as they are.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "frame.glsl"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(std430, set = 0, binding = 4) readonly buffer FrameBlock { Frame frame; };

layout(location = 0) out vec3 to_eye;
layout(location = 1) out vec3 shading_normal;

void main() {
    const vec3 p = placed(position, frame.placement);
    to_eye = frame.eye.xyz - p;
    shading_normal = normal;
    gl_Position = frame.view_proj * vec4(p, 1.0);
}
