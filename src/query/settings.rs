//! [`OceanWaveQuerySettings`]: how the background queries evaluate the sea, with validation.
//!
//! Takes what a user sets; produces a valid resolution cap and CPU share (their ranges in the
//! table, [`ranges::QUERY_MAX_RESOLUTION`] and [`ranges::QUERY_CPU_SHARE`]).

use bevy::prelude::*;

use crate::settings::{Checker, OceanRange, OceanWarning, ranges};

/// The `max_resolution` that evaluates every cascade at its own N (the table's special value).
const OWN_SIZE: u32 = match ranges::QUERY_MAX_RESOLUTION.special {
    Some((value, ..)) => value as u32,
    None => panic!("QUERY_MAX_RESOLUTION has a special value"),
};

/// How [`OceanWaves`](super::OceanWaves) evaluates the sea. A resource; change it at any time.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct OceanWaveQuerySettings {
    /// Texels per side of each cascade's query fields, at most: a power of two in [16, 1024],
    /// or 0 for every cascade at its own N (exact to the drawn surface, but the cost grows with
    /// the quality level: four 512² cascades take about 25 ms of one core per new time).
    /// Default 128.
    pub max_resolution: u32,
    /// Share of one CPU core the background evaluation may take, in [0.01, 1]. Default 0.045
    /// (0.75 ms of a 16.7 ms frame); a new time is evaluated as often as that allows (on the
    /// 2-core machine of BENCHMARKS.md, a new time about every 65 ms at the medium level).
    pub cpu_share: f32,
}

impl Default for OceanWaveQuerySettings {
    fn default() -> Self {
        Self {
            max_resolution: ranges::QUERY_MAX_RESOLUTION.default as u32,
            cpu_share: ranges::QUERY_CPU_SHARE.default,
        }
    }
}

impl OceanWaveQuerySettings {
    /// Every range of this type, for tests and tools.
    pub const RANGES: &[OceanRange] = &ranges::QUERY;

    /// Clamps the fields into their ranges, warning once per changed field.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanWaveQuerySettings");
        c.clamp(&ranges::QUERY_CPU_SHARE, &mut self.cpu_share);
        c.fix_count(
            &ranges::QUERY_MAX_RESOLUTION,
            &mut self.max_resolution,
            "is not a power of two in",
            u32::next_power_of_two,
        );
        c.finish()
    }

    /// The resolution cap as texels (0: none).
    pub(super) fn cap(&self) -> u32 {
        if self.max_resolution == OWN_SIZE {
            u32::MAX
        } else {
            self.max_resolution
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ranges::checks;

    /// A new `f32` field without a range, or a range that `validate` misses, fails here.
    #[test]
    fn every_f32_field_has_a_range_and_every_range_is_validated() {
        checks::assert_every_f32_is_ranged(
            "OceanWaveQuerySettings",
            &OceanWaveQuerySettings::default(),
            OceanWaveQuerySettings::RANGES,
            &[],
            &[],
        );
        checks::assert_every_range_is_validated(
            "OceanWaveQuerySettings",
            OceanWaveQuerySettings::RANGES,
            &[],
            OceanWaveQuerySettings::validate,
        );
    }

    #[test]
    fn query_settings_are_validated() {
        let mut s = OceanWaveQuerySettings {
            max_resolution: 100,
            cpu_share: 2.0,
        };
        let warnings = s.validate();
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert_eq!((s.max_resolution, s.cpu_share), (128, 1.0));
        assert!(s.validate().is_empty());
        let mut exact = OceanWaveQuerySettings {
            max_resolution: 0,
            ..default()
        };
        assert!(exact.validate().is_empty());
        assert_eq!(exact.cap(), u32::MAX);
    }
}
