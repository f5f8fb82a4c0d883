// The renderer's frame block, written on the device by bounds.comp and
// camera.comp and read by the vertex shaders, so neither the mesh's box nor
// its counts come back to the host. src/render/renderer.cpp mirrors the
// offsets (kFrame*).
#ifndef VKISO_RENDER_FRAME_GLSL
#define VKISO_RENDER_FRAME_GLSL

struct Frame {
    uint lo[3];       // the mesh's bounding box, as order-preserving uints (see ordered())
    uint hi[3];
    uint pad0, pad1;
    mat4 view_proj;   // camera space (see placed()) to Vulkan clip space (y down, depth 0..1)
    vec4 eye;         // the camera's position, in camera space
    uint lines[4];    // VkDrawIndirectCommand of the wireframe: 6 vertices a triangle
    vec4 placement;   // xyz: the box's centre, world units; w: the scale, a power of two
};

// Camera space: world units less the box's centre, times a power of two that
// brings the box and the camera within a few units, so that the camera's
// squares and products stay finite for any finite mesh (to 3.4e38). In
// halves, so that no difference of two finite floats overflows.
vec3 placed(vec3 p, vec4 placement) { return (0.5 * p - 0.5 * placement.xyz) * (2.0 * placement.w); }

// Floats as uints whose unsigned order is the floats' order, so atomicMin and
// atomicMax reduce a box exactly and in any order (the result is the same).
uint ordered(float f) {
    uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : u | 0x80000000u;
}
float unordered(uint u) {
    return uintBitsToFloat((u & 0x80000000u) != 0u ? u & 0x7fffffffu : ~u);
}

#endif
