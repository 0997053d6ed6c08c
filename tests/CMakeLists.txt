# tests/: GoogleTest suites mirroring the source folders; testdata/ beside them.
include(GoogleTest)
function(brakelab_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BRAKELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BRAKELAB_BINARY="$<TARGET_FILE:brakelab>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(controller)
add_subdirectory(tire)
add_subdirectory(core)
add_subdirectory(plugin)
add_subdirectory(scenes)
add_subdirectory(app)
add_subdirectory(render)
