# tests/package/: the installed CMake package, a separate consumer project built against it and
# the Debian packages (docs/embedding.md, "Use from your project"). Each test installs into its own
# temporary directory. They need a complete build (`cmake --build`, as scripts/build does); they
# are disabled, so reported as not run, in sanitizer builds (BRAKELAB_PACKAGE_TESTS).
add_test(NAME package.consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER} ${BRAKELAB_RENDER})
add_test(NAME package.deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_CPACK_COMMAND} ${PROJECT_BINARY_DIR}
          ${PROJECT_VERSION} ${BRAKELAB_RENDER})
# The tree without render (BRAKELAB_RENDER=OFF) on a machine that lacks its libraries.
add_test(NAME package.render_off_build
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_off_build_test.sh ${CMAKE_COMMAND}
          ${PROJECT_SOURCE_DIR} $<TARGET_FILE:brakelab> ${CMAKE_CXX_COMPILER})
# The installed binary finds a regtest suite by name, outside the source tree.
add_test(NAME package.installed_suites
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_suites_test.sh ${CMAKE_COMMAND}
          ${PROJECT_BINARY_DIR})
set(package_tests package.consumer package.deb package.render_off_build package.installed_suites)
find_program(BRAKELAB_DPKG_DEB dpkg-deb)
if(NOT BRAKELAB_DPKG_DEB)
  set_tests_properties(package.deb PROPERTIES DISABLED TRUE)  # not a Debian system
endif()
set_tests_properties(${package_tests} PROPERTIES TIMEOUT 900)
if(NOT BRAKELAB_PACKAGE_TESTS)
  set_tests_properties(${package_tests} PROPERTIES DISABLED TRUE)
endif()

if(NOT BRAKELAB_RENDER)
  add_test(NAME package.brakelab_render_without_renderer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_off_test.sh $<TARGET_FILE:brakelab>
            ${PROJECT_SOURCE_DIR}/scenes/locked_wheel.toml)
endif()
