#version 450
// A headlight: the camera looks down -z, so the light's direction is +z.
layout(location = 0) in vec3 shading_normal;
layout(location = 0) out vec4 colour;

void main() {
    const float lambert = abs(normalize(shading_normal).z);
    colour = vec4(vec3(0.85, 0.55, 0.25) * (0.15 + 0.85 * lambert), 1.0);
}
