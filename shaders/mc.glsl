// Marching Cubes: the 256-case table on each cell. Mirrors reference/mc.cpp.
// All of it is its tables (tables.glsl), which the generated
// method_scheme.glsl binds to the names the shaders read: CUBE_CASE (bit c
// for corner c inside, the index of mc_triangles in reference/mc.cpp),
// CUBE_TRIANGLE_COUNT and CUBE_TRIANGLE_REFS (edge references, four to a
// word). A cube method with a rule of its own (MC33's face and interior
// tests) defines it here.
