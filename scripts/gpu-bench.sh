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
# 6. where XeGTAO's harness is at hand (XEGTAO_HARNESS=DIR, built outside this repository as
#    docs/bench/xegtao.md says: DIR holds xegtao_bench, spv/ and exr2ndc.py), times XeGTAO
#    High's four passes beside vkao's gtao over the same courtyard depth in alternating
#    rounds (XEGTAO_ROUNDS, 5 unless set) at 320x180 and 1280x720, and counts every pass of
#    both per pixel with `vkao count-ops` (xegtao/); the harness runs on the first Vulkan
#    device it finds;
# 7. writes device.txt (vulkaninfo's summary when it is installed) and summary.txt.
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

# Beside XeGTAO, over the same depth buffer.
if [ -n "${XEGTAO_HARNESS:-}" ]; then
  harness=$XEGTAO_HARNESS
  x="$out/xegtao"
  mkdir -p "$x"
  classes="basic transcendental image-reads image-writes image-read-bytes image-write-bytes
    shared-reads shared-writes"
  passes="CSGenerateNormals CSPrefilterDepths16x16 CSGTAOHigh CSDenoiseLastPass"
  # The texel size of each of XeGTAO's images, by binding (its HLSL textures declare no
  # format; the count images are 32-bit): depth and normals 4 bytes, the Hilbert table 2,
  # the AO term and the edges 1 (docs/bench/xegtao.md).
  texel_bytes() {
    case $1 in
      CSGenerateNormals) echo 0.0=4 0.10=4 ;;
      CSPrefilterDepths16x16) echo 0.0=4 0.10=4 0.11=4 0.12=4 0.13=4 0.14=4 ;;
      CSGTAOHigh) echo 0.0=4 0.1=4 0.5=2 0.10=1 0.11=1 ;;
      CSDenoiseLastPass) echo 0.0=1 0.1=1 0.10=1 ;;
    esac
  }
  for c in $classes; do
    mkdir -p "$x/count/$c"
    for e in $passes; do
      sizes=()
      for t in $(texel_bytes "$e"); do sizes+=(--texel-bytes "$t"); done
      "$vkao" count-ops --class "$c" "${sizes[@]}" "$harness/spv/$e.spv" \
        --out "$x/count/$c/$e.spv" >/dev/null
    done
    "$vkao" count-ops --class "$c" spirv/denoise.comp.WEIGHTED.spv --out "$x/count/$c/vkao-denoise.spv" >/dev/null
  done
  : >"$x/results.txt"
  for size in ${XEGTAO_SIZES:-320x180 1280x720}; do
    w=${size%x*} h=${size#*x}
    "$vkao" render "${device_args[@]}" --scene builtin:courtyard --width "$w" --height "$h" \
      --guard-band 0 --method none --out "$x/depth-$size" >/dev/null
    python3 "$harness/exr2ndc.py" "$x/depth-$size/depth.exr" "$x/depth-$size" >/dev/null
    for round in $(seq 1 "${XEGTAO_ROUNDS:-5}"); do
      # Each side names its device: the harness takes the first one, vkao VKAO_DEVICE's.
      XEGTAO_SPV="$harness/spv" "$harness/xegtao_bench" "$w" "$h" "$x/depth-$size.f32" "$frames" \
        | grep -E '^(device|RESULT)' | sed "s/^/xegtao round $round /" >>"$x/results.txt"
      "$vkao" render "${device_args[@]}" --scene builtin:courtyard --width "$w" --height "$h" \
        --method gtao --frames "$frames" --out "$x/vkao-$size" \
        | awk -v r="$round" -v s="$size" '$1=="device:"{dev=$0} $1=="gtao"{k=$2} $1=="gtao.denoise"{d=$2}
            END{print "vkao round " r " " dev; print "vkao round " r " RESULT size=" s " kernel=" k " denoise=" d}' \
        >>"$x/results.txt"
    done
    for c in $classes; do
      XEGTAO_SPV="$harness/spv" XEGTAO_COUNT="$x/count/$c" "$harness/xegtao_bench" "$w" "$h" \
        "$x/depth-$size.f32" | grep '^COUNT' | sed "s/^/$c /"
      for shared in 0 1; do
        VKAO_DENOISE="$x/count/$c/vkao-denoise.spv" VKAO_SHARED=$shared "$harness/xegtao_bench" \
          "$w" "$h" "$x/depth-$size.lin.f32" | grep '^COUNT' | sed "s/^/$c /"
      done
    done >>"$x/counts.txt"
  done
  cat "$x/results.txt" "$x/counts.txt"
fi

{
  echo "vkao $(git rev-parse --short HEAD 2>/dev/null || echo '?') on $(uname -n), $(date -u +%F)"
  head -n 1 "$out/timing.txt"
  echo "files: $out/timing/timing.json, $out/timing/timing.png, $out/timing-320x180/timing.json, $out/set-builtin/set.md"
  if [ -n "${XEGTAO_HARNESS:-}" ]; then echo "beside XeGTAO: $out/xegtao/results.txt, $out/xegtao/counts.txt"; fi
  echo "accumulation (gtao: kernel with / without, accumulating pass, denoise with, denoise without, AO with, AO without, added to the denoise, net; ms and shares of the kernel):"
  cat "$out/accumulation.txt"
} | tee "$out/summary.txt"
