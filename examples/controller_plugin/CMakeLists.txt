# examples/controller_plugin/: a PID on slip in plain C, loaded by `controller.type = "plugin"`.
# Built here so it keeps compiling against controller/controller_plugin.h; the tests load it.
enable_language(C)
add_library(pid_plugin MODULE pid_plugin.c)
# ISO C99 (no GNU extensions): also -ffp-contract=off, as the C++ side's ISO C++20, so the
# plug-in's arithmetic rounds as the built-in pid's does (the bit-for-bit test relies on it).
set_target_properties(pid_plugin PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF PREFIX "lib")
target_include_directories(pid_plugin PRIVATE ${BRAKELAB_INCLUDE_DIR})
target_link_libraries(pid_plugin PRIVATE m)
