# What `cmake --install` puts under the prefix (GNUInstallDirs locations):
#   lib/libvkiso.a                                         the extractor (static)
#   lib/libvkiso_post.a                                    after extracting (static; needs meshoptimizer)
#   include/vkiso/vkiso.hpp, gpu.hpp, methods.hpp          the public API (methods.hpp generated)
#   bin/vkiso                                              the command line
#   lib/cmake/vkiso/vkisoConfig.cmake (+ version, targets) find_package(vkiso CONFIG)
#   lib/pkgconfig/vkiso.pc                                 pkg-config
# Both descriptions are relocatable: they find the prefix from their own
# place, so `cmake --install build --prefix DIR` works for any DIR.

include(CMakePackageConfigHelpers)

# A sanitized build's archives call into the ASan and UBSan runtimes, so a
# program can only link them with those runtimes: the package says so itself
# (an INTERFACE link option, and the .pc's Libs) instead of every user having
# to know how the library was built.
set(VKISO_SANITIZE_LINK "")
if(VKISO_SANITIZE)
  set(VKISO_SANITIZE_LINK -fsanitize=address,undefined)
  target_link_options(vkiso INTERFACE ${VKISO_SANITIZE_LINK})
endif()

set(VKISO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vkiso)

install(TARGETS vkiso EXPORT vkisoTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The public headers include only the standard library, GLM and Vulkan's, and
# the generated methods.hpp installed beside them; nothing from src/
# (install_consumer compiles them alone).
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/vkiso DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${VKISO_GENERATED_PUBLIC}/vkiso/methods.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vkiso)
install(TARGETS vkiso_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

install(EXPORT vkisoTargets NAMESPACE vkiso:: DESTINATION ${VKISO_CMAKE_DIR})
# vkiso::post in a file of its own, read only where meshoptimizer is found, so
# a renderer that links vkiso::vkiso alone needs no meshoptimizer.
install(TARGETS vkiso_post EXPORT vkisoPostTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT vkisoPostTargets NAMESPACE vkiso:: DESTINATION ${VKISO_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/vkisoConfig.cmake.in
  ${CMAKE_BINARY_DIR}/vkisoConfig.cmake INSTALL_DESTINATION ${VKISO_CMAKE_DIR})
# 0.x: a minor version may break the API, so only the same major.minor matches.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/vkisoConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/vkisoConfig.cmake ${CMAKE_BINARY_DIR}/vkisoConfigVersion.cmake
        DESTINATION ${VKISO_CMAKE_DIR})

# vkiso.pc: the prefix is found from the .pc's own directory (${pcfiledir}).
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  message(FATAL_ERROR "vkiso.pc is relocatable: CMAKE_INSTALL_LIBDIR and CMAKE_INSTALL_INCLUDEDIR must be relative")
endif()
file(RELATIVE_PATH VKISO_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" VKISO_PC_TO_PREFIX "${VKISO_PC_TO_PREFIX}")  # "../.." not "../../"
string(JOIN " " VKISO_PC_SANITIZE ${VKISO_SANITIZE_LINK})
configure_file(${CMAKE_SOURCE_DIR}/cmake/vkiso.pc.in ${CMAKE_BINARY_DIR}/vkiso.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/vkiso.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
