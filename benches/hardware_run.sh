#!/usr/bin/env bash
# The hardware run: every GPU measurement of BENCHMARKS.md in one bounded run on a Linux machine
# with an NVIDIA GPU, and its report against the targets.
#
#   benches/hardware_run.sh BIN_DIR OUT_DIR [LIMIT_SECONDS]
#
# BIN_DIR holds the release binaries under the names below; OUT_DIR receives the results (it is
# created, and must be empty if it exists); LIMIT_SECONDS (default 600, at least 60) bounds the
# whole run. Each step runs under its own time limit, cut to what is left of LIMIT_SECONDS (less
# 15 s kept for the report), and is skipped, with a line in the report, when less is left than
# the step needs. The script may be started from any directory: it runs in the repository it
# belongs to (benches/cufft.py is read from there). Exit status: 0 when it ran through (whether
# the targets were met is the report's business), 1 when a required binary is missing, 2 on a
# bad command line; each error is one line on stderr.
#
# Build the binaries on any machine, from the repository root, and copy them into BIN_DIR
# (cargo's JSON messages name each binary; `exe` picks the last one named):
#
#   exe() { sed -n 's/.*"executable":"\([^"]*\)".*/\1/p' | tail -n 1; }
#   mkdir -p bins
#   cp "$(cargo bench --bench gpu --no-run --message-format=json | exe)" bins/bench
#   cp "$(cargo build --release --features spray --example demo --message-format=json | exe)" bins/demo
#   cp "$(cargo bench --bench cpu --no-run --message-format=json | exe)" bins/cpu_bench
#   cp "$(cargo test --release --test gpu --no-run --message-format=json | exe)" bins/gpu_tests
#   cp "$(cargo build --release -p bevy_ocean_dev --bin hardware_report --message-format=json | exe)" bins/hardware_report
#
# Required: bench (the GPU bench), demo, cpu_bench (the CPU bench), gpu_tests (the GPU test
# binary). Optional, each skipped with a line in the report when missing:
#   hardware_report  the report generator (it needs no GPU: without it the run writes the results
#                    and a report.md that says how to make the report from them later);
#   demo_profile     the demo with the `profile` feature, which rebuilds Bevy (a target directory
#                    of its own): CARGO_TARGET_DIR=target/profile cargo build --release --example
#                    demo --features profile --message-format=json | exe;
#   bench_baseline   the GPU bench built as above from another commit, to compare with (e.g. in a
#                    `git worktree` of it).
#
# Copy the repository (without its target directory) and BIN_DIR to the GPU machine and run the
# script there. It needs bash, coreutils' `timeout`, NVIDIA's driver with its Vulkan driver, the
# Vulkan loader libvulkan.so.1 and the libraries the binaries link, libwayland-client.so.0 and
# libffi.so.8 (Debian and Ubuntu: libvulkan1, libwayland-client0, libffi8; where they cannot be
# installed, `apt-get download` them on any machine, `dpkg -x` each .deb into a directory and put
# its usr/lib/x86_64-linux-gnu on LD_LIBRARY_PATH). The script checks the binaries' libraries
# with ldd first and names any that is missing. Optional: python3 with CuPy (`pip install
# cupy-cuda12x`) for the cuFFT anchor, xz to compress the traces.
#
# Files of the repository at run time: of the binaries only gpu_tests reads any.
# render::golden_image reads tests/golden/ocean_moderate.png under the checkout the binary was
# compiled in (env!("CARGO_MANIFEST_DIR"), fixed at build time; no variable moves it). Run from
# a copy at the same absolute path as the build's checkout, or set BUILD_ROOT to that path: when
# nothing is there the script links it to this repository for the run (where it may create the
# link) and removes the link at the end. Otherwise that one test fails and the report says why.
# The shaders, the presets and every other test's data are compiled into the binaries.
#
# Environment: BUILD_ROOT (above); BEVY_OCEAN_TEST_ADAPTER, the adapter the bench and the GPU
# tests use (default `nvidia`: they fail rather than measure a software adapter when NVIDIA's
# Vulkan driver is missing); RUST_LOG (default warn,bevy_ocean=info,bevy_render::renderer=info:
# the demo logs the adapter it runs on, which the report reads).
#
# The steps, in this order (time limit and the least time each needs, in seconds):
#   system          nvidia-smi, nproc, lscpu, the Vulkan loader and drivers found, date, commit
#   cufft           benches/cufft.py (90, 20): cuFFT's inverse 2D FFTs of every bench
#                   configuration; skipped, saying why, without python3 or CuPy
#   bench           the GPU bench on the key configurations (4×64², 3×256², 4×512², 4×1024² all +
#                   foam with their radix-2, round-robin and step-span rows, and the quality
#                   levels), 100 timed steps, cuFFT merged when the cufft step wrote its CSV
#                   (180, 60)
#   frame_LEVEL     the demo at 1920×1080, 200 frames, at low, medium, high, ultra and without
#                   the ocean (45, 15 each); and the storm preset with and without its spray
#                   (frame_storm_spray, frame_storm_no_spray: the spray's cost)
#   ultra_1 … 20    20 consecutive demo runs at ultra, 10 frames at 1280×720 (20, 8 each): each
#                   must start, render and exit 0; after 3 failures the rest are skipped
#   gpu_tests       the GPU test binary, every test in one process, one at a time (300, 60)
#   cpu_bench       the CPU bench's `OceanWaves` frame queries at each level (90, 30)
#   baseline        the baseline bench on the key configurations (180, 60)
#   trace_LEVEL     Chrome traces of the demo's frame at ultra and low, 60 frames (40, 15 each)
#   compress_traces xz of the traces (60, 5)
# then the report.
#
# What it writes into OUT_DIR:
#   report.md       the report (hardware_report): the device, the targets met, missed or not
#                   measured, the bench's rows, the demo's frame times, the CPU wave queries, the
#                   steps; also printed at the end
#   steps.tsv       one line per step after a header: name, exit status (124: its time ran out)
#                   or `skipped`, seconds, note
#   logs/STEP.log   every step's output
#   system/         nvidia-smi.txt, gpu.csv (name, driver, memory per GPU), nproc.txt, lscpu.txt,
#                   vulkan.txt, run.txt (date, commit of this repository)
#   cufft.csv       cuFFT's times
#   bench/          the GPU bench's gpu_bench.csv, gpu_bench_ceilings.csv, gpu_bench.md and
#                   gpu_bench.svg; baseline/ the same of bench_baseline
#   screenshots/    the demo's last frames
#   traces/         the traces (trace_summary FILE, after `xz -d`)
#   criterion/      criterion's files of the CPU bench
set -u

me=hardware_run.sh
usage="usage: benches/hardware_run.sh BIN_DIR OUT_DIR [LIMIT_SECONDS]"
fail() { echo "$me: $2" >&2; exit "$1"; }

(( $# == 2 || $# == 3 )) || fail 2 "expected 2 or 3 arguments, got $#; $usage"
BIN=$1 OUT=$2 LIMIT=${3:-600}
case $LIMIT in
  '' | *[!0-9]*) fail 2 "LIMIT_SECONDS $LIMIT: not a whole number of seconds; $usage" ;;
esac
(( 10#$LIMIT >= 60 )) || fail 2 "LIMIT_SECONDS $LIMIT: at least 60; $usage"
LIMIT=$(( 10#$LIMIT ))
[ -d "$BIN" ] || fail 2 "BIN_DIR $BIN: not a directory; $usage"
if [ -e "$OUT" ] && { [ ! -d "$OUT" ] || [ -n "$(ls -A "$OUT")" ]; }; then
  fail 2 "OUT_DIR $OUT: exists and is not an empty directory; $usage"
fi
missing=()
for name in bench demo cpu_bench gpu_tests; do
  [ -f "$BIN/$name" ] && [ -x "$BIN/$name" ] || missing+=("$name")
done
(( ${#missing[@]} == 0 )) ||
  fail 1 "BIN_DIR $BIN lacks the executable(s) ${missing[*]} (this script's header says how to build them)"
# Shared libraries the binaries link that this machine lacks: named in one line, before any step.
if command -v ldd > /dev/null; then
  unresolved=$(for name in bench demo cpu_bench gpu_tests; do ldd "$BIN/$name" 2> /dev/null; done |
    awk '/not found/ { print $1 }' | sort -u | tr '\n' ' ')
  [ -z "$unresolved" ] ||
    fail 1 "the binaries link libraries this machine lacks: ${unresolved}(this script's header says how to provide them)"
fi

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BIN=$(cd "$BIN" && pwd)
mkdir -p "$OUT" || fail 2 "OUT_DIR $OUT: cannot create it"
OUT=$(cd "$OUT" && pwd)
cd "$ROOT" || exit 1
mkdir -p "$OUT/logs" "$OUT/system" "$OUT/screenshots" "$OUT/traces"
export BEVY_OCEAN_TEST_ADAPTER=${BEVY_OCEAN_TEST_ADAPTER:-nvidia}
export RUST_LOG=${RUST_LOG:-warn,bevy_ocean=info,bevy_render::renderer=info}
export PYTHONUNBUFFERED=1

START=$SECONDS
RESERVE=15
left() { echo $(( LIMIT - RESERVE - (SECONDS - START) )); }
printf 'step\tstatus\tseconds\tnote\n' > "$OUT/steps.tsv"
record() { printf '%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" >> "$OUT/steps.tsv"; }
skip() { record "$1" skipped 0 "$2"; echo "$1: skipped: $2"; }
exit_words() { case $1 in 124) echo "timed out" ;; 127) echo "not found" ;; *) echo "exit $1" ;; esac; }
# step NAME LIMIT NEED CMD...: runs CMD under min(LIMIT, what is left) seconds, when at least NEED
# are left, its output in logs/NAME.log, with NOTE (if set) in steps.tsv. Sets RC to the exit
# status, or to `skipped`.
step() {
  local name=$1 limit=$2 need=$3 t begin
  shift 3
  t=$(left)
  (( t < limit )) || t=$limit
  if (( t < need )); then
    RC=skipped
    skip "$name" "time: $(left) s left, needs $need"
    return
  fi
  begin=$SECONDS
  timeout -k 5 "$t" "$@" > "$OUT/logs/$name.log" 2>&1
  RC=$?
  record "$name" "$RC" $(( SECONDS - begin )) "${NOTE:-}"
  echo "$name: exit $RC, $(( SECONDS - begin )) s"
}
echo "$me: $LIMIT s at most; results in $OUT"

# The link to this repository at BUILD_ROOT, if this run made it, goes at the end.
LINK=
trap '[ -n "$LINK" ] && rm -f "$LINK"' EXIT

# 1. The machine.
begin=$SECONDS
notes=()
S=$OUT/system
{
  timeout 20 nvidia-smi > "$S/nvidia-smi.txt" 2>&1 || notes+=("nvidia-smi: $(exit_words $?)")
  timeout 20 nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader \
    > "$S/gpu.csv" 2>&1 || rm -f "$S/gpu.csv"
  nproc > "$S/nproc.txt"
  lscpu > "$S/lscpu.txt" 2>&1
  {
    ldconfig -p 2>/dev/null | grep 'libvulkan\.so\.1' ||
      echo "libvulkan.so.1: not in ldconfig's cache (LD_LIBRARY_PATH=${LD_LIBRARY_PATH:-})"
    echo "Vulkan drivers:"
    ls /usr/share/vulkan/icd.d /etc/vulkan/icd.d 2>&1
  } > "$S/vulkan.txt"
  grep -q 'libvulkan\.so\.1 ' "$S/vulkan.txt" || [ -n "${LD_LIBRARY_PATH:-}" ] ||
    notes+=("no libvulkan.so.1 in ldconfig's cache")
  {
    echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
    if commit=$(git -C "$ROOT" rev-parse --short HEAD 2> /dev/null); then
      [ -z "$(git -C "$ROOT" status --porcelain --untracked-files=no 2> /dev/null)" ] ||
        commit="$commit, with uncommitted changes"
      echo "commit: $commit (this repository; the binaries' own is not recorded)"
    else
      echo "commit: not recorded (this repository is not a git checkout)"
    fi
  } > "$S/run.txt"
} > "$OUT/logs/system.log" 2>&1
record system 0 $(( SECONDS - begin )) "${notes[*]:-}"
echo "system: ${notes[*]:-ok}"

# 2. cuFFT.
if ! command -v python3 > /dev/null; then
  skip cufft "python3 not found"
elif ! timeout 60 python3 -c 'import cupy' > "$OUT/logs/cufft.log" 2>&1; then
  skip cufft "python3 has no CuPy (pip install cupy-cuda12x)"
else
  step cufft 90 20 python3 benches/cufft.py --out "$OUT/cufft.csv"
fi

# 3. The GPU bench's key rows.
KEY="4x64² all+foam,3x256² all+foam,4x512² all+foam,4x1024² all+foam,level"
cufft=()
[ -s "$OUT/cufft.csv" ] && cufft=(--cufft "$OUT/cufft.csv")
step bench 180 60 "$BIN/bench" --only "$KEY" --steps 100 --out "$OUT/bench" ${cufft[@]+"${cufft[@]}"}

# 4. The demo at each level and without the ocean.
for level in low medium high ultra no_ocean; do
  if [ $level = no_ocean ]; then what=(--no-ocean); else what=(--quality $level); fi
  step frame_$level 45 15 "$BIN/demo" --frames 200 --size 1920x1080 \
    --screenshot "$OUT/screenshots/frame_$level.png" "${what[@]}"
done
# The spray's cost: the storm (where it throws most) with and without it.
for spray in spray no_spray; do
  if [ $spray = spray ]; then what=(); else what=(--no-spray); fi
  step frame_storm_$spray 45 15 "$BIN/demo" --frames 200 --size 1920x1080 --preset storm \
    --screenshot "$OUT/screenshots/frame_storm_$spray.png" ${what[@]+"${what[@]}"}
done

# 5. 20 consecutive ultra runs.
failed=0
for i in $(seq 1 20); do
  if (( failed >= 3 )); then
    skip ultra_$i "3 runs failed already"
    continue
  fi
  step ultra_$i 20 8 "$BIN/demo" --frames 10 --size 1280x720 --quality ultra \
    --screenshot "$OUT/screenshots/ultra.png"
  [ "$RC" = 0 ] || [ "$RC" = skipped ] || failed=$(( failed + 1 ))
done

# 6. The GPU tests, in one process.
NOTE=
if [ -n "${BUILD_ROOT:-}" ] && [ "$BUILD_ROOT" != "$ROOT" ]; then
  if [ -e "$BUILD_ROOT" ]; then
    NOTE="BUILD_ROOT $BUILD_ROOT exists: used as it is"
  elif mkdir -p "$(dirname "$BUILD_ROOT")" 2> /dev/null && ln -s "$ROOT" "$BUILD_ROOT" 2> /dev/null; then
    LINK=$BUILD_ROOT
    NOTE="BUILD_ROOT $BUILD_ROOT linked to this repository"
  else
    NOTE="BUILD_ROOT $BUILD_ROOT: cannot link it to this repository"
  fi
fi
step gpu_tests 300 60 "$BIN/gpu_tests" --test-threads 1
NOTE=

# 7. The CPU wave queries, then the optional binaries.
step cpu_bench 90 30 env CRITERION_HOME="$OUT/criterion" \
  "$BIN/cpu_bench" OceanWaves --bench --warm-up-time 1 --measurement-time 2
if [ -x "$BIN/bench_baseline" ]; then
  step baseline 180 60 "$BIN/bench_baseline" --only "$KEY" --steps 100 --out "$OUT/baseline"
else
  skip baseline "bench_baseline not in BIN_DIR"
fi
for level in ultra low; do
  if [ -x "$BIN/demo_profile" ]; then
    step trace_$level 40 15 env TRACE_CHROME="$OUT/traces/trace_$level.json" RUST_LOG=warn \
      "$BIN/demo_profile" --frames 60 --size 1920x1080 --quality $level \
      --screenshot "$OUT/screenshots/trace_$level.png"
  else
    skip trace_$level "demo_profile not in BIN_DIR"
  fi
done
traces=("$OUT"/traces/*.json)
if [ -e "${traces[0]}" ]; then
  if command -v xz > /dev/null; then
    step compress_traces 60 5 xz -T0 -3 "${traces[@]}"
  else
    skip compress_traces "xz not found: the traces stay uncompressed"
  fi
fi

# 8. The report.
if [ -x "$BIN/hardware_report" ]; then
  timeout 60 "$BIN/hardware_report" "$OUT" > "$OUT/report.md" 2> "$OUT/logs/report.log" ||
    echo "$me: hardware_report: exit $? (logs/report.log)" >&2
else
  {
    echo "# Hardware run: no report"
    echo
    echo "BIN_DIR had no hardware_report. The results are in this folder; make the report on any"
    echo "machine (no GPU needed) with \`hardware_report THIS_FOLDER > THIS_FOLDER/report.md\`"
    echo "(\`cargo build --release -p bevy_ocean_dev --bin hardware_report\`)."
  } > "$OUT/report.md"
fi
echo "$me: done in $(( SECONDS - START )) s"
cat "$OUT/report.md"
