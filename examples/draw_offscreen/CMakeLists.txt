# An application with its own Vulkan device that has vkiso record the
# extraction into its command buffer and draws the result offscreen:
#   cmake -S examples/draw_offscreen -B build-draw -DCMAKE_PREFIX_PATH=<vkiso prefix>
cmake_minimum_required(VERSION 3.20)
project(draw_offscreen LANGUAGES CXX)

find_package(vkiso CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# The application's own shaders, compiled to SPIR-V headers (uint32 arrays
# named by --vn) at build time.
set(shader_headers)
foreach(stage draw.vert draw.frag)
  string(REPLACE "." "_" name ${stage})
  set(header ${CMAKE_CURRENT_BINARY_DIR}/${name}.h)
  add_custom_command(OUTPUT ${header}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 --vn ${name} -o ${header} ${CMAKE_CURRENT_SOURCE_DIR}/${stage}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage} COMMENT "Compiling ${stage}" VERBATIM)
  list(APPEND shader_headers ${header})
endforeach()

add_executable(draw_offscreen main.cpp ${shader_headers})
target_include_directories(draw_offscreen PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_compile_features(draw_offscreen PRIVATE cxx_std_20)
target_link_libraries(draw_offscreen PRIVATE vkiso::vkiso PNG::PNG)
