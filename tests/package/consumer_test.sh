#!/usr/bin/env bash
# package.consumer: installs this build tree into a fresh prefix, checks the layout, configures
# and builds examples/consumer/ (a separate CMake project) against that prefix only, and runs it.
# Usage: consumer_test.sh <cmake> <build dir> <source dir> <c++ compiler> <render built: ON|OFF>
set -euo pipefail
cmake="$1" build="$2" src="$3" cxx="$4" render="$5"
work="$(mktemp -d "${TMPDIR:-/tmp}/brakelab_consumer.XXXXXX")"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log"

# The layout the README promises, both include forms, and the render parts only when built.
fail=0
expect() { if [ ! -e "$prefix/$1" ]; then echo "missing in the install: $1"; fail=1; fi; }
refuse() { if [ -e "$prefix/$1" ]; then echo "should not be installed: $1"; fail=1; fi; }
expect bin/brakelab
expect include/brakelab/plugin/bullet_quarter_car.h
expect include/brakelab/plugin/bullet_car.h
expect include/brakelab/sim/run.h
expect include/brakelab/tire/road.h
expect include/brakelab/controller/control_loop.h
expect include/brakelab/config/scene_loader.h
# The old paths forward to the new ones for one release (cmake/brakelab_moved.cmake).
expect include/brakelab/plugin/core/run.h
expect include/brakelab/scenes/scene_loader.h
grep -q "brakelab/sim/run.h" "$prefix/include/brakelab/plugin/core/run.h" || { echo "plugin/core/run.h does not forward"; fail=1; }
expect lib/cmake/brakelab/brakelabConfig.cmake
expect lib/cmake/brakelab/brakelabConfigVersion.cmake
expect lib/libbrakelab_plugin.a
refuse include/brakelab/render/gl_api.h
if [ "$render" = ON ]; then
  expect bin/brakelab-render
  expect lib/libbrakelab_render.a
  expect include/brakelab/render/renderer.h
else
  refuse bin/brakelab-render
  refuse lib/cmake/brakelab/brakelabRenderTargets.cmake
fi
[ "$fail" -eq 0 ] || exit 1
"$prefix/bin/brakelab" --version

# Only this prefix: brakelab_DIR pins the package, and nothing is searched in the system's.
"$cmake" -S "$src/examples/consumer" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" \
  -Dbrakelab_DIR:PATH="$prefix/lib/cmake/brakelab" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
if ! grep -q "^brakelab_DIR:PATH=$prefix/lib/cmake/brakelab$" "$work/build/CMakeCache.txt"; then
  echo "consumer did not use the test prefix:"
  grep brakelab_DIR "$work/build/CMakeCache.txt"
  exit 1
fi
"$cmake" --build "$work/build" -j2 >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/build/consumer"

# The same project against a single-precision Bullet (the Debian .pc without its
# -DBT_USE_DOUBLE_PRECISION, found first): brakelabConfig.cmake must refuse it, since the installed
# libraries were compiled with btScalar = double.
mkdir "$work/pc"
sed 's/-DBT_USE_DOUBLE_PRECISION//' "$(pkg-config --variable=pcfiledir bullet-float64)/bullet-float64.pc" \
  >"$work/pc/bullet-float64.pc"
if PKG_CONFIG_PATH="$work/pc" "$cmake" -S "$src/examples/consumer" -B "$work/build-float" \
     -DCMAKE_CXX_COMPILER="$cxx" -Dbrakelab_DIR:PATH="$prefix/lib/cmake/brakelab" \
     >"$work/float.log" 2>&1; then
  echo "a single-precision Bullet was accepted"; exit 1
fi
grep -q "double precision" "$work/float.log" || { cat "$work/float.log"; exit 1; }
echo "single-precision Bullet refused: $(grep -m1 -o 'brakelab needs Bullet in double precision[^.]*' "$work/float.log" || true)"
