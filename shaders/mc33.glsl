// Marching Cubes 33: Marching Cubes' scheme (mc.glsl), each cell whose case
// mc33 may cut otherwise decided from its corner values and cut from mc33's
// table. Mirrors reference/mc33.cpp and src/tables/mc33_cells.hpp (decide,
// axis_code: the same float operations, each rounded once and flushed).
#define VKISO_MC33 1
