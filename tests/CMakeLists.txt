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
