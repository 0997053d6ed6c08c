cmake_minimum_required(VERSION 3.25)
project(brakelab VERSION 0.1.0 LANGUAGES CXX)

# docs/design.md §1: one project, one target per folder, dependencies point one way:
#   common <- controller, tire; controller, tire <- vehicle <- sim, plugin (Bullet);
#   sim <- regulation; sim, plugin, regulation <- config <- app
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

# Options (docs/embedding.md, "Use from your project"). Tests and benchmarks are on by default only when
# brakelab is the top-level project, not when a parent project add_subdirectory()s it.
# BRAKELAB_BUILD_TESTS / BRAKELAB_BUILD_BENCH are the old names: given on the command line they
# set the new ones (and are then dropped from the cache, so the new names stay in charge).
foreach(old_new IN ITEMS BUILD_TESTS:TESTS BUILD_BENCH:BENCH)
  string(REPLACE ":" ";" old_new ${old_new})
  list(GET old_new 0 old)
  list(GET old_new 1 new)
  if(DEFINED CACHE{BRAKELAB_${old}})
    set(BRAKELAB_${new} ${BRAKELAB_${old}} CACHE BOOL "" FORCE)
    unset(BRAKELAB_${old} CACHE)
  endif()
endforeach()
option(BRAKELAB_RENDER "Build render/ and brakelab-render (OSMesa, EGL, FFmpeg, FreeType)" ON)
option(BRAKELAB_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(BRAKELAB_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(BRAKELAB_SANITIZE "Build everything with ASan and UBSan" OFF)
option(BRAKELAB_FUZZ "Build the libFuzzer targets (clang; implies ASan and UBSan)" OFF)
# The install/consumer/.deb tests (tests/package/): a consumer cannot link ASan-instrumented
# static libraries without the sanitizer runtime, so they are disabled (reported, not failed)
# in sanitizer builds.
include(CMakeDependentOption)
cmake_dependent_option(BRAKELAB_PACKAGE_TESTS "Test the install, a consumer project and the .deb"
                       ON "BRAKELAB_TESTS;NOT BRAKELAB_SANITIZE;NOT BRAKELAB_FUZZ" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(BRAKELAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BRAKELAB_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  set(BRAKELAB_TESTS OFF)
  set(BRAKELAB_BENCH OFF)
endif()
if(BRAKELAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# docs/design.md §4: double precision only (cmake/brakelab_bullet.cmake checks it).
include(brakelab_bullet)
brakelab_find_bullet(REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
include(brakelab_install)
# Every #include in the tree is "brakelab/<folder>/<file>.h", as it is for a consumer of the
# installed package. In the build tree, <build>/include/brakelab is a link to the source root, so
# one spelling works in both places (docs/embedding.md, "Use from your project").
set(BRAKELAB_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${BRAKELAB_INCLUDE_DIR})
if(NOT IS_SYMLINK ${BRAKELAB_INCLUDE_DIR}/brakelab)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${BRAKELAB_INCLUDE_DIR}/brakelab SYMBOLIC)
endif()

add_subdirectory(common)
add_subdirectory(controller)
add_subdirectory(tire)
add_subdirectory(vehicle)
add_subdirectory(sim)
add_subdirectory(plugin)
add_subdirectory(regulation)
add_subdirectory(config)
include(brakelab_moved)  # the old header paths and target names, for one release
brakelab_install_moved_headers()
brakelab_old_target(core brakelabTargets brakelab_vehicle brakelab_sim)
brakelab_old_target(scenes brakelabScenesTargets brakelab_config)
if(BRAKELAB_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(app)
add_subdirectory(examples)

if(BRAKELAB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(BRAKELAB_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(BRAKELAB_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
# Python bindings (python/README.md): ON when top-level and pybind11 is found, OFF under sanitizers.
include(python/detect.cmake)
option(BRAKELAB_PYTHON "Build the brakelab Python module" ${BRAKELAB_PYTHON_DEFAULT})
if(BRAKELAB_PYTHON)
  add_subdirectory(python)
  if(BRAKELAB_TESTS)
    add_subdirectory(tests/python)
  endif()
endif()
# The CMake package: brakelabConfig.cmake (cmake/brakelabConfig.cmake.in) with a version file,
# the export sets of the folders (cmake/brakelab_install.cmake) and the Bullet check it repeats.
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/brakelabConfig.cmake.in
  ${PROJECT_BINARY_DIR}/brakelabConfig.cmake INSTALL_DESTINATION ${BRAKELAB_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/brakelabConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/brakelabConfig.cmake
              ${PROJECT_BINARY_DIR}/brakelabConfigVersion.cmake cmake/brakelab_bullet.cmake
        DESTINATION ${BRAKELAB_INSTALL_CMAKEDIR} COMPONENT dev)
brakelab_package_export(brakelabTargets brakelabTargets)
brakelab_package_export(brakelabScenesTargets brakelabScenesTargets)
if(BRAKELAB_RENDER)
  brakelab_package_export(brakelabRenderTargets brakelabRenderTargets)
endif()

# `cpack -G DEB`: two packages, brakelab (the two executables; its Depends from dpkg-shlibdeps)
# and brakelab-dev (headers, static libraries, the CMake package; Depends on what
# brakelabConfig.cmake re-finds). Everything brakelab builds is static, so neither package
# carries a shared library of its own.
# `cmake --install` and cpack install what is built and never build: building stays explicit
# (and a package test under ctest never relinks a binary another test is running).
# Only for brakelab itself: a parent project that add_subdirectory()s it keeps its own CPack.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
  set(CPACK_PACKAGE_NAME brakelab)
  set(CPACK_PACKAGE_VENDOR "brakelab")
  set(CPACK_PACKAGE_CONTACT "brakelab developers <brakelab@localhost>")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
      "ABS emergency braking on Bullet (double precision): the plug-in and its command-line tool")
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL runtime dev)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME brakelab)
  set(CPACK_DEBIAN_DEV_PACKAGE_NAME brakelab-dev)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
  find_program(BRAKELAB_DPKG_SHLIBDEPS dpkg-shlibdeps)
  if(BRAKELAB_DPKG_SHLIBDEPS)
    set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
  else()
    # Debian 12 names of what `brakelab` and `brakelab-render` load (ldd).
    set(runtime_depends "libbullet3.24, libtomlplusplus3, libstdc++6, libc6, libgcc-s1")
    if(BRAKELAB_RENDER)
      string(APPEND runtime_depends ", libosmesa6, libegl1, libavcodec59, libavformat59")
      string(APPEND runtime_depends ", libavutil57, libswscale6, libfreetype6")
    endif()
    set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "${runtime_depends}")
  endif()
  # What brakelabConfig.cmake needs; brakelab::render only loads when its -dev packages are there,
  # so they are recommended, not required.
  set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "brakelab (= ${PROJECT_VERSION}), libbullet-dev")
  string(APPEND CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
         ", libeigen3-dev, pkgconf | pkg-config, libtomlplusplus-dev")
  if(BRAKELAB_RENDER)
    set(CPACK_DEBIAN_DEV_PACKAGE_RECOMMENDS "libosmesa6-dev, libegl-dev, libavcodec-dev")
    string(APPEND CPACK_DEBIAN_DEV_PACKAGE_RECOMMENDS
           ", libavformat-dev, libavutil-dev, libswscale-dev, libfreetype-dev")
  endif()
  include(CPack)
endif()
