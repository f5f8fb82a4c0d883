// CAMERA: the view and projection from the mesh's box (BOUNDS) and the
// caller's camera, and the wireframe's draw command from the extraction's,
// all on the device. The rule is documented in src/render/render.hpp (Camera).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "frame.glsl"

layout(local_size_x = 1) in;

layout(std430, set = 0, binding = 2) readonly buffer Draw {
    uint index_count, instance_count, first_index;
    int vertex_offset;
    uint first_instance;
} draw;
layout(std430, set = 0, binding = 4) buffer FrameBlock { Frame frame; };

const uint kEyeGiven = 1u, kTargetGiven = 2u, kDistanceGiven = 4u;
layout(push_constant) uniform Push {
    vec4 eye;
    vec4 target;
    float azimuth, elevation, distance, fov_y;  // radians, radians, world units, radians
    float aspect, margin;
    uint flags, pad;
    vec4 up, front, pole_up;  // unit; front and pole_up perpendicular to up (the host makes them so)
} pc;

void main() {
    vec3 lo = vec3(unordered(frame.lo[0]), unordered(frame.lo[1]), unordered(frame.lo[2]));
    vec3 hi = vec3(unordered(frame.hi[0]), unordered(frame.hi[1]), unordered(frame.hi[2]));
    if (!(lo.x <= hi.x)) lo = hi = vec3(0.0);  // no vertices: a unit box at the origin
    const bool eye_given = (pc.flags & kEyeGiven) != 0u, target_given = (pc.flags & kTargetGiven) != 0u;
    const bool distance_given = (pc.flags & kDistanceGiven) != 0u;

    // Camera space (frame.glsl's placed()): the scale brings the largest of
    // the box's half extent, the given eye's and target's offsets from its
    // centre and the given distance into [0.5, 1), in halves, as placed() does.
    const vec3 centre = 0.5 * lo + 0.5 * hi;
    const vec3 half_size = 0.5 * hi - 0.5 * lo;
    float reach = max(half_size.x, max(half_size.y, half_size.z));
    if (eye_given) {
        const vec3 e = abs(0.5 * pc.eye.xyz - 0.5 * centre);
        reach = max(reach, max(e.x, max(e.y, e.z)));
    }
    if (target_given) {
        const vec3 t = abs(0.5 * pc.target.xyz - 0.5 * centre);
        reach = max(reach, max(t.x, max(t.y, t.z)));
    }
    if (distance_given) reach = max(reach, 0.5 * pc.distance);
    int exponent = 0;
    frexp(reach, exponent);  // reach = m * 2^exponent, 0.5 <= m < 1 (exponent 0 for 0)
    const float scale = ldexp(1.0, -clamp(exponent, -124, 125));  // a normal float, twice it too
    const vec4 placement = vec4(centre, scale);

    const float radius = max(length(half_size * scale), 1e-3);  // the box's bounding sphere
    const vec3 target = target_given ? placed(pc.target.xyz, placement) : vec3(0.0);

    // The bounding sphere fits the narrower of the two fields of view.
    const float half_y = 0.5 * pc.fov_y;
    const float half_fit = min(half_y, atan(pc.aspect * tan(half_y)));
    const float framed = pc.margin * radius / sin(half_fit);
    const float d = distance_given ? pc.distance * scale : framed;
    // Azimuth about up from front towards side = up x front; elevation towards up.
    const vec3 side = cross(pc.up.xyz, pc.front.xyz);
    const vec3 towards_eye = cos(pc.elevation) * (sin(pc.azimuth) * side + cos(pc.azimuth) * pc.front.xyz) +
                             sin(pc.elevation) * pc.up.xyz;
    const vec3 eye = eye_given ? placed(pc.eye.xyz, placement) : target + d * towards_eye;

    // Look-at, pc.up up (by default +y: the sombrero is a height field in y);
    // straight down or up that axis, pole_up instead (by default -z). An eye
    // given at the target (the box's centre, when no target is given) looks
    // from azimuth and elevation.
    const vec3 sight = target - eye;
    const vec3 f = dot(sight, sight) > 0.0 ? normalize(sight) : -towards_eye;
    const vec3 up = abs(dot(f, pc.up.xyz)) > 0.999 ? pc.pole_up.xyz : pc.up.xyz;
    const vec3 s = normalize(cross(f, up));
    const vec3 u = cross(s, f);
    const mat4 view = mat4(vec4(s.x, u.x, -f.x, 0.0), vec4(s.y, u.y, -f.y, 0.0), vec4(s.z, u.z, -f.z, 0.0),
                           vec4(-dot(s, eye), -dot(u, eye), dot(f, eye), 1.0));

    // Near and far planes hug the mesh's bounding sphere as seen from the eye.
    const float to_centre = length(eye);  // the centre is camera space's origin
    const float far_plane = to_centre + 1.02 * radius;
    const float near_plane = max(to_centre - 1.02 * radius, 1e-4 * far_plane);
    // Perspective into Vulkan's clip space: y down (so the picture is upright), depth 0..1.
    const float fy = 1.0 / tan(half_y);
    mat4 proj = mat4(0.0);
    proj[0][0] = fy / pc.aspect;
    proj[1][1] = -fy;
    proj[2][2] = far_plane / (near_plane - far_plane);
    proj[2][3] = -1.0;
    proj[3][2] = near_plane * far_plane / (near_plane - far_plane);

    frame.view_proj = proj * view;
    frame.eye = vec4(eye, 1.0);
    frame.placement = placement;
    frame.lines[0] = 2u * draw.index_count;  // each triangle's 3 edges, 2 vertices each
    frame.lines[1] = 1u;
    frame.lines[2] = 0u;
    frame.lines[3] = 0u;
}
