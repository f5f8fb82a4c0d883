find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per stage, each registered with CTest.
function(vkiso_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE vkiso_tools vkiso_internal_paths GTest::gtest_main vkiso_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  # The tests' own files (seed corpus, the glTF validator), by absolute path:
  # __FILE__ is relative under a compiler launcher such as ccache's base_dir.
  target_compile_definitions(${name} PRIVATE VKISO_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "VKISO_CLI=$<TARGET_FILE:vkiso_cli>")
endfunction()

vkiso_test(tables_test)
vkiso_test(reference_test)
vkiso_test(objects_test)
vkiso_test(piece_test)  # extract_piece: boxes on every axis join to the grid's mesh (issue 32)
vkiso_test(cli_test ${CMAKE_SOURCE_DIR}/src/cli/driver_select.cpp)
vkiso_test(stream_extract_test)  # extract --memory-limit: docs/streaming.md
target_link_libraries(stream_extract_test PRIVATE ZLIB::ZLIB)
target_include_directories(cli_test PRIVATE ${CMAKE_SOURCE_DIR}/src)  # cli/heap_pages.hpp, cli/driver_select.hpp

# GPU tests run on lavapipe with the Khronos validation layer on (a message
# fails the test). Leak detection is off for them only: the Vulkan loader and
# Mesa keep allocations alive past exit that LeakSanitizer reports as leaks.
# Both are set by the test program itself (gpu_test.cpp):
# gtest_discover_tests keeps only the first variable of an ENVIRONMENT list.
function(vkiso_gpu_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE vkiso_tools vkiso_internal_paths GTest::gtest_main vkiso_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "VKISO_CLI=$<TARGET_FILE:vkiso_cli>")
endfunction()

vkiso_gpu_test(gpu_test)
vkiso_gpu_test(draw_target_test)
vkiso_gpu_test(mpi_slabs_test)
vkiso_gpu_test(io_time_series_test)  # lavapipe: a time series' meshes equal cpu's
target_link_libraries(mpi_slabs_test PRIVATE vkiso_slabs)
vkiso_gpu_test(render_test)
vkiso_gpu_test(gpu_labels_test)  # issue 28: label maps on lavapipe, the CPU's bytes
# The GPU identity tests again at lavapipe's other subgroup sizes: 4 and 16
# lanes (8 is the default on AVX2). Synchronization validation stays on. The
# two largest volumes (ch2, 135 MB) run at size 8 only: they take the same
# shader paths as the smaller fields and most of the suite's time. So do the
# tests of what the host decides (views, plans, staging, read-back, caches,
# refusals, the storage-buffer reads' binding), which no subgroup size changes.
set(VKISO_HOST_SIDE_GPU_TESTS
  VolumeOverOneBufferBindingIsSlabbedAndMatches RealScanMatchesTheReferenceForEveryMethod
  ViewsAtAnyOffsetIntoTheCallersArrayMatchTheReference ADenseVolumePlannedAsSparseIsPlannedAgainAndMatches
  StorageBufferReadsMatchTheReference StagingBuffersAsOnADiscreteGpuGiveTheSameBytes
  TheCommandLineSkipsABadPipelineCacheWithANoteAndNeverDiesWritingIt MeshReadBackInPartsGivesTheOneShotResult
  AFullDeviceGetsThinnerSlabsThenAClearError APipelineCacheFileThatIsNotARegularFileOfOursIsSkippedWithANote
  PipelinesAreBuiltPerMethodThroughACacheOnDisk SamplesNotAlignedForTheirTypeAreRefusedOnEveryDevice
  EveryPlaneSizeExtractsOrFailsAtOnce BadVolumesAreRefusedBeforeTheGpuRuns)
list(TRANSFORM VKISO_HOST_SIDE_GPU_TESTS PREPEND "Lavapipe.")
list(JOIN VKISO_HOST_SIDE_GPU_TESTS ":" VKISO_HOST_SIDE_GPU_TESTS)
foreach(width 128 512)
  add_test(NAME gpu_test_subgroups_${width} COMMAND gpu_test --gtest_filter=Lavapipe.*:-${VKISO_HOST_SIDE_GPU_TESTS})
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
vkiso_test(io_tiff_test)
target_link_libraries(io_tiff_test PRIVATE TIFF::TIFF)  # its files are written with libtiff
vkiso_test(io_planes_test)
vkiso_test(io_bad_input_test)
vkiso_test(io_cli_test)
vkiso_test(io_writers_test)
vkiso_test(io_realdata_test)
vkiso_test(io_dicom_test)  # issue 28: series written by tests/write_dicom.py (pydicom, gdcmconv)
vkiso_test(measure_volume_test)
vkiso_test(measure_distance_test)
vkiso_test(objects_reference_test)
vkiso_test(io_info_test)
# The progress bar is the CLI's (src/cli/), built into no library.
vkiso_test(cli_progress_test ${CMAKE_SOURCE_DIR}/src/cli/progress.cpp)
vkiso_test(measure_cli_test)
vkiso_test(study_test)
vkiso_test(io_corpus_test)
vkiso_test(denormal_test)
vkiso_test(input_bounds_test)
vkiso_test(io_ply_reader_test)
vkiso_test(io_atomic_write_test)
vkiso_test(cpu_test)
vkiso_test(trilinear_oracle_test)  # a cell's trilinear topology, independent of any MC table
vkiso_test(mc33_test)  # Marching Cubes 33 against that oracle
vkiso_test(volume_types_test)
vkiso_test(backend_test)
vkiso_test(labels_test)
vkiso_test(mc33_reference_test)  # issue 29: mc33 in the reference

# bench/compare_vtk.py against VTK's Flying Edges (issue 9), only where
# Debian's VTK is importable: the script runs, vkiso mc's triangle count on
# the 128^3 sphere is within 1% of VTK's, and the raw sphere is vkiso's own.
execute_process(COMMAND /usr/bin/python3 -c "import vtk, numpy"
                RESULT_VARIABLE VKISO_VTK_IMPORT OUTPUT_QUIET ERROR_QUIET)
if(VKISO_VTK_IMPORT EQUAL 0)
  add_test(NAME compare_vtk_smoke
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/bench/compare_vtk.py --quick --fields sphere
                   --methods mc --devices cpu --repeats 1 --check-mc-agreement 1 --vkiso $<TARGET_FILE:vkiso_cli>)
  set_tests_properties(compare_vtk_smoke PROPERTIES TIMEOUT 60)
  # Connected components (issue 30): vkiso's, component for component, as
  # vtkPolyDataConnectivityFilter's on the same meshes and on Flying Edges' ch2.
  add_test(NAME post_components_match_vtk
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/post_vtk_components.py $<TARGET_FILE:vkiso_cli>)
  set_tests_properties(post_components_match_vtk PROPERTIES TIMEOUT 120)
  # Label maps (issue 28): AAL's 116 labels beside vtkDiscreteFlyingEdges3D,
  # every label's triangle count VTK's with VTK's rule (shared_faces=False, through the
  # Python module beside the CLI where it is built).
  if(EXISTS /usr/share/mricron/templates/aal.nii.gz)
    add_test(NAME compare_vtk_labels
             COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/bench/compare_vtk.py --labels --repeats 1
                     --vkiso $<TARGET_FILE:vkiso_cli>)
    set_tests_properties(compare_vtk_labels PROPERTIES TIMEOUT 120)
    if(VKISO_SANITIZE)
      # The Python module of a sanitized build needs the ASan runtime first,
      # as python_tests preloads it (python/CMakeLists.txt).
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE VKISO_VTK_LIBASAN
                      OUTPUT_STRIP_TRAILING_WHITESPACE)
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so OUTPUT_VARIABLE VKISO_VTK_LIBSTDCXX
                      OUTPUT_STRIP_TRAILING_WHITESPACE)
      set_tests_properties(compare_vtk_labels PROPERTIES ENVIRONMENT
                           "LD_PRELOAD=${VKISO_VTK_LIBASAN}:${VKISO_VTK_LIBSTDCXX};ASAN_OPTIONS=detect_leaks=0")
    endif()
  endif()
else()
  message(STATUS "compare_vtk_smoke: /usr/bin/python3 cannot import vtk and numpy (python3-vtk9); not run")
endif()

# The installed package from another project's side (issue 10): cmake
# --install into a scratch prefix, then examples/host_sphere built against it
# with find_package and with pkg-config, each run on lavapipe ("auto"). A
# sanitized build's package carries -fsanitize itself (cmake/install.cmake);
# leak detection is off as for the GPU tests (the loader's allocations).
find_program(VKISO_PKG_CONFIG pkg-config)
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install_consumer ${CMAKE_INSTALL_LIBDIR} ${CMAKE_COMMAND}
                 "${CMAKE_GENERATOR}" ${CMAKE_MAKE_PROGRAM} ${CMAKE_CXX_COMPILER} $<CONFIG> "${VKISO_PKG_CONFIG}")
set_tests_properties(install_consumer PROPERTIES TIMEOUT 120 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# vkiso-mpi writes vkiso extract's file byte for byte under mpirun -np 1-4.
if(TARGET vkiso_mpi)
  add_test(NAME mpi_extract COMMAND ${CMAKE_SOURCE_DIR}/tests/mpi_extract.sh $<TARGET_FILE:vkiso_cli>
           $<TARGET_FILE:vkiso_mpi> ${MPIEXEC_EXECUTABLE} ${CMAKE_BINARY_DIR}/mpi_extract)
  set_tests_properties(mpi_extract PROPERTIES TIMEOUT 900 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()

# Every method's mesh on the paper objects, ch2 and random fields is the same
# bytes as the digests made before issue 27 reshaped the engine
# (scripts/mesh-digests.sh; mc33's from 15bd4a5, the commit that finished its
# tables). On the cpu device: cpu_test and gpu_test prove the reference and
# lavapipe give its bytes.
add_test(NAME meshes_are_the_same_bytes_as_before_the_refactoring
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/mesh-digests.sh $<TARGET_FILE:vkiso_cli>
                 --check ${CMAKE_CURRENT_SOURCE_DIR}/mesh_digests.txt)
set_tests_properties(meshes_are_the_same_bytes_as_before_the_refactoring
                     PROPERTIES TIMEOUT 600 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;VKISO_DIGEST_DEVICES=cpu")

# Every #include follows the layer arrows (docs/internals.md, Layers): the
# tools and programs reach the engine through include/vkiso only.
add_test(NAME includes_follow_the_layer_arrows COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/check-layers.py
         ${CMAKE_SOURCE_DIR})
vkiso_test(post_components_test)  # issue 30: connected components
vkiso_test(post_smooth_test)      # issue 30: Taubin and windowed-sinc smoothing
vkiso_test(post_decimate_test)    # issue 30: decimation, render-ready order, the CLI's flags
target_link_libraries(post_components_test PRIVATE vkiso_post)
target_link_libraries(post_smooth_test PRIVATE vkiso_post)
target_link_libraries(post_decimate_test PRIVATE vkiso_post)
vkiso_gpu_test(gpu_smooth_test)   # issue 30: Taubin on the device, the CPU's bytes on lavapipe
target_link_libraries(gpu_smooth_test PRIVATE vkiso_post)
