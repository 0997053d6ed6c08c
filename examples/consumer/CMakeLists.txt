# A program of your own that uses installed brakelab (docs/embedding.md, "Use from your project"): configure
# with -DCMAKE_PREFIX_PATH=<brakelab's install prefix> (not needed for the .deb's /usr).
cmake_minimum_required(VERSION 3.25)
project(brakelab_consumer LANGUAGES CXX)

find_package(brakelab 0.1 CONFIG REQUIRED)

add_executable(consumer main.cc)
# brakelab::plugin brings brakelab::vehicle, ::tire, ::controller, ::common, Bullet (double) and
# Eigen; the run loops are brakelab::sim.
target_link_libraries(consumer PRIVATE brakelab::plugin)
