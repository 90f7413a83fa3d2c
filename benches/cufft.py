#!/usr/bin/env python3
"""cuFFT anchor for the GPU bench: how long NVIDIA's cuFFT takes for the inverse 2D FFTs one
simulation step of a bench configuration does.

For each configuration (N, cascades C, packed complex fields F) it times
`cupy.fft.ifft2` of a complex64 array shaped (C*F, N, N) over its last two axes (one batched
cuFFT plan, cached by CuPy after the warm-up), and a plain device-to-device copy of the same
bytes, with CUDA events: median and 95th percentile over RUNS runs after WARMUP. It writes a
CSV the bench merges into its report (`cargo bench --bench gpu -- --cufft cufft.csv`, or
`-- --report OLD_BENCH.csv --cufft cufft.csv` for an earlier run's CSV without a GPU run):

    config,n,cascades,fields,batch,bytes,median_us,p95_us,gbps,copy_median_us,copy_p95_us,copy_gbps,fft_over_copy,norm,device

`config` is the bench's name of that configuration ("4x512² all+foam": F = 1 h, 2 h+slopes,
3 h+slopes+D, 4 all+foam); `gbps` counts one read and one write of the batch at the median
time (what an out-of-core 2D FFT at least moves; ours moves it twice, rows then columns);
`fft_over_copy` = median FFT time / median copy time.

The inverse transform is timed with norm="forward" by default: no 1/N² scaling pass (the
ocean's inverse FFT does not scale either); `--norm backward` adds CuPy's scaling kernel.

Needs Python 3.8+, CuPy (e.g. `pip install cupy-cuda12x`) and an NVIDIA GPU; no network.
Exits with status 2 and one line on stderr when CuPy or a GPU is missing.

    python3 benches/cufft.py                       # the bench's full sweep -> cufft.csv
    python3 benches/cufft.py --sizes 256,512 --cascades 3,4 --fields 4 --out h100_cufft.csv
"""

import argparse
import csv
import math
import sys

# The bench's sweep (benches/gpu/sweep.rs): N, cascades, and the field sets in the order of
# `OceanFields` (Height, Slopes, Displacement, All), which pack 1, 2, 3 and 4 complex fields.
SIZES = (64, 128, 256, 512, 1024)
CASCADES = (1, 2, 3, 4)
FIELDS = (1, 2, 3, 4)
FIELD_NAMES = {1: "h", 2: "h+slopes", 3: "h+slopes+D", 4: "all+foam"}
COMPLEX64_BYTES = 8
MIN_RUNS = 200


def config_name(n, cascades, fields):
    """The bench's name of a configuration (`Config::name` in benches/gpu/sweep.rs)."""
    return f"{cascades}x{n}\u00b2 {FIELD_NAMES[fields]}"


def int_list(text, allowed, what):
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what}: {text!r} is not a comma-separated list of integers")
    bad = [v for v in values if v not in allowed]
    if not values or bad:
        raise argparse.ArgumentTypeError(f"{what}: {text!r}: each must be one of {list(allowed)}")
    return values


def percentile(sorted_values, q):
    """The bench's percentile (report.rs, median_p95): the nearest rank of q over n - 1."""
    return sorted_values[int(round((len(sorted_values) - 1) * q))]


def fail(message, status=2):
    one_line = " ".join(str(message).split())
    print(f"cufft.py: {one_line}", file=sys.stderr)
    sys.exit(status)


def time_op(cp, op, warmup, runs):
    """Median and p95 GPU time of op(), µs, each run between two CUDA events."""
    for _ in range(warmup):
        op()
    cp.cuda.get_current_stream().synchronize()
    start, end = cp.cuda.Event(), cp.cuda.Event()
    times = []
    for _ in range(runs):
        start.record()
        op()
        end.record()
        end.synchronize()
        times.append(cp.cuda.get_elapsed_time(start, end) * 1e3)  # ms -> µs
    times.sort()
    return percentile(times, 0.5), percentile(times, 0.95)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default=",".join(map(str, SIZES)),
                        type=lambda t: int_list(t, SIZES, "--sizes"), help="N, comma-separated")
    parser.add_argument("--cascades", default=",".join(map(str, CASCADES)),
                        type=lambda t: int_list(t, CASCADES, "--cascades"), help="C, comma-separated")
    parser.add_argument("--fields", default=",".join(map(str, FIELDS)),
                        type=lambda t: int_list(t, FIELDS, "--fields"),
                        help="packed fields F, comma-separated (1 h, 2 h+slopes, 3 h+slopes+D, 4 all)")
    parser.add_argument("--runs", type=int, default=300, help=f"timed runs (at least {MIN_RUNS})")
    parser.add_argument("--warmup", type=int, default=20, help="untimed runs first (plan creation)")
    parser.add_argument("--norm", choices=("forward", "backward"), default="forward",
                        help="ifft2's norm: forward = no scaling pass (default)")
    parser.add_argument("--device", type=int, default=0, help="CUDA device index")
    parser.add_argument("--out", default="cufft.csv", help="CSV to write (- for stdout)")
    args = parser.parse_args()
    if args.runs < MIN_RUNS:
        parser.error(f"--runs {args.runs}: at least {MIN_RUNS} for a p95")
    if args.warmup < 1:
        parser.error("--warmup: at least 1 (the first run creates the plan)")

    try:
        import cupy as cp
    except Exception as e:  # ImportError, or a CuPy that cannot load its CUDA libraries
        fail(f"CuPy is not available ({type(e).__name__}: {e}); install e.g. cupy-cuda12x")
    try:
        count = cp.cuda.runtime.getDeviceCount()
    except Exception as e:
        fail(f"no CUDA GPU ({type(e).__name__}: {e})")
    if count == 0:
        fail("no CUDA GPU")
    if not 0 <= args.device < count:
        fail(f"--device {args.device}: only {count} CUDA device(s)")

    try:
        cp.cuda.Device(args.device).use()
        props = cp.cuda.runtime.getDeviceProperties(args.device)
        name = props["name"]
        device = (name.decode() if isinstance(name, bytes) else str(name)).replace(",", " ")
        rows = []
        for n in args.sizes:
            for c in args.cascades:
                for f in args.fields:
                    batch = c * f
                    shape = (batch, n, n)
                    nbytes = batch * n * n * COMPLEX64_BYTES
                    cp.random.seed(1)
                    a = cp.empty(shape, dtype=cp.complex64)
                    a.real = cp.random.standard_normal(shape, dtype=cp.float32)
                    a.imag = cp.random.standard_normal(shape, dtype=cp.float32)
                    copy_target = cp.empty_like(a)
                    fft_us, fft_p95 = time_op(
                        cp, lambda: cp.fft.ifft2(a, axes=(-2, -1), norm=args.norm),
                        args.warmup, args.runs)
                    # A plain device-to-device copy (cudaMemcpyAsync) of the same bytes.
                    copy_us, copy_p95 = time_op(
                        cp, lambda: copy_target.data.copy_from_device_async(a.data, nbytes),
                        args.warmup, args.runs)
                    if not (math.isfinite(fft_us) and fft_us > 0 and copy_us > 0):
                        fail(f"{config_name(n, c, f)}: no valid time", 1)
                    gbps = 2 * nbytes / (fft_us * 1e-6) / 1e9
                    copy_gbps = 2 * nbytes / (copy_us * 1e-6) / 1e9
                    rows.append([
                        config_name(n, c, f), n, c, f, batch, nbytes,
                        f"{fft_us:.3f}", f"{fft_p95:.3f}", f"{gbps:.1f}",
                        f"{copy_us:.3f}", f"{copy_p95:.3f}", f"{copy_gbps:.1f}",
                        f"{fft_us / copy_us:.3f}", args.norm, device,
                    ])
                    print(f"{config_name(n, c, f):<22} batch {batch:>2}: ifft2 {fft_us:9.2f} µs "
                          f"(p95 {fft_p95:9.2f}), {gbps:7.1f} GB/s; copy {copy_us:8.2f} µs, "
                          f"{copy_gbps:7.1f} GB/s", file=sys.stderr)
                    del a, copy_target
                    cp.fft.config.get_plan_cache().clear()
                    cp.get_default_memory_pool().free_all_blocks()
    except SystemExit:
        raise
    except Exception as e:
        fail(f"{type(e).__name__}: {e}", 1)

    header = ["config", "n", "cascades", "fields", "batch", "bytes", "median_us", "p95_us", "gbps",
              "copy_median_us", "copy_p95_us", "copy_gbps", "fft_over_copy", "norm", "device"]
    out = sys.stdout if args.out == "-" else open(args.out, "w", newline="", encoding="utf-8")
    with out:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
    if args.out != "-":
        print(f"cufft.py: {len(rows)} configurations on {device} -> {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
