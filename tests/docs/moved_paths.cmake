# docs.moved_paths: no source, script or doc of the tree includes or names a header by a path that
# cmake/brakelab_moved.cmake lists as moved (those paths exist only in the installed package, as
# forwarding headers for one release). Usage: cmake -DSOURCE_DIR=<root> -P moved_paths.cmake
include(${SOURCE_DIR}/cmake/brakelab_moved.cmake)
set(files README.md)
foreach(dir common controller tire vehicle sim plugin config scenes render app python bench
            examples tests scripts docs)
  file(GLOB_RECURSE in LIST_DIRECTORIES false RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/${dir}/*.h
       ${SOURCE_DIR}/${dir}/*.cc ${SOURCE_DIR}/${dir}/*.c ${SOURCE_DIR}/${dir}/*.py
       ${SOURCE_DIR}/${dir}/*.md)
  list(APPEND files ${in})
endforeach()
list(REMOVE_ITEM files docs/embedding.md)  # the page that tells of the move
set(old_paths "")
list(LENGTH BRAKELAB_MOVED_HEADERS n)
math(EXPR last "${n} - 1")
foreach(i RANGE 0 ${last} 2)
  list(GET BRAKELAB_MOVED_HEADERS ${i} old)
  list(APPEND old_paths ${old})
endforeach()
list(JOIN old_paths "|" alternatives)
string(REPLACE "." "\\." alternatives "${alternatives}")
set(found 0)
foreach(f IN LISTS files)
  file(STRINGS ${SOURCE_DIR}/${f} hits REGEX "(^|[^a-z_/]|brakelab/)(${alternatives})")
  foreach(h IN LISTS hits)
    message("${f}: names a moved path: ${h}")
    math(EXPR found "${found} + 1")
  endforeach()
endforeach()
if(found GREATER 0)
  message(FATAL_ERROR "${found} line(s) name a moved header; use the new path (cmake/brakelab_moved.cmake)")
endif()
