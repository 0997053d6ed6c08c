# docs.moved_paths: no source, script, scene, build file or doc of the tree names a header by a
# path that cmake/brakelab_moved.cmake lists as moved (those paths exist only in the installed
# package, as forwarding headers for one release). Usage: cmake -DSOURCE_DIR=<root> -P THIS
include(${SOURCE_DIR}/cmake/brakelab_moved.cmake)
set(files README.md CMakeLists.txt)
foreach(dir common controller tire vehicle sim plugin regulation config scenes render app python
            bench examples tests scripts docs cmake)
  file(GLOB_RECURSE in LIST_DIRECTORIES false RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/${dir}/*)
  list(APPEND files ${in})
endforeach()
# Text files only, and not the two that name the old paths on purpose: the table of moves and
# the page that tells of them (tests/package/consumer_test.sh checks the installed forwarding).
list(FILTER files EXCLUDE REGEX "\\.(png|jpg|mp4|npy|ttf|so|a|o)$")
list(FILTER files EXCLUDE REGEX "(^|/)(__pycache__|testdata)/")
list(REMOVE_ITEM files cmake/brakelab_moved.cmake docs/embedding.md
     tests/package/consumer_test.sh)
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
