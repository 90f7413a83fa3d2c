//! The demo's command line: [`Options`] and [`parse_args`], whose errors are one line.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_ocean::{prelude::*, settings::PRESETS};

/// The command line.
#[derive(Clone, Debug)]
pub struct Options {
    /// Frames to render headless (None: open a window).
    pub frames: Option<u32>,
    /// Where the headless run writes its last frame (PNG).
    pub screenshot: Option<PathBuf>,
    /// Size of the window (logical pixels) or of the headless image (pixels).
    pub size: UVec2,
    /// A preset to start from (one of `PRESETS`).
    pub preset: Option<String>,
    /// The sky.
    pub sky: SkyChoice,
    /// A quality level, or automatic quality within a GPU budget (`--quality`, `--budget`).
    pub quality: Option<OceanQualityController>,
    /// The scene without the ocean (`--no-ocean`): the baseline.
    pub no_ocean: bool,
    /// Players side by side in split screen (`--views`, 1 or 2).
    pub views: u32,
    /// A picture-in-picture view rendered to a texture (`--pip`).
    pub picture_in_picture: bool,
    /// Start with the Ocean panel hidden (`--hide-panel`; F1 shows it).
    pub hide_panel: bool,
    /// No spray from breaking crests (`--no-spray`; the spray needs feature `spray`).
    pub no_spray: bool,
}

/// The sky the demo starts with (`--sky`).
#[derive(Clone, Debug, PartialEq)]
pub enum SkyChoice {
    /// Bevy's atmosphere (`atmosphere`, the default).
    Atmosphere,
    /// A procedural gradient sky with a sun disc, as an equirectangular image (`gradient`).
    Gradient,
    /// An equirectangular EXR/HDR file.
    Image(PathBuf),
}

/// Parses the arguments after the program name; errors are one line.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut options = Options {
        frames: None,
        screenshot: None,
        size: UVec2::new(1280, 720),
        preset: None,
        sky: SkyChoice::Atmosphere,
        quality: None,
        no_ocean: false,
        views: 1,
        picture_in_picture: false,
        hide_panel: false,
        no_spray: false,
    };
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--frames" => {
                let v = value("--frames")?;
                let frames: u32 = v
                    .parse()
                    .map_err(|_| format!("--frames {v}: not a whole number"))?;
                if frames == 0 {
                    return Err("--frames must be at least 1".into());
                }
                options.frames = Some(frames);
            }
            "--screenshot" => options.screenshot = Some(value("--screenshot")?.into()),
            "--size" => {
                let v = value("--size")?;
                let size = v
                    .split_once('x')
                    .and_then(|(w, h)| Some(UVec2::new(w.parse().ok()?, h.parse().ok()?)))
                    .filter(|s| (16..=8192).contains(&s.x) && (16..=8192).contains(&s.y))
                    .ok_or(format!(
                        "--size {v}: expected WIDTHxHEIGHT, each 16 to 8192"
                    ))?;
                options.size = size;
            }
            "--preset" => {
                let v = value("--preset")?;
                if !PRESETS.contains(&v.as_str()) {
                    return Err(format!(
                        "--preset {v}: unknown (one of {})",
                        PRESETS.join(", ")
                    ));
                }
                options.preset = Some(v);
            }
            "--quality" => {
                let v = value("--quality")?;
                let level = OceanQuality::ALL
                    .into_iter()
                    .find(|l| format!("{l:?}").eq_ignore_ascii_case(&v))
                    .ok_or(format!(
                        "--quality {v}: expected low, medium, high or ultra"
                    ))?;
                let budget = options
                    .quality
                    .as_ref()
                    .filter(|q| q.enabled)
                    .map(|q| q.budget_ms);
                options.quality = Some(match budget {
                    Some(budget) => OceanQualityController::automatic(level, budget),
                    None => OceanQualityController::fixed(level),
                });
            }
            "--budget" => {
                let v = value("--budget")?;
                let budget: f32 = v
                    .parse()
                    .ok()
                    .filter(|b: &f32| (0.01..=100.0).contains(b))
                    .ok_or(format!(
                        "--budget {v}: expected milliseconds in [0.01, 100]"
                    ))?;
                let level = options
                    .quality
                    .as_ref()
                    .map_or(OceanQuality::High, |q| q.level);
                options.quality = Some(OceanQualityController::automatic(level, budget));
            }
            "--no-ocean" => options.no_ocean = true,
            "--views" => {
                let v = value("--views")?;
                options.views = v
                    .parse()
                    .ok()
                    .filter(|n| (1..=2).contains(n))
                    .ok_or(format!("--views {v}: expected 1 or 2"))?;
            }
            "--pip" => options.picture_in_picture = true,
            "--hide-panel" => options.hide_panel = true,
            "--no-spray" => options.no_spray = true,
            "--sky" => {
                options.sky = match value("--sky")?.as_str() {
                    "atmosphere" => SkyChoice::Atmosphere,
                    "gradient" => SkyChoice::Gradient,
                    path => {
                        let path = PathBuf::from(path);
                        if !path.is_file() {
                            return Err(format!(
                                "--sky {}: not atmosphere, gradient or an existing EXR/HDR file",
                                path.display()
                            ));
                        }
                        SkyChoice::Image(path)
                    }
                };
            }
            other => {
                return Err(format!(
                    "unknown argument {other} (use --frames N --screenshot PATH --size WxH \
                     --preset NAME --sky atmosphere|gradient|PATH --quality LEVEL --budget MS \
                     --no-ocean --views 1|2 --pip --hide-panel --no-spray)"
                ));
            }
        }
    }
    match (options.frames, &options.screenshot) {
        (Some(_), None) => Err("--frames needs --screenshot PATH".into()),
        (None, Some(_)) => {
            options.frames = Some(120);
            Ok(options)
        }
        _ => Ok(options),
    }
}

#[cfg(test)]
mod tests {
    //! Every bad argument is a one-line error; good ones give the options asked.

    use super::*;

    fn args(list: &[&str]) -> Result<Options, String> {
        parse_args(list.iter().map(std::string::ToString::to_string))
    }

    #[test]
    fn bad_arguments_give_one_line_errors() {
        for (list, expected) in [
            (
                &["--frames", "x", "--screenshot", "a.png"][..],
                "--frames x: not a whole number",
            ),
            (
                &["--frames", "0", "--screenshot", "a.png"],
                "--frames must be at least 1",
            ),
            (&["--frames", "3"], "--frames needs --screenshot PATH"),
            (
                &["--size", "12x9000"],
                "--size 12x9000: expected WIDTHxHEIGHT",
            ),
            (&["--size", "wide"], "--size wide: expected WIDTHxHEIGHT"),
            (&["--preset", "hurricane"], "--preset hurricane: unknown"),
            (
                &["--sky", "/nonexistent.exr"],
                "--sky /nonexistent.exr: not atmosphere",
            ),
            (&["--screenshot"], "--screenshot needs a value"),
            (&["--bogus"], "unknown argument --bogus"),
            (&["--quality", "insane"], "--quality insane: expected low"),
            (&["--budget", "0"], "--budget 0: expected milliseconds"),
            (&["--views", "3"], "--views 3: expected 1 or 2"),
            (&["--views", "two"], "--views two: expected 1 or 2"),
        ] {
            let error = args(list)
                .err()
                .unwrap_or_else(|| panic!("{list:?} was accepted"));
            assert!(error.starts_with(expected), "{list:?}: {error}");
            assert!(!error.contains('\n'), "{list:?}: not one line: {error}");
        }
        let options = args(&[
            "--screenshot",
            "a.png",
            "--size",
            "640x360",
            "--preset",
            "storm",
        ])
        .unwrap();
        assert_eq!(options.frames, Some(120));
        assert_eq!(options.size, UVec2::new(640, 360));
        assert_eq!(options.preset.as_deref(), Some("storm"));
        assert_eq!(args(&[]).unwrap().sky, SkyChoice::Atmosphere);
        let quality = args(&["--quality", "low", "--budget", "0.3"])
            .unwrap()
            .quality
            .unwrap();
        assert!(quality.enabled && quality.budget_ms == 0.3);
        assert_eq!(quality.level, bevy_ocean::quality::OceanQuality::Low);
        let fixed = args(&["--quality", "Ultra"]).unwrap().quality.unwrap();
        assert!(!fixed.enabled);
        assert!(!args(&[]).unwrap().no_ocean);
        let split = args(&["--views", "2", "--pip", "--hide-panel"]).unwrap();
        assert!(split.views == 2 && split.picture_in_picture && split.hide_panel);
        assert_eq!(args(&[]).unwrap().views, 1);
        let baseline = args(&["--no-ocean", "--sky", "gradient"]).unwrap();
        assert!(baseline.no_ocean && baseline.sky == SkyChoice::Gradient);
        assert!(args(&["--no-spray"]).unwrap().no_spray && !args(&[]).unwrap().no_spray);
    }
}
