brakelab_test(config_test SOURCES scene_loader_test.cc scene_session_test.cc
  regtest_suite_test.cc paper_scene_test.cc sweep_test.cc robustness_test.cc
  car_robustness_test.cc car_step_control_test.cc registry_test.cc controller_plugin_test.cc
  ecu_scene_test.cc identified_reference_test.cc ecu_envelope_test.cc hydraulic_scene_test.cc
  driving_scene_test.cc esc_scene_test.cc split_mu_yield_test.cc
  LIBS brakelab_config)

# Tiny C plug-ins for the loader's refusals and a crash (tests/config/plugins/).
enable_language(C)
foreach(p wrong_abi_plugin no_symbol_plugin crash_plugin misbehave_plugin)
  add_library(test_${p} MODULE plugins/${p}.c)
  set_target_properties(test_${p} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  target_include_directories(test_${p} PRIVATE ${BRAKELAB_INCLUDE_DIR})
endforeach()
add_dependencies(config_test pid_plugin test_wrong_abi_plugin test_no_symbol_plugin
  test_crash_plugin test_misbehave_plugin)
target_compile_definitions(config_test PRIVATE
  BRAKELAB_PID_PLUGIN="$<TARGET_FILE:pid_plugin>"
  BRAKELAB_WRONG_ABI_PLUGIN="$<TARGET_FILE:test_wrong_abi_plugin>"
  BRAKELAB_NO_SYMBOL_PLUGIN="$<TARGET_FILE:test_no_symbol_plugin>"
  BRAKELAB_CRASH_PLUGIN="$<TARGET_FILE:test_crash_plugin>"
  BRAKELAB_MISBEHAVE_PLUGIN="$<TARGET_FILE:test_misbehave_plugin>"
  BRAKELAB_C_COMPILER="${CMAKE_C_COMPILER}")  # builds README.md's C plug-in example
