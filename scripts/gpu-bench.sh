#!/usr/bin/env bash
# Builds, checks and times vkao on any machine with a Vulkan device (a GPU with its vendor's
# driver, NVIDIA's included, or lavapipe), and leaves every figure in one folder:
#
#   scripts/gpu-bench.sh [OUT]          # OUT defaults to gpu-results/
#   VKAO_DEVICE=4090 scripts/gpu-bench.sh  # pick a device by a part of its name
#   FRAMES=3 WARMUP=1 SIZES=64x36 ACC_SIZES=64x36 PATH_FRAMES=2 scripts/gpu-bench.sh /tmp/smoke
#                                       # a quick smoke run
#
# 1. builds the release binary;
# 2. checks: the whole test suite when the Khronos validation layer is installed (every
#    Vulkan test runs under it), and always one validated render of the default scene;
# 3. times: `vkao timing` at 640x360, 1280x720 and 1920x1080 (every method, tiled and direct
#    fetch, two workgroup shapes, both floors, radius and preset scaling), and at 320x180,
#    the size of the XeGTAO comparison in BENCHMARKS.md;
# 4. measures what temporal accumulation costs against the gtao medium kernel, in alternating
#    frames of one run (`vkao bench --path`, its "What accumulation costs" table), on the
#    courtyard at 320x180 and 1280x720 and on Debian's assimp-testmodels Wuson and
#    2CylinderEngine where installed (ACC_SIZES and PATH_FRAMES shorten it);
# 5. measures every method over the built-in scene set (`vkao bench --set builtin`: error
#    against the reference and GPU time per configuration; SET_SPP rays, 256 unless set);
# 6. writes device.txt (vulkaninfo's summary when it is installed) and summary.txt.
#
# Nothing here needs network access after the build's crates are fetched.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-gpu-results}
mkdir -p "$out"
device_args=()
if [ -n "${VKAO_DEVICE:-}" ]; then device_args=(--device "$VKAO_DEVICE"); fi

# The lab's binary: `vkao` is the lab crate, beside the library that builds by default.
cargo build --release -p vkao-lab
vkao=target/release/vkao

if command -v vulkaninfo >/dev/null 2>&1; then
  vulkaninfo --summary >"$out/device.txt" 2>&1 || true
fi

# Checks.
if ls /usr/share/vulkan/explicit_layer.d/*validation* >/dev/null 2>&1 \
   || ls /etc/vulkan/explicit_layer.d/*validation* >/dev/null 2>&1; then
  cargo test --release --workspace 2>&1 | tee "$out/tests.txt"
else
  echo "no Khronos validation layer here: the test suite is skipped, the validated render below still runs" \
    | tee "$out/tests.txt"
fi
"$vkao" render --validate "${device_args[@]}" --out "$out/render" | tee "$out/render.txt"

# Timing: enough frames for stable medians on a GPU, where one frame takes microseconds.
frames=${FRAMES:-100}
warmup=${WARMUP:-20}
sizes=${SIZES:-640x360,1280x720,1920x1080}
"$vkao" timing "${device_args[@]}" --sizes "$sizes" --frames "$frames" --warmup "$warmup" \
  --out "$out/timing" | tee "$out/timing.txt"
"$vkao" timing "${device_args[@]}" --sizes 320x180 --frames "$frames" --warmup "$warmup" \
  --out "$out/timing-320x180" | tee "$out/timing-320x180.txt"

# Accumulation's cost: a still camera (the reference is then cast once per view and cached),
# gtao medium's row of each bench.md's last table.
path_frames=${PATH_FRAMES:-32}
accumulation() {
  local name=$1 size=$2
  shift 2
  "$vkao" bench "${device_args[@]}" "$@" --width "${size%x*}" --height "${size#*x}" \
    --path orbit:0 --frames "$path_frames" --temporal 16 --spp 16 --out "$out/accumulation-$name-$size" \
    >"$out/accumulation-$name-$size.txt"
  # gtao's row of the last table (the bench's tables before it have gtao rows too).
  local row
  row=$(awk '/^## What accumulation costs/ { cost = 1 } cost && /^\| gtao \|/ { print; exit }' \
    "$out/accumulation-$name-$size/bench.md")
  if [ -z "$row" ]; then
    echo "no accumulation cost row for $name $size" >&2
    return 1
  fi
  echo "$name $size: $row"
}
models=/usr/share/assimp/models
acc_list=${ACC_SIZES:-320x180,1280x720}
IFS=, read -ra acc_sizes <<<"${acc_list// /}"
{
  for size in "${acc_sizes[@]}"; do accumulation courtyard "$size"; done
  if [ -f "$models/OBJ/WusonOBJ.obj" ]; then
    accumulation wuson "${acc_sizes[0]}" --scene "$models/OBJ/WusonOBJ.obj"
  fi
  engine=$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb
  if [ -f "$engine" ]; then accumulation engine "${acc_sizes[0]}" --scene "$engine" --reverse-z; fi
} | tee "$out/accumulation.txt"

# Every method over the built-in set (the reference is cast on the CPU, once per scene, cached).
"$vkao" bench --set builtin "${device_args[@]}" --frames "$frames" --warmup "$warmup" \
  --spp "${SET_SPP:-256}" --out "$out/set-builtin" | tee "$out/set-builtin.txt"

{
  echo "vkao $(git rev-parse --short HEAD 2>/dev/null || echo '?') on $(uname -n), $(date -u +%F)"
  head -n 1 "$out/timing.txt"
  echo "files: $out/timing/timing.json, $out/timing/timing.png, $out/timing-320x180/timing.json, $out/set-builtin/set.md"
  echo "accumulation (gtao: kernel with / without, accumulating pass, denoise with, denoise without, AO with, AO without, added to the denoise, net; ms and shares of the kernel):"
  cat "$out/accumulation.txt"
} | tee "$out/summary.txt"
