//! The bench's command line.

use std::path::PathBuf;

#[derive(Clone, Debug)]
pub(crate) struct Options {
    pub(crate) quick: bool,
    pub(crate) out: PathBuf,
    pub(crate) steps: Option<u32>,
    /// Run only configurations whose name contains one of these.
    pub(crate) only: Vec<String>,
}

pub(crate) fn parse_args() -> Result<Options, String> {
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| "target".into(), PathBuf::from);
    let mut options = Options {
        quick: false,
        out: target.join("gpu-bench"),
        steps: None,
        only: Vec::new(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => options.quick = true,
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
            other => {
                return Err(format!(
                    "unknown argument {other:?} (expected --quick, --out DIR, --steps N, --only NAMES)"
                ));
            }
        }
    }
    Ok(options)
}
