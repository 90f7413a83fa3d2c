//! Foam from the folding of the drawn surface, in plain Rust: the foam grid, the Jacobian of the
//! summed cascades on it, the per-second foam update, and a CPU mirror of the GPU's foam pass
//! (`src/sim/foam.wgsl`) for tests and calibration.
//!
//! Takes every cascade's displacement derivatives (λ∂D_x/∂x, λ∂D_z/∂z, λ∂D_x/∂z, with their box
//! mip chains) and produces the foam coverage on one grid over the first cascade's tile:
//!
//! - The cascades' tiles divide the first tile ([`crate::settings::OceanSettings::cascades`]),
//!   so the summed surface repeats over it and one grid holds its foam. The grid has
//!   [`foam_grid_size`] texels per side, as near [`FOAM_TEXEL`] metres each as a power of two
//!   allows.
//! - At each foam texel, each cascade is sampled (trilinear, from its box mips, by hand so the
//!   CPU mirror is exact) at the level whose texel is the foam texel's size ([`foam_lod`]):
//!   waves shorter than a foam texel are averaged out. The Jacobian of the sum is
//!   `J = (1 + ΣDxx)(1 + ΣDzz) − (ΣDxz)²`: folding is a property of the summed surface (one
//!   cascade alone rarely folds; docs/physics.md, *Foam*). Foam grows from J₁, the Jacobian of the
//!   physical surface (λ = 1, [`breaking_jacobian`]), not of the drawn one: the choppiness λ
//!   changes the look, not how much of the sea breaks. The foam texture keeps the drawn J_λ.
//! - Coverage f obeys `df/dt = −ζ f + G max(0, T − J₁)`, integrated exactly for a constant J over
//!   each step ([`OceanFoamStep`]), clamped to [0, 1]: the same at any frame rate.
//!
//! The threshold T and the growth G come from [`crate::sea::OceanBreaking`] (the sea state
//! and Monahan & O'Muircheartaigh's (1980) whitecap law); with them the whitecap fraction (area
//! with coverage above ½) of a fully developed sea is within ×[0.67, 1.5] of the law from 7 to
//! 26 m/s (docs/physics.md, *Foam* and *Laws the tests check*).

use crate::spectrum::positive;

/// The foam texel the calibration was made for, m: the default first tile (500 m) over 256.
pub const FOAM_TEXEL: f64 = 500.0 / 256.0;
/// Smallest foam grid.
pub const MIN_FOAM_SIZE: u32 = 64;
/// Largest foam grid.
pub const MAX_FOAM_SIZE: u32 = 1024;
/// Foam coverage above which a texel counts as whitecap (the whitecap fraction's threshold).
pub const WHITECAP_COVERAGE: f64 = 0.5;

/// Texels per side of the foam grid over a first tile of `first_tile` metres with `cascades`
/// cascades of `fft_size` texels: the power of two nearest (in log) to `first_tile /
/// FOAM_TEXEL`, with no more texels than [`FOAM_PER_WAVE_TEXEL`] times all the cascades' together
/// (the foam pass costs no more than the waves: 128² at the low level's 2 × 64², where 256²
/// doubled its step on lavapipe; 1024² for the storm preset's four 256² cascades on its 1800 m
/// tile, the calibration's 1.76 m texels), in [[`MIN_FOAM_SIZE`], [`MAX_FOAM_SIZE`]].
pub fn foam_grid_size(first_tile: f64, fft_size: u32, cascades: usize) -> u32 {
    let budget = u64::from(FOAM_PER_WAVE_TEXEL)
        * cascades.max(1) as u64
        * u64::from(fft_size)
        * u64::from(fft_size);
    let mut cap = MIN_FOAM_SIZE;
    while cap < MAX_FOAM_SIZE && u64::from(cap * 2).pow(2) <= budget {
        cap *= 2;
    }
    if !positive(first_tile) || !first_tile.is_finite() {
        return MIN_FOAM_SIZE;
    }
    let exponent = (first_tile / FOAM_TEXEL).log2().round().clamp(
        f64::from(MIN_FOAM_SIZE.ilog2()),
        f64::from(MAX_FOAM_SIZE.ilog2()),
    );
    (1u32 << exponent as u32).min(cap)
}

/// The foam grid has at most this many texels per texel of all the cascades together
/// ([`foam_grid_size`]). A cap by N alone could not serve both ends: at 2N the storm preset's
/// 1800 m tile got 3.5 m foam texels, which average out the short waves' folding and left it
/// 0.39 × Monahan's whitecaps; at 4N the low level's foam grid was 256², twice its step's time on
/// lavapipe.
pub const FOAM_PER_WAVE_TEXEL: u32 = 4;

/// The mip level of a cascade (tile `tile`, N texels) whose texel is a foam texel (first tile
/// `first_tile` over `foam_size`): log₂ of the ratio of the two texels, at least 0 (a cascade
/// coarser than the foam grid is magnified).
pub fn foam_lod(first_tile: f64, foam_size: u32, tile: f64, n: u32) -> f64 {
    ((first_tile / f64::from(foam_size)) / (tile / f64::from(n)))
        .log2()
        .max(0.0)
}

/// One step of the foam ODE for a constant Jacobian: `f ← retain · f + gain · max(0, T − J)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OceanFoamStep {
    /// e^{−ζΔt}.
    pub retain: f64,
    /// (G/ζ)(1 − e^{−ζΔt}), or G Δt for ζ = 0, 1/(unit of J).
    pub gain: f64,
}

impl OceanFoamStep {
    /// The step over `dt` seconds (its magnitude: time running backward still decays foam) of
    /// foam growing at `growth` coverage per second per unit of T − J and decaying at `decay`
    /// per second ([`crate::sea::OceanBreaking::growth`], `OceanFoamSettings::decay`).
    pub fn new(growth: f64, decay: f64, dt: f64) -> Self {
        let dt = dt.abs();
        let retain = (-decay * dt).exp();
        let gain = if decay * dt > 1e-9 {
            growth / decay * (1.0 - retain)
        } else {
            growth * dt
        };
        Self { retain, gain }
    }

    /// The coverage after the step from `coverage` under Jacobian `jacobian` and threshold
    /// `threshold`, in [0, 1].
    pub fn update(&self, coverage: f64, jacobian: f64, threshold: f64) -> f64 {
        (coverage * self.retain + self.gain * (threshold - jacobian).max(0.0)).clamp(0.0, 1.0)
    }
}

/// Longest foam step, s, whose foam has the statistics of a frame-rate simulation's: the
/// forcing max(0, T − J) at a texel changes within a short wave's period, and one step holds its
/// sample for the whole step. Measured on the CPU mirror, default sea, foam settled for five
/// decay times (`src/reference/whitecaps.rs`): steps of 0.5 s leave the mean coverage ×0.995
/// and the whitecap fraction ×1.03 of 0.1 s steps; steps of 1 s ×0.94 and ×1.65.
pub const FINE_FOAM_STEP: f64 = 0.5;
/// Longest step of a settling's early part, s: what it leaves is down to e^{−1} (the fine
/// part's [`FINE_SETTLING_DECAYS`]) by the time the settling ends.
pub const COARSE_FOAM_STEP: f64 = 1.0;
/// Foam decay times at the end of a settling stepped at most [`FINE_FOAM_STEP`] apart.
pub const FINE_SETTLING_DECAYS: f64 = 1.0;

/// The times of the steps that settle the foam for `settle` seconds before `end` at decay rate
/// `decay_rate` (ζ, 1/s), ascending, on the grid `end − j·dt` (j ≥ 1, whole): steps of at most
/// [`COARSE_FOAM_STEP`], then for the last [`FINE_SETTLING_DECAYS`] decay times steps of at most
/// [`FINE_FOAM_STEP`] (each a whole number of `dt`, at least one). Empty without decay (the
/// foam would never settle) or for `settle` ≤ 0. At the default decay (ζ = 0.1/s) and
/// dt = 0.2 s, five decay times take 65 steps instead of 250, and leave the foam's coverage and
/// whitecap fraction within a few per cent of steps of dt (tested on the mirror).
pub fn settling_times(end: f64, dt: f64, settle: f64, decay_rate: f64) -> Vec<f64> {
    if !(decay_rate > 0.0 && decay_rate.is_finite() && settle > 0.0 && dt > 0.0) {
        return Vec::new();
    }
    let steps = |seconds: f64| (seconds / dt - 1e-9).ceil().max(0.0) as u64;
    let stride = |longest: f64| ((longest / dt + 1e-9).floor() as u64).max(1) as usize;
    let total = steps(settle);
    let fine = steps(settle.min(FINE_SETTLING_DECAYS / decay_rate)).min(total);
    let mut grid: Vec<u64> = (fine + 1..=total)
        .rev()
        .step_by(stride(COARSE_FOAM_STEP))
        .collect();
    grid.extend((1..=fine).rev().step_by(stride(FINE_FOAM_STEP)));
    grid.iter().map(|&j| end - j as f64 * dt).collect()
}

/// The box mip chain of a periodic N×N field of `C` channels: level l is N/2^l per side, each
/// texel the mean of the 2×2 below it (as `mips.wgsl` builds them).
#[derive(Clone, Debug)]
pub struct MipChain<const C: usize> {
    /// Levels, finest first, row-major.
    pub levels: Vec<Vec<[f64; C]>>,
    /// N.
    pub n: u32,
}

impl<const C: usize> MipChain<C> {
    /// The chain of `field` (row-major, N×N, N a power of two).
    pub fn new(field: Vec<[f64; C]>, n: u32) -> Self {
        let mut levels = vec![field];
        let mut size = n as usize;
        while size > 1 {
            let below = levels.last().expect("level 0 exists");
            let half = size / 2;
            let mut level = vec![[0.0; C]; half * half];
            for y in 0..half {
                for x in 0..half {
                    let (a, b) = (
                        &below[2 * y * size + 2 * x..],
                        &below[(2 * y + 1) * size + 2 * x..],
                    );
                    let out = &mut level[y * half + x];
                    for c in 0..C {
                        out[c] = 0.25 * (a[0][c] + a[1][c] + b[0][c] + b[1][c]);
                    }
                }
            }
            levels.push(level);
            size = half;
        }
        Self { levels, n }
    }

    /// Bilinear sample of level `level` at texture coordinate `uv` (repeating), as
    /// `bilinear` in `src/sim/sampling.wgsl` (which the foam pass uses) does it.
    pub fn bilinear(&self, uv: [f64; 2], level: usize) -> [f64; C] {
        let level = level.min(self.levels.len() - 1);
        let size = (self.n as usize >> level).max(1);
        let texels = &self.levels[level];
        let px = uv[0].rem_euclid(1.0) * size as f64 - 0.5;
        let py = uv[1].rem_euclid(1.0) * size as f64 - 0.5;
        let (bx, by) = (px.floor(), py.floor());
        let (fx, fy) = (px - bx, py - by);
        let x0 = ((bx as i64).rem_euclid(size as i64)) as usize;
        let y0 = ((by as i64).rem_euclid(size as i64)) as usize;
        let (x1, y1) = ((x0 + 1) % size, (y0 + 1) % size);
        let (a, b) = (&texels[y0 * size + x0], &texels[y0 * size + x1]);
        let (c, d) = (&texels[y1 * size + x0], &texels[y1 * size + x1]);
        let mut out = [0.0; C];
        for k in 0..C {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bottom = c[k] + (d[k] - c[k]) * fx;
            out[k] = top + (bottom - top) * fy;
        }
        out
    }

    /// Trilinear sample at fractional level `lod` (clamped to the chain).
    pub fn trilinear(&self, uv: [f64; 2], lod: f64) -> [f64; C] {
        let top = (self.levels.len() - 1) as f64;
        let l = lod.clamp(0.0, top);
        let l0 = l.floor();
        let w = l - l0;
        let mut a = self.bilinear(uv, l0 as usize);
        if w == 0.0 {
            return a;
        }
        let b = self.bilinear(uv, (l0 as usize + 1).min(top as usize));
        for k in 0..C {
            a[k] += (b[k] - a[k]) * w;
        }
        a
    }
}

/// One cascade's displacement derivatives as the foam pass sees them.
#[derive(Clone, Debug)]
pub struct CascadeDerivatives {
    /// Tile side, m.
    pub tile: f64,
    /// (λ∂D_x/∂x, λ∂D_z/∂z, λ∂D_x/∂z) per texel, with their mips.
    pub chain: MipChain<3>,
}

/// The sums (ΣDxx, ΣDzz, ΣDxz) of every cascade's λ-scaled derivatives at every texel of the
/// foam grid (`foam_size` over `first_tile`), row-major: what `foam.wgsl` samples. The same
/// arithmetic as [`MipChain::trilinear`] at each texel, with each axis's texel indices and
/// fractions computed once per column (the grid is separable).
pub fn summed_derivatives(
    cascades: &[CascadeDerivatives],
    first_tile: f64,
    foam_size: u32,
) -> Vec<[f64; 3]> {
    let size = foam_size as usize;
    let spacing = first_tile / f64::from(foam_size);
    let mut sums = vec![[0.0; 3]; size * size];
    for cascade in cascades {
        let chain = &cascade.chain;
        let lod = foam_lod(first_tile, foam_size, cascade.tile, chain.n);
        let top = (chain.levels.len() - 1) as f64;
        let l = lod.clamp(0.0, top);
        let l0 = l.floor();
        let weight = l - l0;
        let offset = 0.5 / f64::from(chain.n);
        let coordinates: Vec<f64> = (0..size)
            .map(|i| i as f64 * spacing / cascade.tile + offset)
            .collect();
        let first = AxisTaps::new(chain, l0 as usize, &coordinates);
        let second = (weight != 0.0)
            .then(|| AxisTaps::new(chain, (l0 as usize + 1).min(top as usize), &coordinates));
        for y in 0..size {
            for x in 0..size {
                let mut d = first.sample(chain, x, y);
                if let Some(second) = &second {
                    let b = second.sample(chain, x, y);
                    for k in 0..3 {
                        d[k] += (b[k] - d[k]) * weight;
                    }
                }
                let sum = &mut sums[y * size + x];
                for k in 0..3 {
                    sum[k] += d[k];
                }
            }
        }
    }
    sums
}

/// One mip level's bilinear taps along an axis of the foam grid: for each foam column, the
/// two texel indices and the fraction between them, as [`MipChain::bilinear`] computes them.
struct AxisTaps {
    level: usize,
    size: usize,
    taps: Vec<(usize, usize, f64)>,
}

impl AxisTaps {
    fn new<const C: usize>(chain: &MipChain<C>, level: usize, coordinates: &[f64]) -> Self {
        let level = level.min(chain.levels.len() - 1);
        let size = (chain.n as usize >> level).max(1);
        let taps = coordinates
            .iter()
            .map(|&u| {
                let p = u.rem_euclid(1.0) * size as f64 - 0.5;
                let b = p.floor();
                let i0 = ((b as i64).rem_euclid(size as i64)) as usize;
                (i0, (i0 + 1) % size, p - b)
            })
            .collect();
        Self { level, size, taps }
    }

    /// [`MipChain::bilinear`] at foam texel (x, y).
    fn sample(&self, chain: &MipChain<3>, x: usize, y: usize) -> [f64; 3] {
        let texels = &chain.levels[self.level];
        let ((x0, x1, fx), (y0, y1, fy)) = (self.taps[x], self.taps[y]);
        let (a, b) = (&texels[y0 * self.size + x0], &texels[y0 * self.size + x1]);
        let (c, d) = (&texels[y1 * self.size + x0], &texels[y1 * self.size + x1]);
        let mut out = [0.0; 3];
        for k in 0..3 {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bottom = c[k] + (d[k] - c[k]) * fx;
            out[k] = top + (bottom - top) * fy;
        }
        out
    }
}

/// The Jacobian of the drawn surface from the λ-scaled derivative sums:
/// `(1 + ΣDxx)(1 + ΣDzz) − (ΣDxz)²` (the foam texture's second channel).
pub fn drawn_jacobian([xx, zz, xz]: [f64; 3]) -> f64 {
    (1.0 + xx) * (1.0 + zz) - xz * xz
}

/// The Jacobian foam grows from: that of the physical (Lagrangian, λ = 1) surface, from the
/// λ-scaled sums of the drawn one. The choppiness λ is an artistic exaggeration of the
/// horizontal displacement; how much of the sea breaks is a property of the sea state (the
/// calibration against Monahan's whitecaps holds at any λ: at λ = 1.2 the drawn surface's
/// Jacobian would put whitecaps on 3.9 times Monahan's share of a gale). Foam still lies where
/// the drawn surface compresses (J_λ and J₁ are smallest at nearly the same crests). At λ = 0 the
/// displacement fields are not computed and there is no foam.
pub fn breaking_jacobian([xx, zz, xz]: [f64; 3], choppiness: f64) -> f64 {
    if choppiness <= 0.0 {
        return 1.0;
    }
    let inverse = 1.0 / choppiness;
    drawn_jacobian([xx * inverse, zz * inverse, xz * inverse])
}

/// The Jacobian of the drawn surface at every texel of the foam grid, row-major: what
/// `foam.wgsl` writes to the foam texture's second channel.
pub fn summed_jacobian(
    cascades: &[CascadeDerivatives],
    first_tile: f64,
    foam_size: u32,
) -> Vec<f64> {
    summed_derivatives(cascades, first_tile, foam_size)
        .into_iter()
        .map(drawn_jacobian)
        .collect()
}

/// Fraction of the texels whose coverage exceeds [`WHITECAP_COVERAGE`].
pub fn whitecap_fraction(coverage: &[f64]) -> f64 {
    if coverage.is_empty() {
        return 0.0;
    }
    coverage.iter().filter(|&&f| f > WHITECAP_COVERAGE).count() as f64 / coverage.len() as f64
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_settling_steps_coarse_then_fine_on_the_grid() {
        let (end, dt, zeta) = (3.0, 0.2, 0.1);
        let times = settling_times(end, dt, 50.0, zeta);
        // 40 s of 1 s steps, then 10 s of 0.4 s steps.
        assert_eq!(times.len(), 40 + 25);
        assert!((times[0] - (end - 50.0)).abs() < 1e-9);
        for pair in times.windows(2) {
            let step = pair[1] - pair[0];
            // A step belongs to the part it starts in.
            let fine = pair[0] > end - 10.0 - 1e-9;
            let longest = if fine {
                FINE_FOAM_STEP
            } else {
                COARSE_FOAM_STEP
            };
            assert!(
                step > 0.0 && step <= longest + 1e-9,
                "{step} at {}",
                pair[1]
            );
        }
        for &t in &times {
            let j = (end - t) / dt;
            assert!((j - j.round()).abs() < 1e-6 && j > 0.5, "{t}");
        }
        // Steps longer than the limits: every grid step.
        assert_eq!(settling_times(end, 5.0, 50.0, zeta).len(), 10);
        assert!(settling_times(end, dt, 0.0, zeta).is_empty());
        assert!(settling_times(end, dt, 50.0, 0.0).is_empty());
        assert!(settling_times(end, dt, 50.0, f64::NAN).is_empty());
    }

    use super::*;

    #[test]
    fn the_grid_is_near_two_metres_a_texel() {
        assert_eq!(foam_grid_size(500.0, 256, 3), 256);
        assert_eq!(foam_grid_size(1800.0, 512, 1), 1024);
        assert_eq!(foam_grid_size(120.0, 256, 2), 64);
        assert_eq!(foam_grid_size(1e5, 1024, 4), MAX_FOAM_SIZE);
        assert_eq!(foam_grid_size(f64::NAN, 256, 3), MIN_FOAM_SIZE);
        // Capped by the waves' texels: the low level's 2 × 64² get 128², one 64² cascade 128²,
        // medium's 3 × 128² 256², the storm's 4 × 256² 1024².
        assert_eq!(foam_grid_size(500.0, 64, 2), 128);
        assert_eq!(foam_grid_size(1800.0, 64, 1), 128);
        assert_eq!(foam_grid_size(1800.0, 128, 3), 256);
        assert_eq!(foam_grid_size(1800.0, 256, 4), 1024);
        assert_eq!(foam_grid_size(1800.0, 256, 3), 512);
        // Cascade 0 of the default sea at level 0, cascade 1 (a sixth of the tile) at log₂ 6.
        assert_eq!(foam_lod(500.0, 256, 500.0, 256), 0.0);
        assert!((foam_lod(500.0, 256, 500.0 / 6.0, 256) - 6f64.log2()).abs() < 1e-12);
        assert_eq!(foam_lod(500.0, 256, 500.0, 64), 0.0);
    }

    #[test]
    fn foam_steps_are_the_same_at_any_frame_rate() {
        // The default sea's growth per unit of J (1.6/s per σ_J of about 0.1) and decay.
        let (growth, decay, threshold) = (16.0, 0.1, 0.78);
        // One simulated second under a constant J, at 30, 60 and 144 steps.
        let run = |steps: u32| {
            let step = OceanFoamStep::new(growth, decay, 1.0 / f64::from(steps));
            (0..steps).fold(0.0, |f, _| step.update(f, threshold - 0.05, threshold))
        };
        let (a, b, c) = (run(30), run(60), run(144));
        assert!(
            (a - b).abs() < 1e-12 && (b - c).abs() < 1e-12,
            "{a} {b} {c}"
        );
        // Growth that does not saturate in one step: a 30 fps step at J = T − 0.1 adds 0.05.
        let one =
            OceanFoamStep::new(growth, decay, 1.0 / 30.0).update(0.0, threshold - 0.1, threshold);
        assert!(one > 0.0 && one < 0.1, "{one}");
        // Decay alone is e^{−ζt}.
        let step = OceanFoamStep::new(growth, decay, 2.0);
        assert!((step.update(0.5, 2.0, threshold) - 0.5 * (-0.2f64).exp()).abs() < 1e-8);
        // No decay: plain growth.
        let step = OceanFoamStep::new(growth, 0.0, 0.1);
        assert!((step.gain - growth * 0.1).abs() < 1e-12);
    }

    /// The separable sampling of the foam grid is [`MipChain::trilinear`] at every texel, bit
    /// for bit.
    #[test]
    fn summed_derivatives_are_the_trilinear_samples() {
        let n = 16;
        let field = |seed: f64| -> Vec<[f64; 3]> {
            (0..n * n)
                .map(|at| {
                    let v = f64::from(at) * seed;
                    [v.sin(), (1.7 * v).cos(), (0.3 * v).sin()]
                })
                .collect()
        };
        let cascades = [(40.0, 0.37), (40.0 / 6.0, 0.71), (40.0 / 9.0, 1.3)].map(|(tile, seed)| {
            CascadeDerivatives {
                tile,
                chain: MipChain::new(field(seed), n),
            }
        });
        let (first_tile, foam_size) = (40.0, 32);
        let fast = summed_derivatives(&cascades, first_tile, foam_size);
        let spacing = first_tile / f64::from(foam_size);
        for (at, sum) in fast.iter().enumerate() {
            let x = [(at % 32) as f64 * spacing, (at / 32) as f64 * spacing];
            let mut expected = [0.0; 3];
            for c in &cascades {
                let offset = 0.5 / f64::from(c.chain.n);
                let uv = [x[0] / c.tile + offset, x[1] / c.tile + offset];
                let d = c
                    .chain
                    .trilinear(uv, foam_lod(first_tile, foam_size, c.tile, c.chain.n));
                for k in 0..3 {
                    expected[k] += d[k];
                }
            }
            assert_eq!(*sum, expected, "texel {at}");
        }
    }

    #[test]
    fn trilinear_sampling_of_box_mips() {
        let n = 8;
        // A periodic ramp in x: level 0 texel i holds i.
        let field: Vec<[f64; 1]> = (0..n * n).map(|at| [f64::from(at % n)]).collect();
        let chain = MipChain::new(field, n);
        assert_eq!(chain.levels.len(), 4);
        assert_eq!(chain.levels[1][0], [0.5]);
        // Texel centres are at (i + ½)/size.
        assert!((chain.bilinear([2.5 / 8.0, 0.0], 0)[0] - 2.0).abs() < 1e-12);
        assert!((chain.bilinear([1.0 / 8.0, 0.5], 1)[0] - 0.5).abs() < 1e-12);
        let mid = chain.trilinear([2.5 / 8.0, 0.0], 0.5)[0];
        assert!((mid - 0.5 * (2.0 + chain.bilinear([2.5 / 8.0, 0.0], 1)[0])).abs() < 1e-12);
    }
}
