# The Python package `vkiso`: vkiso/__init__.py (the API, marching_cubes, the
# dtype rules) over the extension vkiso/_vkiso (module.cpp, io.cpp,
# measure.cpp). Both are laid out in <build>/python/vkiso, so
# PYTHONPATH=<build>/python imports the build, and installed into the
# prefix's dist-packages for `cmake --install`.

# NO_EXTRAS: no LTO of the module (the static libraries are not LTO objects,
# and lto-wrapper warns about its serial jobs) and no stripping.
pybind11_add_module(_vkiso NO_EXTRAS module.cpp io.cpp measure.cpp post.cpp piece.cpp progress.cpp)
target_link_libraries(_vkiso PRIVATE vkiso_tools vkiso_post vkiso_internal_paths vkiso_warnings)
# The static libraries go into a shared object.
set_target_properties(vkiso vkiso_tools vkiso_post PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(VKISO_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)
set_target_properties(_vkiso PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${VKISO_PYTHON_BUILD_DIR}/vkiso)
# The pure-Python part: the modules, their type stubs and py.typed (PEP 561).
file(GLOB VKISO_PYTHON_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     vkiso/*.py vkiso/*.pyi vkiso/py.typed)
foreach(f IN LISTS VKISO_PYTHON_FILES)
  configure_file(${f} ${VKISO_PYTHON_BUILD_DIR}/${f} COPYONLY)
endforeach()

# Where the interpreter looks under a prefix, relative to it. Debian's
# python3 reads <prefix>/lib/python3.X/dist-packages for /usr/local (its
# posix_local scheme, which inserts the "local" itself) and for /usr, and
# never site-packages; elsewhere, the interpreter's own prefix scheme.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c [=[
import sysconfig
if 'posix_local' in sysconfig.get_scheme_names():
    p = sysconfig.get_path('platlib', 'posix_local', vars={'platbase': '/P', 'base': '/P'})
    print(p.replace('/P/local/', '', 1), end='')
else:
    p = sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '/P', 'base': '/P'})
    print(p.replace('/P/', '', 1), end='')
]=]
  OUTPUT_VARIABLE VKISO_PYTHON_DEFAULT_DIR RESULT_VARIABLE VKISO_PYTHON_DIR_RESULT)
if(NOT VKISO_PYTHON_DIR_RESULT EQUAL 0 OR VKISO_PYTHON_DEFAULT_DIR STREQUAL "")
  set(VKISO_PYTHON_DEFAULT_DIR lib/python3/dist-packages)
endif()
set(VKISO_PYTHON_INSTALL_DIR ${VKISO_PYTHON_DEFAULT_DIR} CACHE STRING
    "Where `cmake --install` puts the vkiso package, relative to the prefix")
install(TARGETS _vkiso LIBRARY DESTINATION ${VKISO_PYTHON_INSTALL_DIR}/vkiso COMPONENT python)
install(FILES ${VKISO_PYTHON_FILES} DESTINATION ${VKISO_PYTHON_INSTALL_DIR}/vkiso COMPONENT python)
message(STATUS "python: the vkiso module for ${Python_EXECUTABLE}, installed into <prefix>/${VKISO_PYTHON_INSTALL_DIR}")

if(VKISO_TESTS)
  # A sanitized module loads into an unsanitized interpreter only with the
  # ASan runtime preloaded, and libstdc++ with it: python3 does not link
  # libstdc++, and ASan's __cxa_throw interceptor, resolved when it starts,
  # fails its CHECK at the first C++ throw otherwise. Python and numpy keep
  # allocations to exit that LeakSanitizer would report, so leak detection
  # is off (the RSS test checks leaks instead, in the unsanitized build).
  set(VKISO_PYTEST_ENV "PYTHONPATH=${VKISO_PYTHON_BUILD_DIR}" "VKISO_CLI=$<TARGET_FILE:vkiso_cli>"
      "PYTHONDONTWRITEBYTECODE=1")
  if(VKISO_SANITIZE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE VKISO_LIBASAN
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so OUTPUT_VARIABLE VKISO_LIBSTDCXX
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND VKISO_PYTEST_ENV "LD_PRELOAD=${VKISO_LIBASAN}:${VKISO_LIBSTDCXX}" "ASAN_OPTIONS=detect_leaks=0"
         "VKISO_SANITIZED=1")
  endif()
  add_test(NAME python_tests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${VKISO_PYTEST_ENV}" TIMEOUT 900)
  add_test(NAME python_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install.sh ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/install_test ${VKISO_PYTHON_INSTALL_DIR} ${Python_EXECUTABLE})
  set_tests_properties(python_install PROPERTIES ENVIRONMENT "${VKISO_PYTEST_ENV}" TIMEOUT 120)

  # Issue 32. The doctests: every example in the docstrings of the package
  # this build lays out.
  add_test(NAME python_doctests
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider --doctest-modules --pyargs vkiso
           WORKING_DIRECTORY ${VKISO_PYTHON_BUILD_DIR})
  set_tests_properties(python_doctests PROPERTIES ENVIRONMENT "${VKISO_PYTEST_ENV}" TIMEOUT 300)
  # mypy --strict (Debian's mypy) on a script that uses every public name,
  # against the stubs (vkiso/__init__.pyi), which it checks too. mypy loads
  # no module, so it needs no sanitizer runtime. 77: mypy is not installed.
  add_test(NAME python_mypy
           COMMAND bash -c "command -v mypy > /dev/null || { echo 'SKIP: mypy (Debian mypy) is not installed'; exit 77; }
                            exec mypy --strict --no-incremental --cache-dir /dev/null \"$0\""
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/typing_sample.py)
  set_tests_properties(python_mypy PROPERTIES ENVIRONMENT "MYPYPATH=${VKISO_PYTHON_BUILD_DIR}" TIMEOUT 300
                       SKIP_RETURN_CODE 77)
  # `python3 -m build` with this build's module, the wheel into a fresh venv,
  # and there the doctests and the whole suite, as python_tests runs it
  # (under ASan as well: the suite is then slower, hence its timeout).
  add_test(NAME python_wheel
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/wheel.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/wheel_test ${Python_EXECUTABLE})
  set_tests_properties(python_wheel PROPERTIES ENVIRONMENT "${VKISO_PYTEST_ENV}" TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
