# regulation/: the arithmetic of the regulation tests (ECE R13-H Annex 6's adhesion utilisation,
# the pass criteria). No I/O and no runs: app/regtest_command.cc runs the procedures.
add_library(brakelab_regulation adhesion.cc criteria.cc sine_with_dwell.cc step_steer.cc)
target_include_directories(brakelab_regulation PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
target_link_libraries(brakelab_regulation PUBLIC brakelab_sim brakelab_common)
brakelab_package_library(brakelab_regulation regulation)
