# libFuzzer targets, one per volume reader (DICOM: one file, through GDCM) and the PLY reader (tests/fuzz/fuzz_<reader>.cpp),
# built with clang: CC=clang CXX=clang++ cmake -DVKISO_FUZZ=ON. scripts/fuzz.sh
# builds them in build-fuzz and runs each for a bounded time on
# tests/fuzz/corpus/<reader>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VKISO_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(VKISO_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

# The readers and what they call, instrumented for coverage; not the rest of
# the library (Vulkan and the extractors are not what is fuzzed).
file(GLOB VKISO_FUZZ_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/io/*.cpp ${CMAKE_SOURCE_DIR}/src/io/volume/*.cpp
     ${CMAKE_SOURCE_DIR}/src/io/mesh/*.cpp)
add_library(vkiso_io_fuzz STATIC ${VKISO_FUZZ_IO_SOURCES} ${CMAKE_SOURCE_DIR}/src/core/volume.cpp
            ${CMAKE_SOURCE_DIR}/src/core/sizes.cpp ${CMAKE_SOURCE_DIR}/src/core/frame.cpp)
# The generated public header (vkiso/methods.hpp) comes with the tables.
target_include_directories(vkiso_io_fuzz PUBLIC ${CMAKE_SOURCE_DIR}/include ${VKISO_GENERATED_PUBLIC} ${CMAKE_SOURCE_DIR}/src)
add_dependencies(vkiso_io_fuzz vkiso_tables)
target_compile_options(vkiso_io_fuzz PRIVATE -fsanitize=fuzzer-no-link ${VKISO_FUZZ_SANITIZERS})
target_link_libraries(vkiso_io_fuzz PUBLIC glm::glm ZLIB::ZLIB nlohmann_json::nlohmann_json Threads::Threads
                      TIFF::TIFF gdcmMSFF PRIVATE vkiso_warnings)  # libtiff itself is Debian's, not instrumented

add_custom_target(vkiso_fuzzers)
foreach(reader nifti nrrd metaimage raw tiff ply dicom)
  add_executable(fuzz_${reader} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_${reader}.cpp)
  target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer ${VKISO_FUZZ_SANITIZERS})
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer ${VKISO_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${reader} PRIVATE vkiso_io_fuzz vkiso_warnings)
  add_dependencies(vkiso_fuzzers fuzz_${reader})
endforeach()
