# After extracting, on an installed vkiso: configure it with
#   cmake -S examples/post_sphere -B build-example -DCMAKE_PREFIX_PATH=<vkiso prefix>
# vkiso::post needs meshoptimizer (Debian: libmeshoptimizer-dev).
cmake_minimum_required(VERSION 3.20)
project(post_sphere LANGUAGES CXX)

find_package(vkiso CONFIG REQUIRED)
if(NOT TARGET vkiso::post)
  message(FATAL_ERROR "vkiso::post is missing: meshoptimizer was not found")
endif()

add_executable(post_sphere main.cpp)
target_link_libraries(post_sphere PRIVATE vkiso::post)
