#!/usr/bin/env bash
# Builds the Debian package with cpack, checks its declared run-time dependencies, and
# runs the strnav it holds (unpacked with dpkg-deb into a scratch folder, outside the
# source tree) on its own shipped data.
set -euo pipefail
build_dir="$1"; scratch="$2"
rm -rf "$scratch"; mkdir -p "$scratch"
(cd "$build_dir" && cpack -G DEB -B "$scratch/cpack" > "$scratch/cpack.log" 2>&1) ||
  { tail -20 "$scratch/cpack.log"; exit 1; }
deb=$(ls "$scratch"/cpack/*.deb)
echo "package: $(basename "$deb") ($(du -h "$deb" | cut -f1))"
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
# Ceres is linked statically (Debian's CMake target is libceres.a): its own run-time
# libraries (glog, CHOLMOD) are the dependencies.
for lib in coinor-libipopt libnlopt libopencv-imgproc libpng16 libnetpbm libyaml-cpp \
           librosbag-storage libpcl-io libgoogle-glog libcholmod; do
  grep -q "$lib" <<<"$depends" || { echo "FAIL: Depends lacks $lib"; exit 1; }
done
dpkg-deb -x "$deb" "$scratch/root"
test -f "$scratch/root/usr/share/strnav/maps/demo.yaml"
cd "$scratch"
unset STRNAV_DATA_DIR
"$scratch/root/usr/bin/strnav" plan --map "$scratch/root/usr/share/strnav/maps/demo.yaml" \
  --start 1,1 --goal 8,6 --json plan.json
grep -q '"length_m"' plan.json
"$scratch/root/usr/bin/strnav" config check vehicle \
  "$scratch/root/usr/share/strnav/configs/vehicle.yaml"
