//! Validation: [`OceanWarning`], the one result of every `validate()` ([`OceanSettings`],
//! [`crate::material::OceanMaterial`], [`crate::surface::OceanSurface`],
//! [`crate::quality::OceanQualityController`], [`crate::query::OceanWaveQuerySettings`], the
//! debug texture), the `Checker` that clamps a value into its range of the table
//! ([`super::ranges`]) and writes the warning, and [`OceanSettings::validate`].
//!
//! Takes a value and its [`OceanRange`] (or whole settings); produces the value clamped into the
//! range (NaN becomes the default) and one warning naming the type and the field. Nothing a
//! user can type panics.

use bevy::reflect::GetPath;

use super::{
    MAX_CASCADES, MIN_LOOPS_PER_PEAK, OceanDepth, OceanRange, OceanSettings, default_cascades,
    ranges,
};
use crate::{
    fft::{FFT_SIZES, MAX_FFT_SIZE, MIN_FFT_SIZE},
    spectrum::jonswap::{dimensionless_fetch, fetch_peak},
};

/// A setting that was out of range and was clamped (or reset), naming its type and field.
#[derive(Clone, Debug, PartialEq)]
pub struct OceanWarning {
    /// The settings type, e.g. `OceanSettings` or `OceanMaterial`.
    pub owner: &'static str,
    /// Path of the field in its type, e.g. `wind_speed` or `cascades[2].tile_length`.
    pub field: String,
    /// What was wrong and what was done.
    pub message: String,
}

impl std::fmt::Display for OceanWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}: {}", self.owner, self.field, self.message)
    }
}

/// Collects one warning per clamped field of one settings type.
pub(crate) struct Checker {
    owner: &'static str,
    warnings: Vec<OceanWarning>,
}

impl Checker {
    /// A checker of the type named `owner` (e.g. `OceanMaterial`).
    pub(crate) fn new(owner: &'static str) -> Self {
        Self {
            owner,
            warnings: Vec::new(),
        }
    }

    /// Records a warning about `field`.
    pub(crate) fn warn(&mut self, field: impl Into<String>, message: String) {
        self.warnings.push(OceanWarning {
            owner: self.owner,
            field: field.into(),
            message,
        });
    }

    /// Clamps `value` into `range` (NaN: its default), warning under the range's field name
    /// when it changes.
    pub(crate) fn clamp(&mut self, range: &OceanRange, value: &mut f32) {
        self.clamp_named(range.field, range, value);
    }

    /// [`Self::clamp`] under another field name (e.g. `cascades[2].tile_length`).
    pub(crate) fn clamp_named(&mut self, field: &str, range: &OceanRange, value: &mut f32) {
        if value.is_nan() {
            self.warn(
                field,
                format!("NaN is not a value; using the default {}", range.default),
            );
            *value = range.default;
        } else if !range.contains(*value) {
            let clamped = range.clamp(*value);
            self.warn(
                field,
                format!(
                    "{value} is outside [{}, {}]; clamped to {clamped}",
                    range.min, range.max
                ),
            );
            *value = clamped;
        }
    }

    /// Replaces a whole-number `value` (outside the range's special value) by `fix` of it
    /// clamped into `range`, warning "`value` `rule` [min, max]; using `fixed`" under the
    /// range's field name when that changes it. `rule` says what a valid value is (`is outside`,
    /// `must be even and in`, `is not a power of two in`).
    pub(crate) fn fix_count(
        &mut self,
        range: &OceanRange,
        value: &mut u32,
        rule: &str,
        fix: impl Fn(u32) -> u32,
    ) {
        if range.is_special(*value as f32) {
            return;
        }
        let fixed = fix((*value).clamp(range.min as u32, range.max as u32));
        if fixed != *value {
            let special = range
                .special
                .map_or(String::new(), |(special, ..)| format!(" (or {special})"));
            self.warn(
                range.field,
                format!(
                    "{value} {rule} [{}, {}]{special}; using {fixed}",
                    range.min, range.max
                ),
            );
            *value = fixed;
        }
    }

    /// The warnings, in the order they were found.
    pub(crate) fn finish(self) -> Vec<OceanWarning> {
        self.warnings
    }
}

/// Wraps a direction into `range`, [−180, 180) (no warning: wrapping is not clamping); warns
/// and resets a non-finite one.
fn wrap_direction(c: &mut Checker, range: &OceanRange, direction: &mut f32) {
    if !direction.is_finite() {
        c.warn(range.field, format!("{direction} is not an angle; using 0"));
        *direction = range.default;
    } else if !(range.min..range.max).contains(direction) {
        *direction = (*direction + 180.0).rem_euclid(360.0) - 180.0;
    }
}

impl OceanSettings {
    /// Clamps every field into its range (the table of [`ranges`]) and returns one warning per
    /// field that was changed. Valid settings are left untouched and return no warning.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanSettings");
        // The table's order, which is the README's.
        for range in Self::RANGES {
            if ranges::SCALAR_SETTINGS.contains(range) {
                if range == &ranges::SAMPLES_PER_WAVELENGTH {
                    self.validate_fft_size(&mut c);
                }
                // Every path of the table is an f32 field (tested).
                if let Ok(value) = self.path_mut::<f32>(range.field) {
                    c.clamp(range, value);
                }
            } else if range == &ranges::DEPTH {
                if let OceanDepth::Finite(depth) = &mut self.depth {
                    c.clamp(&ranges::DEPTH, depth);
                }
            } else if range == &ranges::WIND_DIRECTION {
                wrap_direction(&mut c, range, &mut self.wind_direction);
            } else if range == &ranges::CURRENT_DIRECTION {
                wrap_direction(&mut c, range, &mut self.current_direction);
            }
        }
        if self.cascades.is_empty() {
            c.warn(
                "cascades",
                "an ocean needs at least one cascade; using the default three".into(),
            );
            self.cascades = default_cascades();
        } else if self.cascades.len() > MAX_CASCADES {
            c.warn(
                "cascades",
                format!(
                    "{} cascades, at most {MAX_CASCADES}; dropping the shortest",
                    self.cascades.len()
                ),
            );
        }
        for (i, cascade) in self.cascades.iter_mut().enumerate() {
            c.clamp_named(
                &format!("cascades[{i}].tile_length"),
                &ranges::TILE_LENGTH,
                &mut cascade.tile_length,
            );
        }
        let sorted = self
            .cascades
            .windows(2)
            .all(|pair| pair[0].tile_length > pair[1].tile_length);
        if !sorted {
            c.warn(
                "cascades",
                "tile lengths must decrease strictly; sorted longest first, duplicates removed"
                    .into(),
            );
            self.cascades
                .sort_by(|a, b| b.tile_length.total_cmp(&a.tile_length));
            self.cascades
                .dedup_by(|a, b| a.tile_length == b.tile_length);
        }
        self.cascades.truncate(MAX_CASCADES);
        self.make_tiles_commensurate();
        if self.cascades_per_frame > MAX_CASCADES as u32 {
            c.warn(
                "cascades_per_frame",
                format!(
                    "{} is outside [0, {MAX_CASCADES}]; using 0 (every cascade every frame)",
                    self.cascades_per_frame
                ),
            );
            self.cascades_per_frame = 0;
        }
        // The loop period must resolve the sea's frequencies: quantised to 2π/T, the peak is off
        // by at most T_p / (2T); at least MIN_LOOPS_PER_PEAK peak periods keep that under 1.6 %
        // (a too-short loop freezes the longest waves at frequency 0).
        let chi = dimensionless_fetch(
            f64::from(self.wind_speed),
            f64::from(self.fetch),
            f64::from(self.gravity),
        );
        let peak = if self.wind_speed > 0.0 {
            fetch_peak(chi) * f64::from(self.gravity) / f64::from(self.wind_speed)
        } else {
            f64::INFINITY
        };
        if peak.is_finite() {
            let needed = (MIN_LOOPS_PER_PEAK * std::f64::consts::TAU / peak)
                .min(f64::from(ranges::LOOP_PERIOD.max)) as f32;
            if self.loop_period < needed {
                c.warn(
                    "loop_period",
                    format!(
                        "{} s is too short for this sea (peak period {:.1} s); using {needed:.0} s",
                        self.loop_period,
                        std::f64::consts::TAU / peak
                    ),
                );
                self.loop_period = needed.ceil();
            }
        }
        c.finish()
    }

    /// Rounds every tile after the first to the first tile over a whole number (at least one
    /// more than the tile before's), so all cascades repeat over the first tile. Not a warning:
    /// like wrapping an angle, it keeps the sea the user described.
    fn make_tiles_commensurate(&mut self) {
        let Some(first) = self.cascades.first().map(|c| c.tile_length) else {
            return;
        };
        let mut divisor = 1.0_f32;
        for cascade in self.cascades.iter_mut().skip(1) {
            divisor = (first / cascade.tile_length).round().max(divisor + 1.0);
            cascade.tile_length = first / divisor;
        }
        // A tile below the range's minimum would have been clamped: the divisors stay ≤ first.
        self.cascades
            .retain(|c| c.tile_length >= ranges::TILE_LENGTH.min);
    }

    /// Rounds an FFT size that is not one of [`FFT_SIZES`] up to the next one.
    fn validate_fft_size(&mut self, c: &mut Checker) {
        if !FFT_SIZES.contains(&self.fft_size) {
            let clamped = self
                .fft_size
                .clamp(MIN_FFT_SIZE, MAX_FFT_SIZE)
                .checked_next_power_of_two()
                .unwrap_or(MAX_FFT_SIZE)
                .min(MAX_FFT_SIZE);
            c.warn(
                "fft_size",
                format!(
                    "{} is not one of {FFT_SIZES:?}; using {clamped}",
                    self.fft_size
                ),
            );
            self.fft_size = clamped;
        }
    }
}

#[cfg(test)]
mod tests {
    use bevy::prelude::default;

    use super::*;
    use crate::{
        sea::OceanSea,
        settings::{OceanCascade, ranges::checks},
        spectrum,
    };

    #[test]
    fn every_scalar_range_names_an_f32_field_with_its_default() {
        let mut settings = OceanSettings::default();
        for range in &ranges::SCALAR_SETTINGS {
            let value = settings
                .path_mut::<f32>(range.field)
                .unwrap_or_else(|e| panic!("{}: {e}", range.field));
            assert_eq!(*value, range.default, "{}", range.field);
            assert!(
                !range.section.is_empty(),
                "{} has no panel section",
                range.field
            );
            // Out of range: clamped, with one warning naming the field.
            *value = range.max + 1.0;
            let warnings = settings.clone().validate();
            assert!(
                warnings.iter().any(|w| w.field == range.field),
                "{}: {warnings:?}",
                range.field
            );
            *settings.path_mut::<f32>(range.field).unwrap() = range.default;
        }
    }

    /// A new `f32` field without a range fails here: the generic validation and the panel
    /// handle exactly the fields of [`ranges::SCALAR_SETTINGS`].
    #[test]
    fn every_f32_field_has_a_range() {
        let settings = OceanSettings {
            depth: OceanDepth::Finite(10.0),
            ..default()
        };
        checks::assert_every_f32_is_ranged(
            "OceanSettings",
            &settings,
            &ranges::SCALAR_SETTINGS,
            // Validated by hand, each with its range of `OceanSettings::RANGES`.
            &[
                ("wind_direction", &ranges::WIND_DIRECTION),
                ("current_direction", &ranges::CURRENT_DIRECTION),
                ("depth.0", &ranges::DEPTH),
                ("cascades[].tile_length", &ranges::TILE_LENGTH),
            ],
            &[],
        );
        for range in [
            &ranges::WIND_DIRECTION,
            &ranges::CURRENT_DIRECTION,
            &ranges::DEPTH,
            &ranges::TILE_LENGTH,
        ]
        .into_iter()
        .chain(&ranges::SCALAR_SETTINGS)
        {
            assert!(OceanSettings::RANGES.contains(range), "{}", range.field);
        }
    }

    #[test]
    fn defaults_are_valid() {
        let mut settings = OceanSettings::default();
        assert!(settings.validate().is_empty());
        assert_eq!(settings, OceanSettings::default());
        assert!(spectrum::band_gaps(&OceanSea::new(&settings).bands).is_empty());
    }

    #[test]
    fn cascades_per_frame_beyond_the_cascade_limit_warns_once() {
        let mut s = OceanSettings {
            cascades_per_frame: 9,
            ..default()
        };
        let warnings = s.validate();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert_eq!(warnings[0].field, "cascades_per_frame");
        assert_eq!(s.cascades_per_frame, 0);
    }

    #[test]
    fn impossible_values_are_clamped_with_one_warning_each() {
        let mut s = OceanSettings {
            gravity: -3.0,
            depth: OceanDepth::Finite(0.0),
            wind_speed: f32::NAN,
            wind_direction: 540.0,
            current_speed: -2.0,
            current_direction: f32::INFINITY,
            fetch: 0.0,
            peak_enhancement: 0.5,
            choppiness: 7.0,
            fft_size: 300,
            cascades: vec![
                OceanCascade { tile_length: 10.0 },
                OceanCascade { tile_length: 100.0 },
            ],
            ..Default::default()
        };
        let warnings = s.validate();
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        assert_eq!(
            fields,
            [
                "gravity",
                "depth",
                "wind_speed",
                "current_speed",
                "current_direction",
                "fetch",
                "peak_enhancement",
                "choppiness",
                "fft_size",
                "cascades",
                // g = 0.1 m/s² makes the peak period 46 s: the loop is raised to 32 of them.
                "loop_period"
            ]
        );
        assert_eq!(s.gravity, 0.1);
        assert_eq!(s.depth, OceanDepth::Finite(0.1));
        assert_eq!(s.wind_speed, 10.0);
        assert_eq!(s.wind_direction, -180.0);
        assert_eq!((s.current_speed, s.current_direction), (0.0, 0.0));
        assert_eq!(s.fft_size, 512);
        assert_eq!(s.cascades[0].tile_length, 100.0);
        // Validating again changes nothing and warns about nothing.
        let again = s.clone();
        assert!(s.validate().is_empty());
        assert_eq!(s, again);
        assert!(
            warnings[0]
                .to_string()
                .starts_with("OceanSettings.gravity: ")
        );
        assert!(warnings.iter().all(|w| w.owner == "OceanSettings"));
    }

    #[test]
    fn loop_period_resolves_the_peak() {
        let mut s = OceanSettings {
            wind_speed: 60.0,
            loop_period: 100.0,
            ..Default::default()
        };
        let warnings = s.validate();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert_eq!(warnings[0].field, "loop_period");
        let peak_omega = OceanSea::new(&s).spectrum.jonswap.peak_omega;
        let peak_period = std::f64::consts::TAU / peak_omega;
        assert!(f64::from(s.loop_period) >= MIN_LOOPS_PER_PEAK * peak_period);
        assert!(s.validate().is_empty());
    }

    #[test]
    fn cascade_count_is_bounded() {
        let mut s = OceanSettings {
            cascades: Vec::new(),
            ..Default::default()
        };
        s.validate();
        assert_eq!(s.cascades.len(), 3);
        s.cascades = (0..6)
            .map(|i| OceanCascade {
                tile_length: 1000.0 / (i + 1) as f32,
            })
            .collect();
        assert_eq!(s.validate().len(), 1);
        assert_eq!(s.cascades.len(), MAX_CASCADES);
    }

    #[test]
    fn every_validated_setting_gives_a_finite_sea() {
        let extremes = [f32::NAN, f32::INFINITY, -f32::INFINITY, -1e30, 0.0, 1e30];
        for &v in &extremes {
            let mut s = OceanSettings {
                gravity: v,
                depth: OceanDepth::Finite(v),
                wind_speed: v,
                fetch: v,
                peak_enhancement: v,
                swell: v,
                spread_blend: v,
                short_wave_fade: v,
                choppiness: v,
                cascades: vec![OceanCascade { tile_length: v }],
                fft_size: 64,
                ..Default::default()
            };
            s.validate();
            let hs = OceanSea::new(&s).significant_wave_height;
            assert!(hs.is_finite() && hs >= 0.0, "value {v}: H_s = {hs}");
        }
    }
}
