# Helpers that make one folder's library part of the installed CMake package (docs/embedding.md, "Use from
# your project"). Each folder keeps its own add_library(); this adds the brakelab:: alias, the
# headers as a FILE_SET and the install rules.
#
# Headers install to <prefix>/include/brakelab/<folder>/, so a consumer writes
# #include "brakelab/plugin/bullet_quarter_car.h", the same spelling the headers use for each
# other and the tree uses everywhere (the build tree links <build>/include/brakelab to the source).
include_guard(GLOBAL)
include(GNUInstallDirs)

set(BRAKELAB_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/brakelab)

# brakelab_package_library(<target> <name> [EXPORT <set>] [EXCLUDE <header>...])
#   <target> brakelab_<name>, exported and aliased as brakelab::<name>; its headers are the *.h
#   of the calling folder (not its sub-folders), minus EXCLUDE (internal headers).
function(brakelab_package_library target name)
  cmake_parse_arguments(P "" "EXPORT" "EXCLUDE" ${ARGN})
  if(NOT P_EXPORT)
    set(P_EXPORT brakelabTargets)
  endif()
  add_library(brakelab::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  # The headers are C++20 (std::span in sim/metrics.h, ...): consumers need it too.
  target_compile_features(${target} PUBLIC cxx_std_20)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  foreach(x IN LISTS P_EXCLUDE)
    list(REMOVE_ITEM headers ${CMAKE_CURRENT_SOURCE_DIR}/${x})
  endforeach()
  # Named through the build tree's brakelab/ link, so the file set's base (which CMake also puts
  # on the include path) is <build>/include and the old unprefixed spelling does not compile.
  list(TRANSFORM headers REPLACE "^${PROJECT_SOURCE_DIR}/" "${BRAKELAB_INCLUDE_DIR}/brakelab/")
  target_sources(${target} PUBLIC FILE_SET HEADERS BASE_DIRS ${BRAKELAB_INCLUDE_DIR} FILES ${headers})
  install(TARGETS ${target} EXPORT ${P_EXPORT}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime
          FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# brakelab_package_export(<set> <file>): installs one export set as <file>.cmake.
function(brakelab_package_export set file)
  install(EXPORT ${set} FILE ${file}.cmake NAMESPACE brakelab::
          DESTINATION ${BRAKELAB_INSTALL_CMAKEDIR} COMPONENT dev)
endfunction()
