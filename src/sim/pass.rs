//! The simulation's passes by name: [`OceanPass`] names every pipeline label, compute pass,
//! diagnostic span, benchmark row and test that refers to a pass, and what each binds.

use super::bindings::OceanBinding;
use crate::settings::OceanFftAlgorithm;

/// One pass of the simulation (a compute pipeline, and the compute pass that runs it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OceanPass {
    /// `initial_spectrum.wgsl`: h₀(k⃗) of every bin; only when the spectrum changes.
    InitialSpectrum,
    /// `fft.wgsl`, `fft_rows`: the evolved spectrum transformed along x.
    FftRows,
    /// `fft.wgsl`, `fft_columns`: the transform along z, and the output textures' level 0.
    FftColumns,
    /// `assemble.wgsl`: the output textures from the baseline FFT's fields.
    Assemble,
    /// `mips.wgsl`: the mip chains of the output textures.
    Mips,
    /// `foam.wgsl`: foam from the Jacobian of the summed cascades, and its mips.
    Foam,
    /// `fft_radix2.wgsl`, `evolve`: the baseline FFT's evolution.
    Radix2Evolve,
    /// `fft_radix2.wgsl`, `butterfly`: one stage of the baseline FFT (the pass records all).
    Radix2Butterfly,
}

impl OceanPass {
    /// Every pass.
    pub const ALL: [Self; 8] = [
        Self::InitialSpectrum,
        Self::FftRows,
        Self::FftColumns,
        Self::Assemble,
        Self::Mips,
        Self::Foam,
        Self::Radix2Evolve,
        Self::Radix2Butterfly,
    ];

    /// The passes of a step with the Stockham FFT, in order (the initial spectrum aside; foam
    /// while it is on). Its column pass writes the textures: no assembly pass.
    pub const STOCKHAM_STEP: [Self; 4] = [Self::FftRows, Self::FftColumns, Self::Mips, Self::Foam];

    /// The passes of a step with the baseline radix-2 FFT, in order.
    pub const RADIX2_STEP: [Self; 5] = [
        Self::Radix2Evolve,
        Self::Radix2Butterfly,
        Self::Assemble,
        Self::Mips,
        Self::Foam,
    ];

    /// Its short name: `fft_rows`, `mips`, … (bench columns, logs).
    pub const fn name(self) -> &'static str {
        match self {
            Self::InitialSpectrum => "initial_spectrum",
            Self::FftRows => "fft_rows",
            Self::FftColumns => "fft_columns",
            Self::Assemble => "assemble",
            Self::Mips => "mips",
            Self::Foam => "foam",
            Self::Radix2Evolve => "fft_radix2_evolve",
            Self::Radix2Butterfly => "fft_radix2_stages",
        }
    }

    /// Label of its compute pass and pipeline: `ocean/<name>`.
    pub const fn label(self) -> &'static str {
        match self {
            Self::InitialSpectrum => "ocean/initial_spectrum",
            Self::FftRows => "ocean/fft_rows",
            Self::FftColumns => "ocean/fft_columns",
            Self::Assemble => "ocean/assemble",
            Self::Mips => "ocean/mips",
            Self::Foam => "ocean/foam",
            Self::Radix2Evolve => "ocean/fft_radix2_evolve",
            Self::Radix2Butterfly => "ocean/fft_radix2_stages",
        }
    }

    /// Its WGSL file (in `src/sim/`) and entry point.
    pub const fn shader(self) -> (&'static str, &'static str) {
        match self {
            Self::InitialSpectrum => ("initial_spectrum.wgsl", "main"),
            Self::FftRows => ("fft.wgsl", "fft_rows"),
            Self::FftColumns => ("fft.wgsl", "fft_columns"),
            Self::Assemble => ("assemble.wgsl", "main"),
            Self::Mips => ("mips.wgsl", "main"),
            Self::Foam => ("foam.wgsl", "main"),
            Self::Radix2Evolve => ("fft_radix2.wgsl", "evolve"),
            Self::Radix2Butterfly => ("fft_radix2.wgsl", "butterfly"),
        }
    }

    /// The resources it binds (at their `OceanBinding` indices).
    pub(crate) const fn bindings(self) -> &'static [OceanBinding] {
        use OceanBinding::*;
        match self {
            Self::InitialSpectrum => &[Params, H0],
            // One layout and bind group for both: the rows read the spectrum, the columns
            // write the textures.
            Self::FftRows | Self::FftColumns => &[
                Params,
                Frame,
                H0,
                FrequencyIndex,
                Twiddles,
                Fields,
                Displacement,
                Derivatives,
            ],
            Self::Assemble => &[Frame, Fields, Displacement, Derivatives],
            Self::Mips => &[MipSource, MipLevelA, MipLevelB, MipLevelC, Frame, MipGroup],
            Self::Foam => &[
                Params,
                Frame,
                FoamState,
                Foam,
                SampledDisplacement,
                SampledDerivatives,
            ],
            Self::Radix2Evolve | Self::Radix2Butterfly => &[
                Params,
                Frame,
                H0,
                FrequencyIndex,
                Radix2Butterflies,
                Radix2Source,
                Radix2Target,
                Radix2Stage,
            ],
        }
    }

    /// Path of its GPU time in Bevy's `DiagnosticsStore` (`RenderDiagnosticsPlugin`, with
    /// [`super::OceanPassTiming::PerPass`]): `render/ocean/<name>/elapsed_gpu`.
    pub fn gpu_time_path(self) -> String {
        format!("{STEP_SPAN_PATH}/{}/elapsed_gpu", self.name())
    }

    /// Path of its CPU time (recording) in Bevy's `DiagnosticsStore`:
    /// `render/ocean/<name>/elapsed_cpu`.
    pub fn cpu_time_path(self) -> String {
        format!("{STEP_SPAN_PATH}/{}/elapsed_cpu", self.name())
    }

    /// The passes of a step with `algorithm`, in order (the initial spectrum aside).
    pub const fn step(algorithm: OceanFftAlgorithm) -> &'static [Self] {
        match algorithm {
            OceanFftAlgorithm::Stockham => &Self::STOCKHAM_STEP,
            OceanFftAlgorithm::Radix2Baseline => &Self::RADIX2_STEP,
        }
    }

    /// Whether its pipeline is specialised per packed field count (the FFT kernel keeps every
    /// field in registers).
    pub const fn per_field_count(self) -> bool {
        matches!(self, Self::FftRows | Self::FftColumns)
    }

    /// The pass whose diagnostic span is `render/ocean/<name>`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|pass| pass.name() == name)
    }
}

/// Name of the span that times the whole step (timestamps on the command encoder).
pub const STEP_SPAN: &str = "ocean";

/// Path of the step's span in Bevy's `DiagnosticsStore`: the render diagnostics' root
/// `render` and [`STEP_SPAN`].
pub const STEP_SPAN_PATH: &str = "render/ocean";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_labels_and_paths_agree() {
        for pass in OceanPass::ALL {
            assert_eq!(pass.label(), format!("{STEP_SPAN}/{}", pass.name()));
            assert_eq!(OceanPass::from_name(pass.name()), Some(pass));
            assert!(pass.gpu_time_path().starts_with(STEP_SPAN_PATH));
            assert!(pass.shader().0.ends_with(".wgsl"));
        }
        assert_eq!(OceanPass::from_name("nothing"), None);
    }
}
