cmake_minimum_required(VERSION 3.25)
project(vkiso VERSION 0.9.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VKISO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VKISO_TESTS "Build the tests" ON)
option(VKISO_FUZZ "Build the libFuzzer targets of the volume readers (clang only; scripts/fuzz.sh)" OFF)

# The CPU reference must be matched bit for bit by lavapipe, which does IEEE
# + - * / sqrt exactly and never fuses: no contraction into FMA, no -march.
add_compile_options(-ffp-contract=off)
if(VKISO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own targets only; users of the library do not inherit them.
add_library(vkiso_warnings INTERFACE)
target_compile_options(vkiso_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror=return-type)

find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)  # TIFF stacks (issue 28)
# DICOM series (issue 28): Debian's libgdcm-dev ships GDCMConfig.cmake.
find_package(GDCM REQUIRED)
# Decimation and render-ready order (issue 30): Debian's libmeshoptimizer-dev (0.18).
find_package(meshoptimizer REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
include(GNUInstallDirs)

set(VKISO_GENERATED ${CMAKE_BINARY_DIR}/generated)

# --- the study's plotting script, embedded so `vkiso study` needs no source
# tree; re-read whenever it changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/study/plots.py)
file(READ ${CMAKE_SOURCE_DIR}/src/study/plots.py VKISO_PLOTS_PY)
file(CONFIGURE OUTPUT ${VKISO_GENERATED}/vkiso/plots_py.hpp
  CONTENT "// generated from src/study/plots.py at configure time: do not edit\n#pragma once\nnamespace vkiso::study {\ninline constexpr const char kPlotsPy[] = R\"vkiso_py(@VKISO_PLOTS_PY@)vkiso_py\";\n}  // namespace vkiso::study\n"
  @ONLY)

# --- the methods: src/tables/methods.txt is their one list. CMake needs the
# names at configure time (a classify and a generate shader each), so it
# reads the file itself and configures again when it changes; the generator
# reads it at build time for everything else.
set(VKISO_METHODS_TXT ${CMAKE_SOURCE_DIR}/src/tables/methods.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${VKISO_METHODS_TXT})
file(STRINGS ${VKISO_METHODS_TXT} VKISO_METHOD_LINES)
set(VKISO_METHODS)
foreach(line IN LISTS VKISO_METHOD_LINES)
  string(REGEX REPLACE "#.*" "" line "${line}")
  string(REGEX MATCH "^[ \t]*[^ \t]+" name "${line}")
  string(STRIP "${name}" name)
  if(name)
    list(APPEND VKISO_METHODS ${name})
  endif()
endforeach()

# --- tables: one source, a C++ and a GLSL copy generated at build time -------
# methods.hpp is public (vkiso.hpp includes it) and installed, so it is
# written apart from the private generated headers.
set(VKISO_GENERATED_PUBLIC ${VKISO_GENERATED}/public)
set(VKISO_TABLE_OUTPUTS ${VKISO_GENERATED}/vkiso/tables.hpp ${VKISO_GENERATED}/vkiso/tables.glsl
    ${VKISO_GENERATED}/vkiso/methods.glsl ${VKISO_GENERATED}/vkiso/method_scheme.glsl ${VKISO_GENERATED}/vkiso/cpu_methods.hpp
    ${VKISO_GENERATED_PUBLIC}/vkiso/methods.hpp)
# Every file of src/tables/ (a new method's src/tables/<name>.cpp registers its scheme itself).
file(GLOB VKISO_TABLE_SOURCES CONFIGURE_DEPENDS src/tables/*.cpp)
add_executable(generate_tables ${VKISO_TABLE_SOURCES})
target_link_libraries(generate_tables PRIVATE glm::glm vkiso_warnings)
# The lattice's order of samples (shaders/lattice_math.h), which it writes reads in.
target_include_directories(generate_tables PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/shaders)
# GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3.
target_compile_options(generate_tables PRIVATE -Wno-restrict)
add_custom_command(
  OUTPUT ${VKISO_TABLE_OUTPUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VKISO_GENERATED}/vkiso ${VKISO_GENERATED_PUBLIC}/vkiso
  COMMAND generate_tables ${VKISO_METHODS_TXT} ${VKISO_GENERATED} ${VKISO_GENERATED_PUBLIC}
  DEPENDS generate_tables ${VKISO_METHODS_TXT}
  COMMENT "Generating case tables and the method list")
add_custom_target(vkiso_table_files DEPENDS ${VKISO_TABLE_OUTPUTS})
# mc33's cuts (src/tables/mc33_cuts.hpp): made from the rules the reference
# runs, which read the case tables, so in a second step.
add_executable(generate_mc33_cuts src/tables/mc33_cuts/main.cpp)
target_include_directories(generate_mc33_cuts PRIVATE ${CMAKE_SOURCE_DIR}/src ${VKISO_GENERATED} ${CMAKE_SOURCE_DIR}/shaders)
target_link_libraries(generate_mc33_cuts PRIVATE glm::glm vkiso_warnings)
add_dependencies(generate_mc33_cuts vkiso_table_files)
set(VKISO_MC33_OUTPUTS ${VKISO_GENERATED}/vkiso/mc33_cuts.hpp ${VKISO_GENERATED}/vkiso/mc33_cuts.glsl)
add_custom_command(
  OUTPUT ${VKISO_MC33_OUTPUTS}
  COMMAND generate_mc33_cuts ${VKISO_GENERATED}
  DEPENDS generate_mc33_cuts
  COMMENT "Generating mc33's cuts")
add_custom_target(vkiso_tables DEPENDS ${VKISO_TABLE_OUTPUTS} ${VKISO_MC33_OUTPUTS})

# --- vkiso: the extractor a renderer links ---------------------------------
# core (volumes, meshes, methods), the tables, the reference, the fast CPU
# path and the GPU path with its embedded shaders; it needs the Vulkan
# loader, GLM and threads, nothing else. Its public headers are include/vkiso.
file(GLOB VKISO_SOURCES CONFIGURE_DEPENDS src/core/*.cpp reference/*.cpp src/cpu/*.cpp src/vk/*.cpp src/gpu/*.cpp src/backend/*.cpp
     src/extract.cpp src/piece.cpp)
add_library(vkiso STATIC ${VKISO_SOURCES})
target_include_directories(vkiso PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<BUILD_INTERFACE:${VKISO_GENERATED_PUBLIC}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vkiso PUBLIC cxx_std_20)
target_link_libraries(vkiso PUBLIC glm::glm Vulkan::Vulkan Threads::Threads PRIVATE $<BUILD_INTERFACE:vkiso_internal_paths> $<BUILD_INTERFACE:vkiso_warnings>)
add_library(vkiso::vkiso ALIAS vkiso)
add_dependencies(vkiso vkiso_tables)

# The private headers (src/, reference/, shaders/config.h, generated tables),
# for the toolbox, the CLI and the tests built in this tree. Each target
# links them itself (PRIVATE): none gets them from another, and which layer
# may include which is scripts/check-layers.py's test (docs/internals.md).
add_library(vkiso_internal_paths INTERFACE)
target_include_directories(vkiso_internal_paths INTERFACE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR} ${VKISO_GENERATED}
                           ${CMAKE_SOURCE_DIR}/shaders)
add_library(vkiso_internal INTERFACE)
target_link_libraries(vkiso_internal INTERFACE vkiso vkiso_internal_paths)
include(cmake/embed_shaders.cmake)

# --- vkiso_tools: file formats, the paper's objects, measurements, the study,
# the headless renderer (PNG through libpng)
file(GLOB VKISO_TOOLS_SOURCES CONFIGURE_DEPENDS src/objects/*.cpp src/io/*.cpp src/io/volume/*.cpp
     src/io/mesh/*.cpp src/measure/*.cpp src/study/*.cpp src/render/*.cpp)
add_library(vkiso_tools STATIC ${VKISO_TOOLS_SOURCES})
target_link_libraries(vkiso_tools PUBLIC vkiso vkiso_post ZLIB::ZLIB nlohmann_json::nlohmann_json PNG::PNG
                      PRIVATE vkiso_internal_paths vkiso_warnings TIFF::TIFF gdcmMSFF)
add_dependencies(vkiso_tools vkiso_render_spirv)

# --- vkiso_post: what users do after extracting (issue 30): components,
# smoothing, decimation (meshoptimizer) and render-ready order, as functions
# on vkiso::Mesh (include/vkiso/post.hpp). Apart from vkiso, so a renderer
# that links only the extractor needs no meshoptimizer. It holds the
# triangle BVH (src/geometry/) that decimation's bound and the measurements
# (vkiso_tools, which links it) both ask.
file(GLOB VKISO_POST_SOURCES CONFIGURE_DEPENDS src/post/*.cpp src/geometry/*.cpp)
add_library(vkiso_post STATIC ${VKISO_POST_SOURCES})
target_link_libraries(vkiso_post PUBLIC vkiso PRIVATE meshoptimizer::meshoptimizer $<BUILD_INTERFACE:vkiso_internal_paths>
                      $<BUILD_INTERFACE:vkiso_warnings>)
set_target_properties(vkiso_post PROPERTIES EXPORT_NAME post)
add_library(vkiso::post ALIAS vkiso_post)

# --- vkiso-mpi: slabs over MPI ranks (src/mpi/); the decomposition itself
# needs no MPI, so it is tested whether or not MPI is found.
add_library(vkiso_slabs STATIC src/mpi/slabs.cpp)
target_link_libraries(vkiso_slabs PUBLIC vkiso_internal PRIVATE vkiso_warnings)
find_package(MPI COMPONENTS CXX)  # the C API, called from C++
if(MPI_CXX_FOUND)
  add_executable(vkiso_mpi src/mpi/main.cpp src/mpi/slab_source.cpp)
  set_target_properties(vkiso_mpi PROPERTIES OUTPUT_NAME vkiso-mpi)
  target_link_libraries(vkiso_mpi PRIVATE vkiso_slabs vkiso_tools vkiso_internal_paths MPI::MPI_CXX CLI11::CLI11 nlohmann_json::nlohmann_json vkiso_warnings)
  install(TARGETS vkiso_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "MPI not found: vkiso-mpi is not built (Debian: libopenmpi-dev)")
endif()

# --- the command line ---------------------------------------------------------
file(GLOB VKISO_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(vkiso_cli ${VKISO_CLI_SOURCES})
set_target_properties(vkiso_cli PROPERTIES OUTPUT_NAME vkiso)
target_link_libraries(vkiso_cli PRIVATE vkiso_tools vkiso_post vkiso_internal_paths CLI11::CLI11 nlohmann_json::nlohmann_json vkiso_warnings)

# --- install: libraries, public header, CLI, vkisoConfig.cmake and vkiso.pc --
include(cmake/install.cmake)

if(VKISO_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- the Python module (python/, issue 11): built by default wherever
# Python 3 (Debian's /usr/bin/python3 first) with numpy and pybind11 is found.
option(VKISO_PYTHON "Build the Python module where Python 3, numpy and pybind11 are found" ON)
if(VKISO_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module NumPy)
  if(Python_FOUND AND Python_NumPy_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_NumPy_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "python: Python 3 with numpy, or pybind11 (pybind11-dev, python3-numpy), not found; the module is not built")
  endif()
endif()

# --- benchmarks: separate executables, built but never run by ctest ---------
# Reading volume files (bench/tiff_vs_nifti.sh: TIFF beside NIfTI, issue 28).
add_executable(vkiso_bench_read EXCLUDE_FROM_ALL bench/read_bench.cpp)
target_link_libraries(vkiso_bench_read PRIVATE vkiso_tools vkiso_internal_paths vkiso_warnings)
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(vkiso_bench_hausdorff bench/hausdorff_bench.cpp)
  target_link_libraries(vkiso_bench_hausdorff PRIVATE vkiso_tools vkiso_internal_paths benchmark::benchmark vkiso_warnings)
endif()

if(VKISO_FUZZ)
  include(cmake/fuzz.cmake)
endif()
