# The installed headers and targets that moved when plugin/core/ became vehicle/ and sim/,
# plugin/tire/ became tire/, the scene loader left scenes/ for config/ and ConfigError left
# controller/ for common/ (docs/embedding.md, "Moved headers and targets"). For one release the
# old spellings still work for a consumer of the installed package: each old header is installed
# as a one-line header that includes the new one, and the old targets are interface targets that
# link the new ones. In-tree code uses the new spellings only (tests/docs checks it).
include_guard(GLOBAL)

# old path, new path (under brakelab/)
set(BRAKELAB_MOVED_HEADERS
  controller/validate.h common/config_error.h
  plugin/core/text_format.h common/text_format.h
  plugin/tire/road.h tire/road.h
  plugin/tire/pacejka_tire.h tire/pacejka_tire.h
  plugin/tire/tabulated_tire.h tire/tabulated_tire.h
  plugin/tire/relaxation.h tire/relaxation.h
  plugin/tire/burckhardt_tire.h tire/burckhardt_tire.h
  plugin/tire/tire_model.h tire/tire_model.h
  plugin/core/analytic_plant.h vehicle/analytic_plant.h
  plugin/core/body_modes.h vehicle/body_modes.h
  plugin/core/brake_disturbance.h vehicle/brake_disturbance.h
  plugin/core/car_def.h vehicle/car_def.h
  plugin/core/double_track_plant.h vehicle/double_track_plant.h
  plugin/core/driver.h vehicle/driver.h
  plugin/core/powertrain.h vehicle/powertrain.h
  plugin/core/quarter_car_def.h vehicle/quarter_car_def.h
  plugin/core/steering.h vehicle/steering.h
  plugin/core/car_plant.h vehicle/car_plant.h
  plugin/core/car_state.h vehicle/car_state.h
  plugin/core/friction_brake.h vehicle/friction_brake.h
  plugin/core/plant.h vehicle/plant.h
  plugin/core/run.h sim/run.h
  plugin/core/car_run.h sim/car_run.h
  plugin/core/metrics.h sim/metrics.h
  plugin/core/session_step.h sim/session_step.h
  plugin/core/slip_metrics.h sim/slip_metrics.h
  scenes/scene_loader.h config/scene_loader.h
  scenes/key_reader.h config/key_reader.h
  scenes/sweep.h config/sweep.h
  scenes/registry.h config/registry.h
  scenes/scene.h config/scene.h)

# brakelab_install_moved_headers(): the forwarding headers, installed with the dev component.
function(brakelab_install_moved_headers)
  set(pairs ${BRAKELAB_MOVED_HEADERS})
  list(LENGTH pairs n)
  math(EXPR last "${n} - 1")
  foreach(i RANGE 0 ${last} 2)
    math(EXPR j "${i} + 1")
    list(GET pairs ${i} old)
    list(GET pairs ${j} new)
    set(out ${PROJECT_BINARY_DIR}/moved_headers/brakelab/${old})
    file(CONFIGURE OUTPUT ${out} CONTENT
"// brakelab/${old} moved to brakelab/${new}; this forwarding header goes in the next release.
#include \"brakelab/${new}\"
")
    get_filename_component(dir ${old} DIRECTORY)
    install(FILES ${out} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/brakelab/${dir} COMPONENT dev)
  endforeach()
endfunction()

# brakelab_old_target(<old name> <export set> <new target>...): brakelab::<old name>, an interface
# target that links the new ones, exported in <export set>.
function(brakelab_old_target name set)
  add_library(brakelab_${name} INTERFACE)
  target_link_libraries(brakelab_${name} INTERFACE ${ARGN})
  set_target_properties(brakelab_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(brakelab::${name} ALIAS brakelab_${name})
  install(TARGETS brakelab_${name} EXPORT ${set})
endfunction()
