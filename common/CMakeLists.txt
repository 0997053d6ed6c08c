# common/: what every folder may use: ConfigError and the checks of the validating factories, and
# the locale-free shortest round-trip number text. No Bullet, no I/O (docs/design.md §1).
add_library(brakelab_common text_format.cc)
target_include_directories(brakelab_common PUBLIC $<BUILD_INTERFACE:${BRAKELAB_INCLUDE_DIR}>)
brakelab_package_library(brakelab_common common)
