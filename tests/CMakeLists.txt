find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per stage, each registered with CTest.
function(vkiso_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE vkiso GTest::gtest_main vkiso_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "VKISO_CLI=$<TARGET_FILE:vkiso_cli>")
endfunction()

vkiso_test(tables_test)
vkiso_test(reference_test)
vkiso_test(objects_test)
vkiso_test(cli_test)

# GPU tests run on lavapipe with the Khronos validation layer on (a message
# fails the test). Leak detection is off for them only: the Vulkan loader and
# Mesa keep allocations alive past exit that LeakSanitizer reports as leaks.
# Both are set by the test program itself (gpu_test.cpp):
# gtest_discover_tests keeps only the first variable of an ENVIRONMENT list.
function(vkiso_gpu_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE vkiso GTest::gtest_main vkiso_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "VKISO_CLI=$<TARGET_FILE:vkiso_cli>")
endfunction()

vkiso_gpu_test(gpu_test)
# The GPU identity tests again at lavapipe's other subgroup sizes: 4 and 16
# lanes (8 is the default on AVX2). Synchronization validation stays on.
foreach(width 128 512)
  add_test(NAME gpu_test_subgroups_${width} COMMAND gpu_test --gtest_filter=Lavapipe.*:-Lavapipe.VolumeOverOneBufferBindingIsSlabbedAndMatches)
  set_tests_properties(gpu_test_subgroups_${width} PROPERTIES ENVIRONMENT
    "LP_NATIVE_VECTOR_WIDTH=${width};VKISO_VALIDATION=1;ASAN_OPTIONS=detect_leaks=0;VKISO_CLI=$<TARGET_FILE:vkiso_cli>")
endforeach()
# GPU-assisted validation (out-of-bounds and uninitialised accesses inside the
# shaders) on a few small fields: it instruments every shader, so it is slow
# on lavapipe. (Best-practices checks are not run: they report each buffer's
# own allocation as "small", and vkiso does not sub-allocate.)
add_test(NAME gpu_test_gpu_assisted COMMAND gpu_test
  --gtest_filter=Lavapipe.SmallestGridMatchesTheReference:Lavapipe.SamplesEqualToTheIsoMatchTheReference:Lavapipe.DenormalFieldsMatchTheReference:Lavapipe.ThinSlabsGiveTheOneShotResult:Lavapipe.StagingBuffersAsOnADiscreteGpuGiveTheSameBytes)
set_tests_properties(gpu_test_gpu_assisted PROPERTIES ENVIRONMENT
  "VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT;VKISO_VALIDATION=1;ASAN_OPTIONS=detect_leaks=0;VKISO_CLI=$<TARGET_FILE:vkiso_cli>")
vkiso_test(io_readers_test)
vkiso_test(io_bad_input_test)
vkiso_test(io_cli_test)
vkiso_test(io_writers_test)
vkiso_test(io_realdata_test)
vkiso_test(measure_volume_test)
vkiso_test(measure_distance_test)
vkiso_test(objects_reference_test)
vkiso_test(io_info_test)
vkiso_test(io_progress_test)
vkiso_test(measure_cli_test)
vkiso_test(study_test)
vkiso_test(io_corpus_test)
vkiso_test(denormal_test)
vkiso_test(input_bounds_test)
vkiso_test(io_ply_reader_test)
vkiso_test(io_atomic_write_test)
vkiso_test(cpu_test)
