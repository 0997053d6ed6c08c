#!/usr/bin/env bash
# package.render_off_build: the tree configures and builds with -DBRAKELAB_RENDER=OFF while the
# render libraries are out of sight, as on a machine without them: pkg-config sees only
# bullet-float64 (no osmesa, egl or libav*) and find_package(Freetype) is disabled. The
# brakelab it builds links none of them, runs a scene to the same summary as this build's
# brakelab, and refuses `render` naming the missing brakelab-render.
# Usage: render_off_build_test.sh <cmake> <source dir> <this build's brakelab> <c++ compiler>
set -euo pipefail
cmake="$1" src="$2" full="$3" cxx="$4"
work="$(mktemp -d "${TMPDIR:-/tmp}/brakelab_render_off.XXXXXX")"
trap 'rm -rf "$work"' EXIT

mkdir "$work/pc"
ln -s "$(pkg-config --variable=pcfiledir bullet-float64)/bullet-float64.pc" "$work/pc/"
for m in osmesa egl libavcodec; do
  if PKG_CONFIG_LIBDIR="$work/pc" pkg-config --exists "$m"; then
    echo "the hidden pkg-config path still finds $m"; exit 1
  fi
done
PKG_CONFIG_LIBDIR="$work/pc" PKG_CONFIG_PATH="" "$cmake" -S "$src" -B "$work/build" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" -DBRAKELAB_RENDER=OFF \
  -DBRAKELAB_TESTS=OFF -DBRAKELAB_BENCH=OFF -DBRAKELAB_PYTHON=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_Freetype=ON >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; exit 1; }
if grep -qiE "^(BRAKELAB_OSMESA|BRAKELAB_EGL|BRAKELAB_FFMPEG)_FOUND|^FREETYPE_INCLUDE" \
     "$work/build/CMakeCache.txt"; then
  echo "a render dependency was looked up with BRAKELAB_RENDER=OFF"; exit 1
fi
"$cmake" --build "$work/build" -j2 --target brakelab >"$work/build.log" 2>&1 ||
  { tail -n 40 "$work/build.log"; exit 1; }
bin="$work/build/brakelab"

if ldd "$bin" | grep -iE "osmesa|libEGL|libGL|libav|libsw|freetype"; then
  echo "brakelab built with BRAKELAB_RENDER=OFF links a render library"; exit 1
fi

# The same physics: both builds' summaries of one scene agree in every metric (the wall time,
# the version and the file paths are the only lines allowed to differ).
scene="$src/scenes/locked_wheel.toml"
"$bin" run "$scene" --out "$work/off" >/dev/null
"$full" run "$scene" --out "$work/on" >/dev/null
strip() { grep -vE '"(wall_time_s|brakelab_version|scene|out)"' "$1"; }
diff <(strip "$work/off/summary.json") <(strip "$work/on/summary.json")
cmp "$work/off/trace.csv" "$work/on/trace.csv"

set +e
err="$("$bin" render "$scene" --out "$work/never" 2>&1 >/dev/null)"
rc=$?
set -e
[ "$rc" -ne 0 ] && grep -q "brakelab-render" <<<"$err" || { echo "render: exit $rc: $err"; exit 1; }
[ ! -e "$work/never" ] || { echo "render wrote $work/never"; exit 1; }
echo "BRAKELAB_RENDER=OFF without GL/FFmpeg/FreeType: built, $(ldd "$bin" | wc -l) shared" \
  "libraries, none of them render's; same summary and trace as the full build; render refused"
