//! The CPU reference simulation, in f64 (docs/physics.md, *Choppy displacement and the Jacobian*
//! and *FFT*; Tessendorf 2004).
//!
//! Takes the spectrum of [`crate::spectrum`] for one cascade and produces, at any simulated
//! time, the eight real fields of the GPU simulation on the cascade's N×N grid, by inverse FFT
//! (rustfft):
//!
//! | field | spectrum (ĥ = ĥ(k⃗, t)) |
//! | --- | --- |
//! | height h | ĥ |
//! | displacement D_x, D_z | i k_x/k ĥ, i k_z/k ĥ |
//! | slopes ∂h/∂x, ∂h/∂z | i k_x ĥ, i k_z ĥ |
//! | ∂D_x/∂x, ∂D_z/∂z | −k_x²/k ĥ, −k_z²/k ĥ |
//! | ∂D_x/∂z = ∂D_z/∂x | −k_x k_z/k ĥ |
//!
//! with `ĥ(k⃗, t) = h₀(k⃗) e^{−iφ} + conj(h₀(−k⃗)) e^{iφ}`, φ = ω t from [`crate::spectrum::phase`].
//! Conventions (docs/physics.md, *Conventions*; both are the opposite signs of Tessendorf's
//! notation): a wave of h₀(k⃗) travels *along* k⃗, and D has the sign of a Gerstner wave, so a
//! positive choppiness λ sharpens crests: the surface point of texel x⃗ is
//! `(x + λD_x, h, z + λD_z)`, and the Jacobian of that map,
//! `J = (1 + λ ∂D_x/∂x)(1 + λ ∂D_z/∂z) − (λ ∂D_x/∂z)²`, is below 1 on crests.
//!
//! Eight real fields take four complex transforms: each field's spectrum is Hermitian, so
//! `IFFT(Â + iB̂) = A + iB` carries two (docs/physics.md, *FFT*). The packing is the GPU's:
//! (h, ∂D_x/∂z), (∂h/∂x, ∂h/∂z), (D_x, D_z), (∂D_x/∂x, ∂D_z/∂z).
//!
//! This is the ground truth of the GPU tests and benchmarks and the basis of CPU wave queries.

use bevy::math::DVec2;
use rustfft::{FftPlanner, num_complex::Complex64};

use crate::{
    foam::{
        CascadeDerivatives, MipChain, OceanFoamStep, breaking_jacobian, drawn_jacobian,
        summed_derivatives,
    },
    sea::OceanSea,
    spectrum::{
        self, CascadeBand, SpectrumParams,
        phase::{OceanDopplerSteps, frequency_index_table, phase, time_ticks, wrapped_index},
    },
};

/// Index of each packed complex field: real part and imaginary part.
pub const PACKED_FIELDS: [(Field, Field); 4] = [
    (Field::Height, Field::DxDz),
    (Field::SlopeX, Field::SlopeZ),
    (Field::DisplacementX, Field::DisplacementZ),
    (Field::DxDx, Field::DzDz),
];

/// The eight real fields of a cascade.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// Height h, m.
    Height,
    /// Horizontal displacement D_x (before the choppiness λ), m.
    DisplacementX,
    /// Horizontal displacement D_z (before the choppiness λ), m.
    DisplacementZ,
    /// Slope ∂h/∂x, dimensionless.
    SlopeX,
    /// Slope ∂h/∂z, dimensionless.
    SlopeZ,
    /// ∂D_x/∂x, dimensionless.
    DxDx,
    /// ∂D_z/∂z, dimensionless.
    DzDz,
    /// ∂D_x/∂z = ∂D_z/∂x, dimensionless.
    DxDz,
}

impl Field {
    /// Every field, in declaration order.
    pub const ALL: [Field; 8] = [
        Field::Height,
        Field::DisplacementX,
        Field::DisplacementZ,
        Field::SlopeX,
        Field::SlopeZ,
        Field::DxDx,
        Field::DzDz,
        Field::DxDz,
    ];

    /// The factor that turns ĥ(k⃗) into this field's spectrum.
    pub fn spectral_factor(self, k: DVec2) -> Complex64 {
        let k_len = k.length();
        if k_len == 0.0 {
            return Complex64::new(if self == Field::Height { 1.0 } else { 0.0 }, 0.0);
        }
        match self {
            Field::Height => Complex64::new(1.0, 0.0),
            Field::DisplacementX => Complex64::new(0.0, k.x / k_len),
            Field::DisplacementZ => Complex64::new(0.0, k.y / k_len),
            Field::SlopeX => Complex64::new(0.0, k.x),
            Field::SlopeZ => Complex64::new(0.0, k.y),
            Field::DxDx => Complex64::new(-k.x * k.x / k_len, 0.0),
            Field::DzDz => Complex64::new(-k.y * k.y / k_len, 0.0),
            Field::DxDz => Complex64::new(-k.x * k.y / k_len, 0.0),
        }
    }
}

/// One cascade of the reference simulation: its initial spectrum and frequency indices.
#[derive(Clone, Debug)]
pub struct ReferenceCascade {
    /// FFT size N (texels per side).
    pub n: u32,
    /// The cascade's tile and wavenumber band.
    pub band: CascadeBand,
    /// Loop period T, s.
    pub period: f64,
    /// h₀(k⃗), row-major, m.
    pub h0: Vec<Complex64>,
    /// Quantised frequency index of each bin (ω = n·2π/T), from
    /// [`frequency_index_table`] as on the GPU.
    pub frequency_index: Vec<u32>,
    /// The current's Doppler shift ([`OceanDopplerSteps`]; zero from [`Self::new`], the sea's
    /// from [`Self::all`]): bin k⃗ evolves at index n₀ + d(k⃗), its partner −k⃗ at n₀ − d(k⃗).
    pub doppler: OceanDopplerSteps,
}

/// The eight fields of a cascade at one time, each row-major N×N (row = z, column = x).
#[derive(Clone, Debug)]
pub struct ReferenceFields {
    /// FFT size N.
    pub n: u32,
    /// Fields in the order of [`Field::ALL`].
    pub fields: [Vec<f64>; 8],
}

impl ReferenceFields {
    /// One field.
    pub fn get(&self, field: Field) -> &[f64] {
        &self.fields[field as usize]
    }

    /// The Jacobian determinant of the choppy displacement at every texel.
    pub fn jacobian(&self, choppiness: f64) -> Vec<f64> {
        let (xx, zz, xz) = (
            self.get(Field::DxDx),
            self.get(Field::DzDz),
            self.get(Field::DxDz),
        );
        (0..xx.len())
            .map(|i| {
                (1.0 + choppiness * xx[i]) * (1.0 + choppiness * zz[i])
                    - (choppiness * xz[i]) * (choppiness * xz[i])
            })
            .collect()
    }
}

impl ReferenceCascade {
    /// Every cascade of `sea`.
    pub fn all(sea: &OceanSea) -> Vec<Self> {
        sea.bands
            .iter()
            .enumerate()
            .map(|(c, &band)| Self {
                doppler: sea.doppler[c],
                ..Self::new(
                    &sea.spectrum,
                    band,
                    sea.fft_size(),
                    sea.settings.seed,
                    c as u32,
                    sea.loop_period(),
                )
            })
            .collect()
    }

    /// Builds cascade `cascade` of an ocean with the given spectrum, seed and loop period (s).
    pub fn new(
        params: &SpectrumParams,
        band: CascadeBand,
        n: u32,
        seed: u32,
        cascade: u32,
        period: f64,
    ) -> Self {
        let h0 = spectrum::initial_spectrum(params, &band, n, seed, cascade);
        let table = frequency_index_table(&params.dispersion, &band, n, period);
        let mut index = vec![0; (n * n) as usize];
        for j in 0..n {
            for i in 0..n {
                let (si, sj) = (spectrum::signed_index(i, n), spectrum::signed_index(j, n));
                let r2 = (si * si + sj * sj) as usize;
                // Bins beyond the table are outside the band: their h₀ is zero.
                index[(j * n + i) as usize] = table.get(r2).copied().unwrap_or(0);
            }
        }
        Self {
            n,
            band,
            period,
            h0,
            frequency_index: index,
            doppler: OceanDopplerSteps::default(),
        }
    }

    /// The frequency indices of bin (i, j) and of its partner −k⃗, exact (not wrapped):
    /// n₀ ± d(k⃗).
    pub fn bin_indices(&self, i: u32, j: u32) -> (i64, i64) {
        let n0 = i64::from(self.frequency_index[(j * self.n + i) as usize]);
        let (si, sj) = (
            spectrum::signed_index(i, self.n),
            spectrum::signed_index(j, self.n),
        );
        let d = self.doppler.shift(si, sj);
        (n0 + d, n0 - d)
    }

    fn partner(&self, i: u32, j: u32) -> usize {
        let n = self.n;
        (((n - j) % n) * n + (n - i) % n) as usize
    }

    /// ĥ(k⃗, t) of every bin at `time` (s).
    pub fn evolved_spectrum(&self, time: f64) -> Vec<Complex64> {
        self.evolve(time, |forward, backward, _| forward + backward)
    }

    /// ∂ĥ/∂t of every bin at `time` (s): `−iω h₀ e^{−iφ} + iω' conj(h₀(−k⃗)) e^{iφ'}` with the
    /// quantised ω = n·2π/T the phases use (ω' of the partner: they differ on a current).
    pub fn evolved_spectrum_rate(&self, time: f64) -> Vec<Complex64> {
        let omega0 = std::f64::consts::TAU / self.period;
        self.evolve(time, |forward, backward, (index, partner)| {
            if index == partner {
                Complex64::new(0.0, index as f64 * omega0) * (backward - forward)
            } else {
                Complex64::new(0.0, omega0) * (backward * partner as f64 - forward * index as f64)
            }
        })
    }

    /// Combines, for every bin, the two evolved terms `h₀ e^{−iφ}` and `conj(h₀(−k⃗)) e^{iφ'}`
    /// (and the two frequency indices, [`Self::bin_indices`]) at `time`.
    fn evolve(
        &self,
        time: f64,
        combine: impl Fn(Complex64, Complex64, (i64, i64)) -> Complex64,
    ) -> Vec<Complex64> {
        let ticks = time_ticks(time, self.period);
        let n = self.n;
        let mut out = Vec::with_capacity((n * n) as usize);
        for j in 0..n {
            for i in 0..n {
                let at = (j * n + i) as usize;
                let indices = self.bin_indices(i, j);
                let rotation = Complex64::from_polar(1.0, phase(wrapped_index(indices.0), ticks));
                let partner_rotation = if indices.1 == indices.0 {
                    rotation
                } else {
                    Complex64::from_polar(1.0, phase(wrapped_index(indices.1), ticks))
                };
                let partner = self.h0[self.partner(i, j)];
                out.push(combine(
                    self.h0[at] * rotation.conj(),
                    partner.conj() * partner_rotation,
                    indices,
                ));
            }
        }
        out
    }

    /// The time derivatives ∂h/∂t, ∂D_x/∂t, ∂D_z/∂t at `time` (m/s; D before the choppiness),
    /// each row-major N×N, by two packed inverse FFTs: the velocity of the surface point of
    /// every texel is (λ ∂D_x/∂t, ∂h/∂t, λ ∂D_z/∂t).
    pub fn velocity_fields(&self, time: f64) -> [Vec<f64>; 3] {
        let rate = self.evolved_spectrum_rate(time);
        let mut planner = FftPlanner::new();
        let mut height = self.field_spectrum(Field::Height, &rate);
        inverse_fft_2d(&mut planner, &mut height, self.n);
        let dx = self.field_spectrum(Field::DisplacementX, &rate);
        let dz = self.field_spectrum(Field::DisplacementZ, &rate);
        let mut packed: Vec<Complex64> = dx
            .iter()
            .zip(&dz)
            .map(|(a, b)| a + Complex64::new(0.0, 1.0) * b)
            .collect();
        inverse_fft_2d(&mut planner, &mut packed, self.n);
        [
            height.iter().map(|c| c.re).collect(),
            packed.iter().map(|c| c.re).collect(),
            packed.iter().map(|c| c.im).collect(),
        ]
    }

    /// The spectrum of one field at `time`.
    pub fn field_spectrum(&self, field: Field, evolved: &[Complex64]) -> Vec<Complex64> {
        let n = self.n;
        let mut out = Vec::with_capacity(evolved.len());
        for j in 0..n {
            for i in 0..n {
                let k = spectrum::wave_vector(i, j, n, self.band.tile_length);
                out.push(evolved[(j * n + i) as usize] * field.spectral_factor(k));
            }
        }
        out
    }

    /// All eight fields at `time` (s), by four packed inverse FFTs.
    pub fn fields(&self, time: f64) -> ReferenceFields {
        let evolved = self.evolved_spectrum(time);
        let mut planner = FftPlanner::new();
        let mut fields: [Vec<f64>; 8] = Default::default();
        for (real, imag) in PACKED_FIELDS {
            let a = self.field_spectrum(real, &evolved);
            let b = self.field_spectrum(imag, &evolved);
            let mut packed: Vec<Complex64> = a
                .iter()
                .zip(&b)
                .map(|(a, b)| a + Complex64::new(0.0, 1.0) * b)
                .collect();
            inverse_fft_2d(&mut planner, &mut packed, self.n);
            fields[real as usize] = packed.iter().map(|c| c.re).collect();
            fields[imag as usize] = packed.iter().map(|c| c.im).collect();
        }
        ReferenceFields { n: self.n, fields }
    }
}

/// The foam of a sea simulated on the CPU, in f64, exactly as the GPU's foam pass does it (the
/// derivative fields of the f64 reference instead of the GPU's FFT): for tests and calibration.
pub struct ReferenceFoam {
    cascades: Vec<ReferenceCascade>,
    lambda: f64,
    threshold: f64,
    growth: f64,
    decay: f64,
    first_tile: f64,
    /// Texels per side of the foam grid.
    pub foam_size: u32,
    /// Coverage per foam texel, row-major.
    pub coverage: Vec<f64>,
    time: Option<f64>,
    planner: FftPlanner<f64>,
}

impl ReferenceFoam {
    /// The foam of `sea`, none yet.
    pub fn new(sea: &OceanSea) -> Self {
        let foam_size = sea.foam_size;
        Self {
            cascades: ReferenceCascade::all(sea),
            lambda: f64::from(sea.settings.choppiness),
            threshold: sea.breaking.threshold,
            growth: sea.breaking.growth,
            decay: f64::from(sea.settings.foam.decay),
            first_tile: sea.first_tile(),
            foam_size,
            coverage: vec![0.0; (foam_size * foam_size) as usize],
            time: None,
            planner: FftPlanner::new(),
        }
    }

    /// Every cascade's derivatives at `time` (two packed inverse FFTs each).
    pub fn derivatives(&mut self, time: f64) -> Vec<CascadeDerivatives> {
        let lambda = self.lambda;
        let planner = &mut self.planner;
        self.cascades
            .iter()
            .map(|cascade| {
                let n = cascade.n;
                let evolved = cascade.evolved_spectrum(time);
                let spectra = |a, b| -> Vec<Complex64> {
                    let (a, b) = (
                        cascade.field_spectrum(a, &evolved),
                        cascade.field_spectrum(b, &evolved),
                    );
                    a.iter()
                        .zip(&b)
                        .map(|(a, b)| a + Complex64::new(0.0, 1.0) * b)
                        .collect()
                };
                let mut diagonal = spectra(Field::DxDx, Field::DzDz);
                let mut cross = spectra(Field::DxDz, Field::Height);
                inverse_fft_2d(planner, &mut diagonal, n);
                inverse_fft_2d(planner, &mut cross, n);
                let field = diagonal
                    .iter()
                    .zip(&cross)
                    .map(|(d, x)| [lambda * d.re, lambda * d.im, lambda * x.re])
                    .collect();
                CascadeDerivatives {
                    tile: cascade.band.tile_length,
                    chain: MipChain::new(field, n),
                }
            })
            .collect()
    }

    /// Advances the foam to `time` (s) with the sea of that time (growing from the physical
    /// surface's Jacobian, [`breaking_jacobian`]); returns the Jacobian of the drawn summed
    /// surface on the foam grid. The first call starts from no foam and a step of `dt`.
    pub fn step(&mut self, time: f64, dt: f64) -> Vec<f64> {
        let cascades = self.derivatives(time);
        let sums = summed_derivatives(&cascades, self.first_tile, self.foam_size);
        let elapsed = self.time.map_or(dt, |last| time - last);
        let step = OceanFoamStep::new(self.growth, self.decay, elapsed);
        let threshold = self.threshold;
        for (f, &sum) in self.coverage.iter_mut().zip(&sums) {
            *f = step.update(*f, breaking_jacobian(sum, self.lambda), threshold);
        }
        self.time = Some(time);
        sums.into_iter().map(drawn_jacobian).collect()
    }
}

/// H_s of a height field (4 × its standard deviation), m.
pub fn significant_wave_height_of(heights: &[f64]) -> f64 {
    if heights.is_empty() {
        return 0.0;
    }
    let mean = heights.iter().sum::<f64>() / heights.len() as f64;
    let variance =
        heights.iter().map(|h| (h - mean) * (h - mean)).sum::<f64>() / heights.len() as f64;
    spectrum::significant_wave_height(variance)
}

/// In-place unnormalised inverse 2D DFT of a row-major n×n grid:
/// `f(x, z) = Σ F(k) e^{+i k·x}`.
pub fn inverse_fft_2d(planner: &mut FftPlanner<f64>, data: &mut [Complex64], n: u32) {
    let n = n as usize;
    let fft = planner.plan_fft_inverse(n);
    // Rows.
    fft.process(data);
    // Columns, through a transpose.
    let mut transposed = vec![Complex64::new(0.0, 0.0); n * n];
    for j in 0..n {
        for i in 0..n {
            transposed[i * n + j] = data[j * n + i];
        }
    }
    fft.process(&mut transposed);
    for j in 0..n {
        for i in 0..n {
            data[j * n + i] = transposed[i * n + j];
        }
    }
}

#[cfg(test)]
mod whitecaps;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::{
        CascadeBand, DispersionParams, JonswapParams, ShortWaveParams, SpreadingParams,
        cascade_bands, discrete_variance,
    };
    use std::f64::consts::TAU;

    fn sea() -> SpectrumParams {
        let dispersion = DispersionParams::default();
        SpectrumParams::new(
            dispersion,
            JonswapParams::from_wind(8.0, 50_000.0, dispersion.gravity, Some(3.3)),
            SpreadingParams {
                swell: 0.3,
                spread_blend: 0.9,
            },
            0.7,
            0.0,
            ShortWaveParams::from_wind(8.0),
        )
    }

    fn full_band(tile_length: f64) -> CascadeBand {
        CascadeBand {
            tile_length,
            k_min: 0.0,
            k_max: f64::INFINITY,
        }
    }

    #[test]
    fn every_field_is_real() {
        // Each field's own transform must have no imaginary part (Hermitian symmetry of ĥ and of
        // each spectral factor); packing relies on it.
        let cascade = ReferenceCascade::new(&sea(), full_band(60.0), 32, 3, 0, 1000.0);
        let evolved = cascade.evolved_spectrum(7.3);
        let mut planner = FftPlanner::new();
        for field in Field::ALL {
            let mut spectrum = cascade.field_spectrum(field, &evolved);
            inverse_fft_2d(&mut planner, &mut spectrum, 32);
            let max_re = spectrum.iter().map(|c| c.re.abs()).fold(0.0, f64::max);
            let max_im = spectrum.iter().map(|c| c.im.abs()).fold(0.0, f64::max);
            assert!(max_re > 0.0, "{field:?} is zero");
            assert!(
                max_im <= 1e-12 * max_re,
                "{field:?}: imaginary {max_im} vs real {max_re}"
            );
        }
    }

    #[test]
    fn packed_fields_match_separate_transforms() {
        let cascade = ReferenceCascade::new(&sea(), full_band(60.0), 16, 5, 1, 1000.0);
        let fields = cascade.fields(2.0);
        let evolved = cascade.evolved_spectrum(2.0);
        let mut planner = FftPlanner::new();
        for field in Field::ALL {
            let mut spectrum = cascade.field_spectrum(field, &evolved);
            inverse_fft_2d(&mut planner, &mut spectrum, 16);
            for (a, b) in fields.get(field).iter().zip(&spectrum) {
                assert!((a - b.re).abs() < 1e-12, "{field:?}");
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        // Fields on a fine grid of a spectrum limited to long waves: central differences of h
        // and D approximate the exact derivative fields.
        let n = 64;
        let tile = 64.0;
        let bands = cascade_bands(&[tile], n, 16.0);
        let cascade = ReferenceCascade::new(&sea(), bands[0], n, 11, 0, 1000.0);
        let f = cascade.fields(1.5);
        let dx = tile / f64::from(n);
        let at = |field: Field, i: i64, j: i64| {
            let (i, j) = (i.rem_euclid(n as i64), j.rem_euclid(n as i64));
            f.get(field)[(j * n as i64 + i) as usize]
        };
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for j in 0..n as i64 {
            for i in 0..n as i64 {
                let ddx = |field| (at(field, i + 1, j) - at(field, i - 1, j)) / (2.0 * dx);
                let ddz = |field| (at(field, i, j + 1) - at(field, i, j - 1)) / (2.0 * dx);
                let pairs = [
                    (ddx(Field::Height), at(Field::SlopeX, i, j)),
                    (ddz(Field::Height), at(Field::SlopeZ, i, j)),
                    (ddx(Field::DisplacementX), at(Field::DxDx, i, j)),
                    (ddz(Field::DisplacementZ), at(Field::DzDz, i, j)),
                    (ddz(Field::DisplacementX), at(Field::DxDz, i, j)),
                    (ddx(Field::DisplacementZ), at(Field::DxDz, i, j)),
                ];
                for (fd, exact) in pairs {
                    worst = worst.max((fd - exact).abs());
                    scale = scale.max(exact.abs());
                }
            }
        }
        // Shortest wave spans 16 texels: central differences err by (kΔx)²/6 ≈ 2.6 %.
        assert!(worst < 0.05 * scale, "worst {worst}, scale {scale}");
    }

    #[test]
    fn seed_averaged_variance_matches_the_spectrum() {
        // E[mean_x h²] = Σ Ψ Δk² (docs/physics.md, *Spectrum normalisation*).
        let p = sea();
        let n = 32;
        let band = cascade_bands(&[80.0], n, 2.0)[0];
        let expected = discrete_variance(&p, &band, n);
        let seeds = 96;
        let samples: Vec<f64> = (0..seeds)
            .map(|seed| {
                let cascade = ReferenceCascade::new(&p, band, n, seed, 0, 1000.0);
                let h = cascade.fields(3.0).fields[Field::Height as usize].clone();
                h.iter().map(|v| v * v).sum::<f64>() / h.len() as f64
            })
            .collect();
        let mean = samples.iter().sum::<f64>() / seeds as f64;
        let var = samples.iter().map(|s| (s - mean) * (s - mean)).sum::<f64>() / (seeds - 1) as f64;
        let standard_error = (var / seeds as f64).sqrt();
        assert!(
            (mean - expected).abs() < 3.0 * standard_error,
            "mean {mean}, expected {expected}, standard error {standard_error}"
        );
        // A variance twice or four times too large (a factor 2 in Ψ or a missing /2) would be
        // far outside.
        assert!(3.0 * standard_error < expected);
    }

    #[test]
    fn waves_travel_along_their_wave_vector() {
        // A single bin: the crest moves by (ω/k)·t along k⃗.
        let p = sea();
        let n = 32;
        let tile = 100.0;
        let mut cascade = ReferenceCascade::new(&p, full_band(tile), n, 1, 0, 1000.0);
        let keep = (2 * n + 3) as usize; // bin (3, 2)
        for (i, v) in cascade.h0.iter_mut().enumerate() {
            if i != keep {
                *v = Complex64::new(0.0, 0.0);
            }
        }
        cascade.h0[keep] = Complex64::new(1.0, 0.0);
        let k = spectrum::wave_vector(3, 2, n, tile);
        let omega = f64::from(cascade.frequency_index[keep]) * TAU / 1000.0;
        let t = 0.9;
        let f0 = cascade.fields(0.0);
        let f1 = cascade.fields(t);
        // h(x, t) = 2 cos(k·x − ωt): at t, the value found at x was at x − c t k̂ at 0.
        for (i, j) in [(0u32, 0u32), (5, 7), (20, 3)] {
            let x = DVec2::new(f64::from(i), f64::from(j)) * (tile / f64::from(n));
            let expected_now = 2.0 * (k.dot(x) - omega * t).cos();
            let expected_then = 2.0 * k.dot(x).cos();
            // Time is resolved to ticks of T/2³² ≈ 2.3e-7 s: phase error below 1e-6 rad.
            assert!((f1.get(Field::Height)[(j * n + i) as usize] - expected_now).abs() < 1e-5);
            assert!((f0.get(Field::Height)[(j * n + i) as usize] - expected_then).abs() < 1e-9);
        }
        // Gerstner sign: at a crest (h = max), ∂D_x/∂x < 0, so J < 1 for λ > 0.
        let crest = f0
            .get(Field::Height)
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0;
        assert!(f0.jacobian(1.0)[crest] < 1.0);
    }

    #[test]
    fn velocity_fields_are_time_derivatives() {
        let cascade = ReferenceCascade::new(&sea(), full_band(60.0), 32, 7, 0, 1000.0);
        let (t, eps) = (5.0, 1e-3);
        let [dh, ddx, ddz] = cascade.velocity_fields(t);
        let (before, after) = (cascade.fields(t - eps), cascade.fields(t + eps));
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (field, rate) in [
            (Field::Height, &dh),
            (Field::DisplacementX, &ddx),
            (Field::DisplacementZ, &ddz),
        ] {
            for (k, r) in rate.iter().enumerate() {
                let fd = (after.get(field)[k] - before.get(field)[k]) / (2.0 * eps);
                worst = worst.max((fd - r).abs());
                scale = scale.max(r.abs());
            }
        }
        assert!(scale > 0.1, "velocities too small: {scale}");
        assert!(worst < 1e-4 * scale, "worst {worst}, scale {scale}");
    }

    #[test]
    fn jacobian_matches_finite_differences_of_the_displaced_grid() {
        let n = 64;
        let tile = 64.0;
        let bands = cascade_bands(&[tile], n, 16.0);
        let cascade = ReferenceCascade::new(&sea(), bands[0], n, 4, 0, 1000.0);
        let f = cascade.fields(0.5);
        let lambda = 1.3;
        let j_exact = f.jacobian(lambda);
        let dx = tile / f64::from(n);
        let idx = |i: i64, j: i64| {
            ((j.rem_euclid(n as i64)) * n as i64 + i.rem_euclid(n as i64)) as usize
        };
        let (dxs, dzs) = (f.get(Field::DisplacementX), f.get(Field::DisplacementZ));
        let mut worst: f64 = 0.0;
        for j in 0..n as i64 {
            for i in 0..n as i64 {
                let dxdx = 1.0 + lambda * (dxs[idx(i + 1, j)] - dxs[idx(i - 1, j)]) / (2.0 * dx);
                let dzdz = 1.0 + lambda * (dzs[idx(i, j + 1)] - dzs[idx(i, j - 1)]) / (2.0 * dx);
                let dxdz = lambda * (dxs[idx(i, j + 1)] - dxs[idx(i, j - 1)]) / (2.0 * dx);
                let dzdx = lambda * (dzs[idx(i + 1, j)] - dzs[idx(i - 1, j)]) / (2.0 * dx);
                let fd = dxdx * dzdz - dxdz * dzdx;
                worst = worst.max((fd - j_exact[idx(i, j)]).abs());
            }
        }
        let spread = j_exact.iter().map(|j| (j - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 0.05 * spread, "worst {worst}, spread {spread}");
    }

    #[test]
    fn a_flat_sea_has_no_foam_and_unit_jacobian() {
        let settings = crate::settings::OceanSettings {
            wind_speed: 0.0,
            fft_size: 64,
            cascade_layout: crate::settings::OceanCascadeLayout::Explicit,
            cascades: vec![
                crate::settings::OceanCascade { tile_length: 100.0 },
                crate::settings::OceanCascade { tile_length: 20.0 },
            ],
            ..crate::settings::OceanSettings::default()
        };
        let mut foam = ReferenceFoam::new(&crate::sea::OceanSea::new(&settings));
        let jacobian = foam.step(1.0, 0.1);
        assert!(jacobian.iter().all(|&j| (j - 1.0).abs() < 1e-12));
        assert_eq!(crate::foam::whitecap_fraction(&foam.coverage), 0.0);
    }
}
