# python/: the `brakelab` Python module (pybind11). python/README.md.
if(BRAKELAB_SANITIZE OR BRAKELAB_FUZZ)
  message(STATUS "brakelab: Python module skipped under the sanitizers (python/README.md)")
  return()
endif()
if(NOT pybind11_FOUND)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

# The static libraries end up inside a shared object: every one the module links, directly or
# through others, must be position-independent code.
function(brakelab_python_pic target)
  get_property(done GLOBAL PROPERTY BRAKELAB_PYTHON_PIC_DONE)
  if(target IN_LIST done OR NOT TARGET ${target})
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY BRAKELAB_PYTHON_PIC_DONE ${target})
  get_target_property(imported ${target} IMPORTED)
  if(imported)
    return()
  endif()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY")
    set_property(TARGET ${target} PROPERTY POSITION_INDEPENDENT_CODE ON)
  endif()
  foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(deps ${target} ${prop})
    if(deps)
      foreach(dep IN LISTS deps)
        brakelab_python_pic(${dep})
      endforeach()
    endif()
  endforeach()
endfunction()

# NO_EXTRAS: no LTO (the libraries are not LTO objects; it only adds link time) and no strip.
pybind11_add_module(brakelab_python MODULE NO_EXTRAS brakelab_module.cc simulation.cc)
target_link_libraries(brakelab_python PRIVATE brakelab_app)
brakelab_python_pic(brakelab_app)
set_target_properties(brakelab_python PROPERTIES
  OUTPUT_NAME brakelab
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# Installed into the prefix's own site-packages: Debian's python3 reads lib/python3/dist-packages
# (under /usr or /usr/local), other interpreters lib/pythonX.Y/site-packages.
if(Python_SITEARCH MATCHES "/dist-packages$")
  set(brakelab_python_dir lib/python3/dist-packages)
else()
  set(brakelab_python_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
endif()
set(BRAKELAB_PYTHON_INSTALL_DIR ${brakelab_python_dir} CACHE STRING
    "Where the brakelab module is installed, relative to the prefix")
install(TARGETS brakelab_python LIBRARY DESTINATION ${BRAKELAB_PYTHON_INSTALL_DIR})
