# tests/docs/: the docs' generated tables of results (scripts/doc_numbers) against fresh runs of
# the scenes they quote. Fails, printing the difference, when a table no longer matches the run
# at the precision it prints; `scripts/doc_numbers` rewrites them. Release builds only: a
# sanitizer build's runs are slow, and the tables quote the Release binary.
# The moved header paths (cmake/brakelab_moved.cmake) appear nowhere in the tree: a quick text
# check, in every build.
add_test(NAME docs.moved_paths
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P
          ${CMAKE_CURRENT_SOURCE_DIR}/moved_paths.cmake)
if(BRAKELAB_SANITIZE OR BRAKELAB_FUZZ)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND)
  return()
endif()
add_test(NAME docs.numbers
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/doc_numbers --check
          --brakelab $<TARGET_FILE:brakelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.numbers PROPERTIES TIMEOUT 300)
