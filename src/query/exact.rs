//! [`OceanWaveQuery`]: the exact CPU wave queries, for tools, tests and one-off questions.
//!
//! Takes the [`OceanSea`]; produces the water above any point at any time, every cascade
//! evaluated at its own N (or a given cap) whenever the time changes, the fields of the last time
//! cached.

use bevy::math::DVec2;

#[cfg(test)]
use super::sample::PointFields;
use super::{
    evaluate::Evaluator,
    sample::{OceanWaterSample, OceanWaveFields},
};
use crate::sea::OceanSea;

/// CPU wave queries for one sea, exact at any time: every cascade at its own N (see the
/// [module docs](super)). Evaluating a new time costs a full CPU transform of every cascade.
pub struct OceanWaveQuery {
    evaluator: Evaluator,
    fields: Option<OceanWaveFields>,
}

impl OceanWaveQuery {
    /// Builds the queries for a sea (the initial spectrum of every cascade, in f64, as the
    /// GPU's): the answers agree with the GPU textures to f32 rounding.
    pub fn new(sea: &OceanSea) -> Self {
        Self::with_resolution(sea, u32::MAX)
    }

    /// The queries at `resolution` texels per cascade at most (its own N when smaller): fewer
    /// waves, cheaper times.
    pub fn with_resolution(sea: &OceanSea, resolution: u32) -> Self {
        Self {
            evaluator: Evaluator::new(sea, resolution),
            fields: None,
        }
    }

    /// Evaluates the fields at `time` (s) unless they are cached for it.
    pub fn prepare(&mut self, time: f64) {
        if self.fields.as_ref().is_some_and(|f| f.time == time) {
            return;
        }
        self.fields = Some(self.evaluator.evaluate_parallel(time));
    }

    /// The fields of the last prepared time.
    pub fn fields(&self) -> Option<&OceanWaveFields> {
        self.fields.as_ref()
    }

    /// The water above each of `points` (world x, z in m) at `time` (s).
    pub fn sample_many(&mut self, points: &[DVec2], time: f64) -> Vec<OceanWaterSample> {
        self.prepare(time);
        let fields = self.fields.as_ref().expect("just prepared");
        fields.sample_many(points, time)
    }

    /// The water above `point` (world x, z in m) at `time` (s).
    pub fn sample(&mut self, point: DVec2, time: f64) -> OceanWaterSample {
        self.prepare(time);
        self.fields
            .as_ref()
            .expect("just prepared")
            .sample(point, time)
    }

    /// Every field at `world` at the prepared time, unmoved.
    #[cfg(test)]
    pub(super) fn fields_at(&self, world: DVec2) -> PointFields {
        self.fields
            .as_ref()
            .expect("prepare() before sampling")
            .fields_at(world, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        query::tests::settings,
        reference::{Field, ReferenceCascade},
    };

    #[test]
    fn at_texel_points_without_chop_the_height_is_the_reference_field() {
        let mut s = settings();
        s.choppiness = 0.0;
        let sea = OceanSea::new(&s);
        let mut query = OceanWaveQuery::new(&sea);
        let band = sea.bands[0];
        let reference =
            ReferenceCascade::new(&sea.spectrum, band, 64, s.seed, 0, f64::from(s.loop_period));
        // Cascade 0 alone at its texel points: subtract cascade 1 by sampling it separately.
        let fields = reference.fields(3.0);
        let other = ReferenceCascade::new(
            &sea.spectrum,
            sea.bands[1],
            64,
            s.seed,
            1,
            f64::from(s.loop_period),
        )
        .fields(3.0);
        for (i, j) in [(0u32, 0u32), (5, 9), (63, 17)] {
            let x0 = DVec2::new(f64::from(i), f64::from(j)) * (band.tile_length / 64.0);
            let sample = query.sample(x0, 3.0);
            // Cascade 1's contribution at x0, bilinear on its own grid.
            let t = x0 * (64.0 / sea.bands[1].tile_length);
            let (ci, cj) = (t.x.floor(), t.y.floor());
            let (fx, fz) = (t.x - ci, t.y - cj);
            let h1 = other.get(Field::Height);
            let at = |a: f64, b: f64| {
                let (a, b) = (a.rem_euclid(64.0) as usize, b.rem_euclid(64.0) as usize);
                h1[b * 64 + a]
            };
            let second = (at(ci, cj) * (1.0 - fx) + at(ci + 1.0, cj) * fx) * (1.0 - fz)
                + (at(ci, cj + 1.0) * (1.0 - fx) + at(ci + 1.0, cj + 1.0) * fx) * fz;
            let first = fields.get(Field::Height)[(j * 64 + i) as usize];
            assert!((sample.height - (first + second)).abs() < 1e-5);
            assert_eq!(sample.iterations, 0);
        }
    }

    #[test]
    fn on_a_current_the_queries_are_the_reference_and_still_loop() {
        let mut s = settings();
        s.choppiness = 0.0;
        s.current_speed = 2.5;
        s.current_direction = -40.0;
        s.cascades.truncate(1);
        let sea = OceanSea::new(&s);
        assert!(!sea.doppler[0].is_zero());
        let mut query = OceanWaveQuery::new(&sea);
        let reference = &ReferenceCascade::all(&sea)[0];
        let (time, eps) = (7.25, 1e-3);
        let (now, before, after) = (
            reference.fields(time),
            reference.fields(time - eps),
            reference.fields(time + eps),
        );
        let still = ReferenceCascade::new(&sea.spectrum, sea.bands[0], 64, s.seed, 0, 1000.0);
        let mut moved = 0.0f64;
        for (i, j) in [(0u32, 0u32), (5, 9), (63, 17), (30, 41)] {
            let at = (j * 64 + i) as usize;
            let x0 = DVec2::new(f64::from(i), f64::from(j)) * (sea.bands[0].tile_length / 64.0);
            let sample = query.sample(x0, time);
            let h = now.get(Field::Height)[at];
            assert!((sample.height - h).abs() < 1e-5, "{} vs {h}", sample.height);
            // The velocity is the time derivative of the Doppler-shifted height.
            let rate = (after.get(Field::Height)[at] - before.get(Field::Height)[at]) / (2.0 * eps);
            assert!(
                (sample.velocity.y - rate).abs() < 1e-3 * rate.abs().max(0.1),
                "{} vs {rate}",
                sample.velocity.y
            );
            let looped = query.sample(x0, time + f64::from(s.loop_period));
            assert!((looped.height - sample.height).abs() < 1e-9);
            moved = moved.max((h - still.fields(time).get(Field::Height)[at]).abs());
        }
        assert!(moved > 0.05, "the current changed nothing: {moved}");
    }

    #[test]
    fn queries_repeat_with_the_loop_period_and_the_tiles() {
        let s = settings();
        let mut query = OceanWaveQuery::new(&OceanSea::new(&s));
        let p = DVec2::new(12.3, -45.6);
        let a = query.sample(p, 10.0);
        let b = query.sample(p, 10.0 + f64::from(s.loop_period));
        assert!((a.height - b.height).abs() < 1e-9);
        // Shifting by the least common tile period (150 and 26 m: 1950 m) changes nothing.
        let c = query.sample(p + DVec2::new(1950.0, 0.0), 10.0);
        assert!(
            (a.height - c.height).abs() < 1e-9,
            "{} vs {}",
            a.height,
            c.height
        );
    }
}
