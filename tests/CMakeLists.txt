# tests/: GoogleTest suites mirroring the source folders; testdata/ beside them.
include(GoogleTest)
function(brakelab_test name)
  cmake_parse_arguments(T "" "TEST_FILTER" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BRAKELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BRAKELAB_INCLUDE_DIR="${BRAKELAB_INCLUDE_DIR}"
    BRAKELAB_BINARY="$<TARGET_FILE:brakelab>")
  set(filter "")
  if(T_TEST_FILTER)
    set(filter TEST_FILTER ${T_TEST_FILTER})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 ${filter} PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(controller)
add_subdirectory(tire)
add_subdirectory(vehicle)
add_subdirectory(sim)
add_subdirectory(plugin)
add_subdirectory(config)
add_subdirectory(app)
if(BRAKELAB_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(package)
add_subdirectory(docs)
