//! The bench's command line: takes the arguments after `cargo bench --bench gpu --` and
//! produces the [`Options`] of a run, or a message naming the argument that is wrong.

use std::path::PathBuf;

/// What a run does.
#[derive(Clone, Debug)]
pub(crate) struct Options {
    /// `--quick`: the small sweep, fewer steps and frames.
    pub(crate) quick: bool,
    /// `--out DIR`: where the files go (default `$CARGO_TARGET_DIR/gpu-bench`, else
    /// `target/gpu-bench`).
    pub(crate) out: PathBuf,
    /// `--steps N`: method 1's timed steps (`None`: 500, 30 with `--quick`).
    pub(crate) steps: Option<u32>,
    /// Run only configurations whose name contains one of these.
    pub(crate) only: Vec<String>,
    /// Method 2's steps per frame (`OceanStepRepeat`): `Some(0)` leaves method 2 out, `None`
    /// picks K from method 1's time (see [`Options::repeat_ms`]).
    pub(crate) repeat: Option<u32>,
    /// The span method 2 aims a frame's K steps at, ms.
    pub(crate) repeat_ms: f64,
    /// A CSV of `benches/cufft.py` to merge into the report.
    pub(crate) cufft: Option<PathBuf>,
    /// Re-write the report of this earlier run's CSV (with `--cufft`) instead of running.
    pub(crate) report: Option<PathBuf>,
    /// `--bytes`: print the byte model's table of the key configurations and exit (no GPU).
    pub(crate) bytes: bool,
}

/// The arguments, for the message about an unknown one.
pub(crate) const USAGE: &str = "expected --quick, --out DIR, --steps N, --only NAMES, \
--repeat K (0: no method 2), --repeat-ms MS, --cufft CUFFT.csv, --report BENCH.csv, --bytes";

/// The options of the process's command line.
pub(crate) fn parse_args() -> Result<Options, String> {
    parse(std::env::args().skip(1))
}

/// The options of `args` (without the program's name).
pub(crate) fn parse(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| "target".into(), PathBuf::from);
    let mut options = Options {
        quick: false,
        out: target.join("gpu-bench"),
        steps: None,
        only: Vec::new(),
        repeat: None,
        repeat_ms: 2.0,
        cufft: None,
        report: None,
        bytes: false,
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => options.quick = true,
            "--bytes" => options.bytes = true,
            // `cargo bench` passes `--bench` to every bench binary.
            "--bench" => {}
            "--out" => {
                options.out = args.next().ok_or("--out needs a directory")?.into();
            }
            "--only" => {
                let value = args.next().ok_or("--only needs comma-separated names")?;
                options.only = value.split(',').map(|v| v.trim().to_string()).collect();
            }
            "--steps" => {
                let value = args.next().ok_or("--steps needs a number")?;
                let steps: u32 = value
                    .parse()
                    .map_err(|_| format!("--steps {value}: not a whole number"))?;
                if !(10..=100_000).contains(&steps) {
                    return Err(format!("--steps {steps}: must be in [10, 100000]"));
                }
                options.steps = Some(steps);
            }
            "--repeat" => {
                let value = args.next().ok_or("--repeat needs a number")?;
                let k: u32 = value
                    .parse()
                    .map_err(|_| format!("--repeat {value}: not a whole number"))?;
                if k > 1000 {
                    return Err(format!("--repeat {k}: must be in [0, 1000]"));
                }
                options.repeat = Some(k);
            }
            "--repeat-ms" => {
                let value = args.next().ok_or("--repeat-ms needs a number")?;
                let ms: f64 = value
                    .parse()
                    .map_err(|_| format!("--repeat-ms {value}: not a number"))?;
                if !(0.01..=100.0).contains(&ms) {
                    return Err(format!("--repeat-ms {ms}: must be in [0.01, 100]"));
                }
                options.repeat_ms = ms;
            }
            "--cufft" => {
                options.cufft = Some(args.next().ok_or("--cufft needs a CSV file")?.into());
            }
            "--report" => {
                options.report = Some(args.next().ok_or("--report needs a CSV file")?.into());
            }
            other => return Err(format!("unknown argument {other:?} ({USAGE})")),
        }
    }
    Ok(options)
}
