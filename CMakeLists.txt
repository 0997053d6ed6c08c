cmake_minimum_required(VERSION 3.25)
project(brakelab VERSION 0.1.0 LANGUAGES CXX)

# DESIGN §1: one project, one target per folder, dependencies point one way:
#   controller <- plugin/tire <- plugin/core <- plugin (Bullet) <- scenes <- app
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(BRAKELAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BRAKELAB_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(BRAKELAB_SANITIZE "Build everything with ASan and UBSan" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(BRAKELAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
# DESIGN §4: double precision only. bullet-float64 defines BT_USE_DOUBLE_PRECISION.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(controller)
add_subdirectory(plugin/tire)
add_subdirectory(plugin/core)
add_subdirectory(plugin)
add_subdirectory(scenes)
add_subdirectory(app)
add_subdirectory(examples)

if(BRAKELAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(BRAKELAB_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
