#!/bin/bash
# The hardware measurements of issues #15 and #16 in one device call (the device tool's budget
# allows few calls), most needed first, every step bounded and skipped when time is short.
#
# Pack first, here (release builds; strip; xz -9e; the Vulkan loader's .debs in .gl/, both
# directories in .git/info/exclude), into .bins5/:
#   bench_before, bench_after  `cargo bench --bench gpu --no-run` binaries (before: 283a617)
#   demo_after                 `cargo build --release --example demo`
#   demo_after_profile         the same with `--features profile` (its own target directory)
#   cpu_bench                  `cargo bench --bench cpu --no-run`
# then call the device tool with carry [".bins5", ".gl"] and the command
# `bash benches/device_run.sh LIMIT_SECONDS`. Results come back in $OUT/results.tgz and the
# traces as $OUT/trace_*.json.xz (summarise them with trace_summary).
set -u
: "${OUT:?run on the device machine, where the device tool sets OUT}"
L=${1:-280}
S=$(date +%s); el() { echo $(( $(date +%s) - S )); }
left() { echo $(( L - 20 - $(el) )); }
# step T NAME CMD...: runs CMD under timeout T (at most what is left), output in $R/NAME.log.
step() {
  local t=$1 name=$2; shift 2
  local l=$(left); (( l < t )) && t=$l
  (( t >= 5 )) || { log "skipped $name: time"; return; }
  timeout $t "$@" > $R/$name.log 2>&1; log "$name rc $?"
}
for f in .gl/*.deb; do dpkg -x $f / >/dev/null 2>&1; done; ldconfig
# The binaries were built in /work/main: their CARGO_MANIFEST_DIR paths must resolve there.
mkdir -p /work && { [ -e /work/main ] || ln -s "$PWD" /work/main; }
B=.bins5; for f in $B/*.xz; do xz -d -f -T4 "$f" & done; wait; chmod +x $B/*
R=$OUT/r; mkdir -p $R; log() { echo "$(el)s $*" | tee -a $R/times.txt; }
nvidia-smi > $R/nvidia-smi.txt 2>&1; nproc > $R/nproc.txt; lscpu > $R/lscpu.txt
export RUST_LOG=warn,bevy_ocean=info PYTHONUNBUFFERED=1
log start
KEY="4x64² all+foam,3x256² all+foam,4x512² all+foam,4x1024² all+foam,level"
step 30 cufft python3 benches/cufft.py --out $R/cufft.csv
step 80 after $B/bench_after --only "$KEY" --steps 100 --out $R/after --cufft $R/cufft.csv
for run in low ultra no_ocean; do
  arg="--quality $run"; [ $run = no_ocean ] && arg=--no-ocean
  step 12 frame_after_$run $B/demo_after --frames 200 --screenshot /tmp/a_$run.png --size 1920x1080 $arg
done
for i in $(seq 1 20); do step 8 ultra_$i $B/demo_after --frames 10 --screenshot /tmp/u.png --size 1280x720 --quality ultra; done
step 45 before $B/bench_before --only "$KEY" --steps 100 --out $R/before
for run in medium high; do step 12 frame_after_$run $B/demo_after --frames 200 --screenshot /tmp/a_$run.png --size 1920x1080 --quality $run; done
for run in ultra low; do
  TRACE_CHROME=/tmp/trace_after_$run.json RUST_LOG=warn step 12 trace_after_$run $B/demo_after_profile --frames 60 --screenshot /tmp/t.png --size 1920x1080 --quality $run
done
step 30 cpu_bench $B/cpu_bench OceanWaves --bench --warm-up-time 1 --measurement-time 2
ls -la /tmp/trace_*.json > $R/traces.txt 2>&1
for t in /tmp/trace_*.json; do [ -f $t ] && xz -3 -T16 -c $t > $OUT/$(basename $t).xz; done; log "traces compressed"
cp /tmp/a_ultra.png $OUT/demo_after_ultra.png 2>/dev/null
log done
cd $OUT && tar czf results.tgz r && rm -rf r && ls -la
