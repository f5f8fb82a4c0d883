#version 450
// vkiso's vertices as they are: 24 bytes, position then normal.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(push_constant) uniform Push { mat4 view_proj; } pc;
layout(location = 0) out vec3 shading_normal;

void main() {
    shading_normal = normal;
    gl_Position = pc.view_proj * vec4(position, 1.0);
}
