#!/bin/bash
# The hardware run: every GPU measurement of BENCHMARKS.md in one bounded script on a machine
# with an NVIDIA GPU. The steps, most needed first, each under its own time limit and skipped
# when too little of LIMIT_SECONDS is left:
#   cufft              benches/cufft.py: cuFFT's time for the inverse 2D FFTs of every bench
#                      configuration (CuPy)
#   bench              the GPU bench on the key configurations (4×64², 3×256², 4×512², 4×1024²
#                      all + foam with their radix-2, round-robin and step-span rows, and the
#                      quality levels), 100 timed steps, cuFFT merged into its report when the cufft
#                      step succeeded
#   frame_*            the demo's frame times at 1920×1080, 200 frames: low, ultra, no ocean
#   ultra_1 … ultra_20 20 consecutive short demo runs at ultra, 10 frames at 1280×720 each (every
#                      one must start, render and exit)
#   baseline           the GPU bench of another build on the same configurations, to compare
#                      with (only when packed)
#   frame_*            the demo at medium and high
#   trace_*            Chrome traces of the demo's frame (the `profile` feature) at ultra and low
#   cpu_bench          the CPU bench's `OceanWaves` frame queries at each level
#
# Pack first, on the build machine, from the repository root (release builds, stripped, each
# compressed with `xz -9e`), into .bins/:
#   bench          `cargo bench --bench gpu --no-run` (the binary under target/release/deps)
#   bench_baseline optional: the same bench built from the commit to compare with
#   demo           `cargo build --release --example demo`
#   demo_profile   the same with `--features profile` (its own target directory, so that the
#                  other builds are not rebuilt)
#   cpu_bench      `cargo bench --bench cpu --no-run`
#   build_dir      not compressed: the absolute path of the checkout the binaries were built in
#                  (`pwd > .bins/build_dir`)
# and the Vulkan loader's .debs into .gl/. Keep both directories out of git (list them in
# .git/info/exclude). Then copy the checkout with .bins/ and .gl/ to the GPU machine, set OUT to
# an empty directory for the results, and run `bash benches/device_run.sh LIMIT_SECONDS`
# (default 280) from the repository root. Results: $OUT/results.tgz (r/: every step's log,
# r/times.txt, the cuFFT CSV, the benches' output directories bench/ and baseline/, the machine's
# nvidia-smi, nproc and lscpu), $OUT/trace_*.json.xz (summarise one with
# `cargo run -p bevy_ocean_dev --bin trace_summary -- TRACE.json`) and $OUT/demo_ultra.png.
set -u
: "${OUT:?set OUT to an empty directory for the results}"
L=${1:-280}
S=$(date +%s); el() { echo $(( $(date +%s) - S )); }
left() { echo $(( L - 20 - $(el) )); }
# step LIMIT NAME CMD...: runs CMD under a timeout of LIMIT s (at most what is left), its output
# in $R/NAME.log.
step() {
  local t=$1 name=$2; shift 2
  local l=$(left); (( l < t )) && t=$l
  (( t >= 5 )) || { log "skipped $name: time"; return; }
  timeout $t "$@" > $R/$name.log 2>&1; log "$name rc $?"
}
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
B=.bins; for f in $B/*.xz; do xz -d -f -T4 "$f" & done; wait; chmod +x $B/*
# The binaries look for the crate's files at the checkout they were built in
# (CARGO_MANIFEST_DIR): that path must lead here.
D=$(cat $B/build_dir 2>/dev/null)
[ -n "$D" ] && { [ -e "$D" ] || { mkdir -p "$(dirname "$D")" && ln -s "$PWD" "$D"; }; }
# Logs in $R, screenshots and traces in the scratch directory $T.
R=$OUT/r; T=$(mktemp -d); mkdir -p $R; log() { echo "$(el)s $*" | tee -a $R/times.txt; }
nvidia-smi > $R/nvidia-smi.txt 2>&1; nproc > $R/nproc.txt; lscpu > $R/lscpu.txt
export RUST_LOG=warn,bevy_ocean=info PYTHONUNBUFFERED=1
log start
KEY="4x64² all+foam,3x256² all+foam,4x512² all+foam,4x1024² all+foam,level"
step 30 cufft python3 benches/cufft.py --out $R/cufft.csv
# The bench refuses a --cufft file that is not there: merged only when the cufft step wrote it.
cufft=(); [ -s $R/cufft.csv ] && cufft=(--cufft $R/cufft.csv)
step 80 bench $B/bench --only "$KEY" --steps 100 --out $R/bench ${cufft[@]+"${cufft[@]}"}
for run in low ultra no_ocean; do
  arg="--quality $run"; [ $run = no_ocean ] && arg=--no-ocean
  step 12 frame_$run $B/demo --frames 200 --screenshot $T/a_$run.png --size 1920x1080 $arg
done
for i in $(seq 1 20); do step 8 ultra_$i $B/demo --frames 10 --screenshot $T/u.png --size 1280x720 --quality ultra; done
if [ -x $B/bench_baseline ]; then
  step 45 baseline $B/bench_baseline --only "$KEY" --steps 100 --out $R/baseline
else
  log "skipped baseline: not packed"
fi
for run in medium high; do step 12 frame_$run $B/demo --frames 200 --screenshot $T/a_$run.png --size 1920x1080 --quality $run; done
for run in ultra low; do
  TRACE_CHROME=$T/trace_$run.json RUST_LOG=warn step 12 trace_$run $B/demo_profile --frames 60 --screenshot $T/t.png --size 1920x1080 --quality $run
done
step 30 cpu_bench $B/cpu_bench OceanWaves --bench --warm-up-time 1 --measurement-time 2
ls -la $T/trace_*.json > $R/traces.txt 2>&1
for t in $T/trace_*.json; do [ -f $t ] && xz -3 -T16 -c $t > $OUT/$(basename $t).xz; done; log "traces compressed"
cp $T/a_ultra.png $OUT/demo_ultra.png 2>/dev/null
log done
cd $OUT && tar czf results.tgz r && rm -rf r && ls -la
