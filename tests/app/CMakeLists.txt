set(app_filter "")
if(NOT BRAKELAB_RENDER)
  # No brakelab-render to hand `render` over to; tests/package/ checks what `brakelab render`
  # says instead (package.brakelab_render_without_renderer).
  set(app_filter TEST_FILTER
    "-BrakelabBinary.HandsRenderToBrakelabRenderWithTheSameArguments:RenderSignals.*")
endif()
brakelab_test(app_test SOURCES run_command_test.cc sweep_command_test.cc parallel_runs_test.cc
  out_dir_test.cc car_runs_test.cc controller_plugin_runs_test.cc regtest_test.cc
  trace_stream_test.cc trace_npy_test.cc plugin_misbehaviour_test.cc render_signals_test.cc
  worker_pool_test.cc
  LIBS brakelab_app ${app_filter})
add_dependencies(app_test brakelab pid_plugin test_crash_plugin test_misbehave_plugin)
if(BRAKELAB_RENDER)
  add_dependencies(app_test brakelab-render)
endif()
target_compile_definitions(app_test PRIVATE
  BRAKELAB_PID_PLUGIN="$<TARGET_FILE:pid_plugin>"
  BRAKELAB_CRASH_PLUGIN="$<TARGET_FILE:test_crash_plugin>"
  BRAKELAB_MISBEHAVE_PLUGIN="$<TARGET_FILE:test_misbehave_plugin>")

# trace.npy loaded by NumPy itself, where an interpreter with numpy was found (python/detect.cmake).
if(Python_EXECUTABLE)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy"
                  RESULT_VARIABLE brakelab_numpy_rc OUTPUT_QUIET ERROR_QUIET)
  if(brakelab_numpy_rc EQUAL 0)
    add_test(NAME app.trace_npy_loads_in_numpy
      COMMAND "${Python_EXECUTABLE}" ${CMAKE_CURRENT_SOURCE_DIR}/trace_npy_numpy.py
              $<TARGET_FILE:brakelab> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/trace_npy)
    set_tests_properties(app.trace_npy_loads_in_numpy PROPERTIES TIMEOUT 300)
  endif()
endif()
