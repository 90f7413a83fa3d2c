//! The bake's command line: takes the arguments after the program name and produces [`Args`],
//! or a one-line message naming the argument that is wrong.

use std::path::PathBuf;

pub const USAGE: &str = "usage: bake --settings FILE.ron --frames F --dt SECONDS --out DIR \
[--start SECONDS] [--seed S] [--settle SECONDS (default: five foam decay times; 0: none)]";

/// Largest time step, s.
pub const MAX_DT: f64 = 3600.0;
/// Longest settling, s.
pub const MAX_SETTLE: f64 = 86_400.0;
/// The command line.
#[derive(Debug)]
pub struct Args {
    /// Settings file (RON).
    pub settings: PathBuf,
    /// Frames to bake.
    pub frames: u32,
    /// Simulated seconds between frames.
    pub dt: f64,
    /// Simulated time of frame 0, s.
    pub start: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Seed overriding the settings file's.
    pub seed: Option<u32>,
    /// Simulated seconds the foam settles before frame 0 (`None`: five foam decay times).
    pub settle: Option<f64>,
}

/// Parses the arguments after the program name; the error is one line.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Args, String> {
    let (mut settings, mut frames, mut dt, mut out, mut seed) = (None, None, None, None, None);
    let mut settle = None;
    let mut start = 0.0;
    while let Some(flag) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("{name} needs a value; {USAGE}"))
        };
        match flag.as_str() {
            "--settings" => settings = Some(PathBuf::from(value("--settings")?)),
            "--frames" => {
                let text = value("--frames")?;
                let n: u32 = text
                    .parse()
                    .map_err(|_| format!("--frames {text}: not a whole number"))?;
                if n == 0 {
                    return Err("--frames must be at least 1".into());
                }
                frames = Some(n);
            }
            "--dt" => {
                let text = value("--dt")?;
                let v: f64 = text
                    .parse()
                    .map_err(|_| format!("--dt {text}: not a number"))?;
                if !(v.is_finite() && v > 0.0 && v <= MAX_DT) {
                    return Err(format!("--dt {text}: must be in (0, {MAX_DT}] seconds"));
                }
                dt = Some(v);
            }
            "--start" => {
                let text = value("--start")?;
                start = text
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite() && v.abs() <= 1e9)
                    .ok_or_else(|| format!("--start {text}: not a time within ±10⁹ seconds"))?;
            }
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--seed" => {
                let text = value("--seed")?;
                seed = Some(
                    text.parse()
                        .map_err(|_| format!("--seed {text}: not a 32-bit unsigned integer"))?,
                );
            }
            "--settle" => {
                let text = value("--settle")?;
                settle = Some(
                    text.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite() && (0.0..=MAX_SETTLE).contains(v))
                        .ok_or_else(|| {
                            format!("--settle {text}: must be in [0, {MAX_SETTLE}] seconds")
                        })?,
                );
            }
            "--help" | "-h" => return Err(USAGE.into()),
            other => return Err(format!("unknown argument {other}; {USAGE}")),
        }
    }
    Ok(Args {
        settings: settings.ok_or_else(|| format!("--settings is required; {USAGE}"))?,
        frames: frames.ok_or_else(|| format!("--frames is required; {USAGE}"))?,
        dt: dt.ok_or_else(|| format!("--dt is required; {USAGE}"))?,
        start,
        out: out.ok_or_else(|| format!("--out is required; {USAGE}"))?,
        seed,
        settle,
    })
}
