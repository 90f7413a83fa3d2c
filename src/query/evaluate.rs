//! The CPU evaluator: every cascade's eight fields and three time derivatives at any time, from
//! the same initial spectrum, integer frequencies and phase ticks as the GPU.
//!
//! Takes the [`OceanSea`] (through the f64 reference's cascades, [`ReferenceCascade`]) and a
//! resolution cap; produces [`OceanWaveFields`] at a time: phases in f64 as the reference, the six
//! packed inverse FFTs in f32 (rustfft) as the GPU's, each cascade on its own thread or one after
//! another.

use std::sync::Arc;

use bevy::math::DVec2;
use rustfft::{
    Fft, FftPlanner,
    num_complex::{Complex32, Complex64},
};

use super::sample::{FieldGrid, OceanWaveFields, Texel};
use crate::{
    reference::ReferenceCascade,
    sea::OceanSea,
    spectrum::{
        self,
        phase::{phase, time_ticks, wrapped_index},
    },
};

/// Packed complex transforms per cascade: eight fields and three time derivatives, two real
/// fields per transform (each field's spectrum is Hermitian): (h, ∂D_x/∂z), (∂h/∂x, ∂h/∂z),
/// (D_x, D_z), (∂D_x/∂x, ∂D_z/∂z), (∂h/∂t, ∂D_x/∂t), (∂D_z/∂t, 0).
const GRIDS: usize = 6;

/// One active bin of a cascade's spectrum, with everything its evolution needs.
#[derive(Clone, Copy, Debug)]
struct QueryBin {
    /// Row-major index j·n + i in the query grid.
    at: u32,
    /// h₀(k⃗), m.
    h0: Complex64,
    /// conj(h₀(−k⃗)), m.
    partner: Complex64,
    /// Its frequency's slot in [`QueryCascade::frequencies`] (bins of one ring share one).
    slot: u32,
    /// The partner −k⃗'s frequency slot (the bin's own, unless a current shifts them apart).
    partner_slot: u32,
    /// k⃗, rad/m.
    k: DVec2,
    /// 1/|k⃗|, m.
    inverse_k: f64,
}

/// One cascade prepared for evaluation at any time: its non-zero bins on its query grid, the
/// FFT plan and scratch grids.
struct QueryCascade {
    n: usize,
    tile_length: f64,
    bins: Vec<QueryBin>,
    /// The distinct quantised frequency indices of the bins and their partners
    /// (ω = index · 2π/T), ascending.
    frequencies: Vec<i64>,
    /// Per frequency slot, e^{iφ} at the time being evaluated.
    rotations: Vec<Complex64>,
    fft: Arc<dyn Fft<f32>>,
    grids: [Vec<Complex32>; GRIDS],
    transposed: Vec<Complex32>,
    scratch: Vec<Complex32>,
}

impl QueryCascade {
    /// The cascade on a grid of `resolution` texels per side (its own N when that is smaller):
    /// bins beyond the grid's Nyquist wavenumber are left out.
    fn new(reference: &ReferenceCascade, resolution: u32) -> Self {
        let n = reference.n;
        let q = resolution.clamp(2, n).next_power_of_two().min(n);
        let half = (q / 2) as i32;
        let mut bins = Vec::new();
        let mut indices = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (si, sj) = (spectrum::signed_index(i, n), spectrum::signed_index(j, n));
                // The query grid's Nyquist row and column have no partner on it.
                if q < n && (si.abs() >= half || sj.abs() >= half) {
                    continue;
                }
                let at = (j * n + i) as usize;
                let partner = (((n - j) % n) * n + (n - i) % n) as usize;
                let (h0, h0_partner) = (reference.h0[at], reference.h0[partner]);
                if h0 == Complex64::ZERO && h0_partner == Complex64::ZERO {
                    continue;
                }
                let k = spectrum::wave_vector(i, j, n, reference.band.tile_length);
                let (qi, qj) = (
                    si.rem_euclid(q as i32) as u32,
                    sj.rem_euclid(q as i32) as u32,
                );
                indices.push(reference.bin_indices(i, j));
                bins.push(QueryBin {
                    at: qj * q + qi,
                    h0,
                    partner: h0_partner.conj(),
                    slot: 0,
                    partner_slot: 0,
                    k,
                    inverse_k: if k == DVec2::ZERO {
                        0.0
                    } else {
                        k.length().recip()
                    },
                });
            }
        }
        // Bins of one ring share a frequency (without a current): each distinct one is rotated
        // once per time.
        let mut frequencies: Vec<i64> = indices.iter().flat_map(|&(a, b)| [a, b]).collect();
        frequencies.sort_unstable();
        frequencies.dedup();
        let slot = |index: &i64| {
            frequencies
                .binary_search(index)
                .expect("every index is in the table") as u32
        };
        for (bin, (index, partner)) in bins.iter_mut().zip(&indices) {
            bin.slot = slot(index);
            bin.partner_slot = slot(partner);
        }
        let fft = FftPlanner::new().plan_fft_inverse(q as usize);
        let len = (q * q) as usize;
        Self {
            n: q as usize,
            tile_length: reference.band.tile_length,
            bins,
            rotations: vec![Complex64::ZERO; frequencies.len()],
            frequencies,
            scratch: vec![Complex32::ZERO; fft.get_inplace_scratch_len()],
            fft,
            grids: std::array::from_fn(|_| vec![Complex32::ZERO; len]),
            transposed: vec![Complex32::ZERO; len],
        }
    }

    /// The fields at `time` (s) (the reference's conventions, [`crate::reference`]): phases in
    /// f64 exactly as the reference (one rotation per distinct frequency), transforms in f32 as
    /// on the GPU.
    fn evaluate(&mut self, time: f64, period: f64) -> FieldGrid {
        let ticks = time_ticks(time, period);
        let omega0 = std::f64::consts::TAU / period;
        for grid in &mut self.grids {
            grid.fill(Complex32::ZERO);
        }
        for (rotation, &index) in self.rotations.iter_mut().zip(&self.frequencies) {
            *rotation = Complex64::from_polar(1.0, phase(wrapped_index(index), ticks));
        }
        let f32s = |c: Complex64| Complex32::new(c.re as f32, c.im as f32);
        for bin in &self.bins {
            let (slot, partner_slot) = (bin.slot as usize, bin.partner_slot as usize);
            let rotation = self.rotations[slot];
            let (forward, backward) = (
                bin.h0 * rotation.conj(),
                bin.partner * self.rotations[partner_slot],
            );
            let h = forward + backward;
            let omega = self.frequencies[slot] as f64 * omega0;
            let rate = if slot == partner_slot {
                Complex64::new(0.0, omega) * (backward - forward)
            } else {
                let partner_omega = self.frequencies[partner_slot] as f64 * omega0;
                Complex64::new(0.0, 1.0) * (backward * partner_omega - forward * omega)
            };
            let (kx, kz, r) = (bin.k.x, bin.k.y, bin.inverse_k);
            let at = bin.at as usize;
            self.grids[0][at] = f32s(h * Complex64::new(1.0, -kx * kz * r));
            self.grids[1][at] = f32s(h * Complex64::new(-kz, kx));
            self.grids[2][at] = f32s(h * Complex64::new(-kz * r, kx * r));
            self.grids[3][at] = f32s(h * Complex64::new(-kx * kx * r, -kz * kz * r));
            self.grids[4][at] = f32s(rate * Complex64::new(1.0 - kx * r, 0.0));
            self.grids[5][at] = f32s(rate * Complex64::new(0.0, kz * r));
        }
        let n = self.n;
        let mut texels = vec![Texel::default(); n * n];
        for (g, grid) in self.grids.iter_mut().enumerate() {
            // Rows (along x), transpose, rows again (along z); the result stays transposed.
            self.fft.process_with_scratch(grid, &mut self.scratch);
            transpose(grid, &mut self.transposed, n);
            self.fft
                .process_with_scratch(&mut self.transposed, &mut self.scratch);
            for (texel, value) in texels.iter_mut().zip(&self.transposed) {
                texel.0[2 * g] = value.re;
                texel.0[2 * g + 1] = value.im;
            }
        }
        FieldGrid {
            n,
            tile_length: self.tile_length,
            texels,
        }
    }
}

/// `to[i·n + j] = from[j·n + i]`, in cache-sized blocks.
fn transpose(from: &[Complex32], to: &mut [Complex32], n: usize) {
    const BLOCK: usize = 16;
    for jb in (0..n).step_by(BLOCK) {
        for ib in (0..n).step_by(BLOCK) {
            for j in jb..(jb + BLOCK).min(n) {
                for i in ib..(ib + BLOCK).min(n) {
                    to[i * n + j] = from[j * n + i];
                }
            }
        }
    }
}

/// Evaluates a sea's fields at any time: every cascade, at a bounded resolution.
pub(super) struct Evaluator {
    cascades: Vec<QueryCascade>,
    choppiness: f64,
    period: f64,
}

impl Evaluator {
    /// The evaluator of `sea`'s cascades on grids of `resolution` texels per side at most.
    pub(super) fn new(sea: &OceanSea, resolution: u32) -> Self {
        Self {
            cascades: ReferenceCascade::all(sea)
                .iter()
                .map(|reference| QueryCascade::new(reference, resolution))
                .collect(),
            choppiness: f64::from(sea.settings.choppiness),
            period: sea.loop_period(),
        }
    }

    /// Every cascade at `time`, one after another on this thread.
    pub(super) fn evaluate(&mut self, time: f64) -> OceanWaveFields {
        let period = self.period;
        OceanWaveFields {
            time,
            choppiness: self.choppiness,
            cascades: self
                .cascades
                .iter_mut()
                .map(|c| c.evaluate(time, period))
                .collect(),
        }
    }

    /// Every cascade at `time`, one thread each (plain threads: no task pool is blocked on).
    pub(super) fn evaluate_parallel(&mut self, time: f64) -> OceanWaveFields {
        let period = self.period;
        let cascades = std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .cascades
                .iter_mut()
                .map(|c| scope.spawn(move || c.evaluate(time, period)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a cascade's evaluation"))
                .collect()
        });
        OceanWaveFields {
            time,
            choppiness: self.choppiness,
            cascades,
        }
    }
}

#[cfg(test)]
mod tests {
    use bevy::math::{DVec2, DVec3};

    use crate::{
        query::{OceanWaveQuery, tests::settings},
        reference::{Field, ReferenceCascade},
        sea::OceanSea,
        settings::OceanSettings,
    };

    #[test]
    fn every_field_at_texel_points_is_the_reference_field() {
        let mut s = settings();
        s.cascades.truncate(1);
        s.validate();
        let sea = OceanSea::new(&s);
        let mut query = OceanWaveQuery::new(&sea);
        let reference = &ReferenceCascade::all(&sea)[0];
        let time = 7.25;
        let (fields, velocity) = (reference.fields(time), reference.velocity_fields(time));
        query.prepare(time);
        let lambda = f64::from(s.choppiness);
        let spacing = reference.band.tile_length / 64.0;
        for (i, j) in [(0u32, 0u32), (5, 9), (63, 17), (31, 32)] {
            let at = (j * 64 + i) as usize;
            let got = query.fields_at(DVec2::new(f64::from(i), f64::from(j)) * spacing);
            let want = |f: Field| fields.get(f)[at];
            let pairs = [
                (got.height, want(Field::Height)),
                (got.displacement.x, want(Field::DisplacementX)),
                (got.displacement.y, want(Field::DisplacementZ)),
                (got.slope.x, want(Field::SlopeX)),
                (got.slope.y, want(Field::SlopeZ)),
                (got.dx_dx, want(Field::DxDx)),
                (got.dz_dz, want(Field::DzDz)),
                (got.dx_dz, want(Field::DxDz)),
                (got.velocity.y, velocity[0][at]),
                (got.velocity.x, lambda * velocity[1][at]),
                (got.velocity.z, lambda * velocity[2][at]),
            ];
            for (k, (a, b)) in pairs.into_iter().enumerate() {
                // f32 transforms (as on the GPU) against the f64 reference.
                assert!(
                    (a - b).abs() < 1e-5 * (1.0 + b.abs()),
                    "field {k} at ({i}, {j}): {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn velocity_moves_the_surface_point() {
        // The surface point of a fixed source x⃗₀ moves with the sampled velocity.
        let s = settings();
        let mut query = OceanWaveQuery::new(&OceanSea::new(&s));
        // ε balances f32 rounding of the fields (~1e-7 m / ε) against the O((ωε)²) truncation.
        let (t, eps) = (20.0, 1e-2);
        let lambda = f64::from(s.choppiness);
        for i in 0..20 {
            let p = DVec2::new(f64::from(i) * 13.1, f64::from(i) * -7.7);
            let sample = query.sample(p, t);
            let x0 = sample.source;
            query.prepare(t + eps);
            let ahead = query.fields_at(x0);
            query.prepare(t - eps);
            let behind = query.fields_at(x0);
            let fd = DVec3::new(
                lambda * (ahead.displacement.x - behind.displacement.x),
                ahead.height - behind.height,
                lambda * (ahead.displacement.y - behind.displacement.y),
            ) / (2.0 * eps);
            assert!(
                (fd - sample.velocity).length() < 2e-3 * sample.velocity.length().max(0.1),
                "{fd} vs {}",
                sample.velocity
            );
        }
    }

    #[test]
    fn a_capped_resolution_leaves_out_only_short_waves() {
        // 256² cascades queried at 64²: the long waves are the same, the heights close.
        let settings = OceanSettings {
            fft_size: 256,
            ..settings()
        };
        let sea = OceanSea::new(&settings);
        let mut full = OceanWaveQuery::new(&sea);
        let mut capped = OceanWaveQuery::with_resolution(&sea, 64);
        let (mut worst, mut sum2) = (0.0f64, 0.0);
        for i in 0..200 {
            let p = DVec2::new(f64::from(i) * 5.3, f64::from(i % 17) * 9.1);
            let d = capped.sample(p, 12.0).height - full.sample(p, 12.0).height;
            worst = worst.max(d.abs());
            sum2 += d * d;
        }
        let rms = (sum2 / 200.0).sqrt();
        assert!(rms < 0.1 * sea.significant_wave_height && worst < sea.significant_wave_height);
        assert!(worst > 0.0, "the cap left nothing out");
    }
}
