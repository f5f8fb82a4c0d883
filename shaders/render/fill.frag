// Headlight Lambert with a little ambient, two-sided (a cut mesh shows its
// inside; the sombrero has no inside).
#version 450

layout(location = 0) in vec3 to_eye;
layout(location = 1) in vec3 shading_normal;
layout(push_constant) uniform Push { vec4 colour; } pc;
layout(location = 0) out vec4 out_colour;

void main() {
    // The facet's own normal, for vertices whose field gradient vanished
    // (taken in uniform control flow, where derivatives are defined).
    const vec3 facet = cross(dFdx(to_eye), dFdy(to_eye));
    vec3 n = dot(shading_normal, shading_normal) > 1e-20 ? shading_normal : facet;
    n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0);
    const float lambert = abs(dot(n, normalize(to_eye)));
    out_colour = vec4(pc.colour.rgb * (0.15 + 0.85 * lambert), 1.0);
}
