brakelab_test(render_test SOURCES render_test.cc LIBS brakelab_app)
target_include_directories(render_test PRIVATE ${PROJECT_SOURCE_DIR})
