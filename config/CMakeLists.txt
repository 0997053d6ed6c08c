# config/: the configuration layer. The scene format's loader and validator (the data, *.toml,
# are in scenes/), the sweep loader, the registries of controllers and tire models, and RunScene,
# which builds a scene's plant and runs it for every front end.
add_library(brakelab_config scene.cc scene_loader.cc sweep.cc registry.cc controller_basic.cc
  controller_absmc.cc controller_baselines.cc controller_rule_based.cc controller_plugin.cc
  tire_models.cc tire_pacejka.cc scene_session.cc regtest_suite.cc)
target_include_directories(brakelab_config PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_config PUBLIC brakelab_plugin brakelab_sim brakelab_regulation
  PRIVATE tomlplusplus::tomlplusplus
  ${CMAKE_DL_LIBS})  # dlopen: controller.type = "plugin" (config/controller_plugin.cc)
# Its own export set: brakelabConfig.cmake loads it only when tomlplusplus is found.
brakelab_package_library(brakelab_config config EXPORT brakelabScenesTargets)
