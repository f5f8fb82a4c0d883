# The smallest program on an installed vkiso: configure it with
#   cmake -S examples/host_sphere -B build-example -DCMAKE_PREFIX_PATH=<vkiso prefix>
cmake_minimum_required(VERSION 3.20)
project(host_sphere LANGUAGES CXX)

find_package(vkiso CONFIG REQUIRED)

add_executable(host_sphere main.cpp)
target_link_libraries(host_sphere PRIVATE vkiso::vkiso)
