# Compiles shaders/*.comp with glslangValidator (once per method where the
# shader is method-specific) and embeds the SPIR-V into the library as
# <build>/generated/vkiso/spirv.hpp. Nothing compiled is committed.

add_executable(embed_spirv ${CMAKE_SOURCE_DIR}/cmake/embed_spirv.cpp)
target_link_libraries(embed_spirv PRIVATE vkiso_warnings)

set(VKISO_SHADER_DIR ${CMAKE_SOURCE_DIR}/shaders)
# Every header a shader may include: an edit to any of them rebuilds the SPIR-V.
file(GLOB VKISO_SHADER_HEADERS CONFIGURE_DEPENDS ${VKISO_SHADER_DIR}/*.glsl ${VKISO_SHADER_DIR}/*.h)
list(APPEND VKISO_SHADER_HEADERS ${VKISO_GENERATED}/vkiso/tables.glsl ${VKISO_GENERATED}/vkiso/methods.glsl
     ${VKISO_GENERATED}/vkiso/method_scheme.glsl ${VKISO_GENERATED}/vkiso/mc33_cuts.glsl)

set(VKISO_SPIRV_ARGS)
set(VKISO_SPIRV_FILES)
function(vkiso_shader name source)  # extra args: -D definitions
  set(spv ${CMAKE_BINARY_DIR}/shaders/${name}.spv)
  add_custom_command(
    OUTPUT ${spv}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/shaders
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${VKISO_SHADER_DIR} -I${VKISO_GENERATED}
            ${ARGN} -o ${spv} ${VKISO_SHADER_DIR}/${source}
    DEPENDS ${VKISO_SHADER_DIR}/${source} ${VKISO_SHADER_HEADERS} vkiso_tables
    COMMENT "Compiling ${source} -> ${name}.spv" VERBATIM)
  set(VKISO_SPIRV_ARGS ${VKISO_SPIRV_ARGS} ${name}=${spv} PARENT_SCOPE)
  set(VKISO_SPIRV_FILES ${VKISO_SPIRV_FILES} ${spv} PARENT_SCOPE)
endfunction()

# VKISO_METHODS: the names in src/tables/methods.txt (CMakeLists.txt).
foreach(method IN LISTS VKISO_METHODS)
  string(TOUPPER ${method} M)
  vkiso_shader(classify_${method} classify.comp -DVKISO_METHOD=VKISO_METHOD_${M})
  vkiso_shader(generate_${method} generate.comp -DVKISO_METHOD=VKISO_METHOD_${M})
endforeach()
# Label maps (shaders/labels.glsl): Marching Cubes' scheme on a label's indicator.
vkiso_shader(classify_labels classify.comp -DVKISO_METHOD=VKISO_METHOD_MC -DVKISO_LABELS=1)
vkiso_shader(generate_labels generate.comp -DVKISO_METHOD=VKISO_METHOD_MC -DVKISO_LABELS=1)
# Every other shaders/<pass>.comp once, as spirv::<pass>: a new pass's
# shader is compiled and embedded by being there.
file(GLOB VKISO_PASS_SHADERS CONFIGURE_DEPENDS ${VKISO_SHADER_DIR}/*.comp)
list(SORT VKISO_PASS_SHADERS)
foreach(path IN LISTS VKISO_PASS_SHADERS)
  get_filename_component(pass ${path} NAME_WE)
  if(NOT pass STREQUAL "classify" AND NOT pass STREQUAL "generate")
    vkiso_shader(${pass} ${pass}.comp)
  endif()
endforeach()

# The shaders compiled since the last call, embedded into generated
# vkiso/<header> behind the target `target`.
function(vkiso_embed target header comment)
  add_custom_command(
    OUTPUT ${VKISO_GENERATED}/vkiso/${header}
    COMMAND embed_spirv ${VKISO_GENERATED}/vkiso/${header} ${VKISO_SPIRV_ARGS}
    DEPENDS embed_spirv ${VKISO_SPIRV_FILES}
    COMMENT "${comment}")
  add_custom_target(${target} DEPENDS ${VKISO_GENERATED}/vkiso/${header})
endfunction()

vkiso_embed(vkiso_spirv spirv.hpp "Embedding SPIR-V")
add_dependencies(vkiso vkiso_spirv)

# The renderer's shaders (shaders/render/), embedded apart for vkiso_tools
# only: the extractor a renderer links carries no drawing code.
file(GLOB VKISO_RENDER_SHADER_HEADERS CONFIGURE_DEPENDS ${VKISO_SHADER_DIR}/render/*.glsl)
list(APPEND VKISO_SHADER_HEADERS ${VKISO_RENDER_SHADER_HEADERS})
set(VKISO_SPIRV_ARGS)
set(VKISO_SPIRV_FILES)
foreach(stage bounds.comp camera.comp fill.vert fill.frag line.vert line.frag)
  string(REPLACE "." "_" name ${stage})
  vkiso_shader(render_${name} render/${stage})
endforeach()
vkiso_embed(vkiso_render_spirv render_spirv.hpp "Embedding the renderer's SPIR-V")
