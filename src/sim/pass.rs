//! The simulation's passes by name: [`OceanPass`] names every pipeline label, compute pass,
//! diagnostic span, benchmark row and test that refers to a pass, and what each binds.

use super::{bindings::OceanBinding, mips::mip_groups};
use crate::{sea::OceanSea, settings::OceanFftAlgorithm};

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
            Self::Mips => &[MipSourceA, MipSourceB, MipTail, Frame, MipGroup, MipLevels],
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

/// What a step's dispatches depend on besides its plan: the FFT, the sizes and the device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OceanStepShape {
    /// The FFT algorithm.
    pub algorithm: OceanFftAlgorithm,
    /// FFT size N.
    pub fft_size: u32,
    /// Foam texels per side.
    pub foam_size: u32,
    /// Levels one mips dispatch writes on the device
    /// ([`crate::device::OceanDeviceLimits::mip_levels_per_dispatch`]).
    pub mip_levels_per_dispatch: u32,
}

impl OceanStepShape {
    /// The shape of `sea`'s steps on a device whose mips dispatches write
    /// `mip_levels_per_dispatch` levels.
    pub fn of(sea: &OceanSea, mip_levels_per_dispatch: u32) -> Self {
        Self {
            algorithm: sea.settings.fft_algorithm,
            fft_size: sea.fft_size(),
            foam_size: sea.foam_size,
            mip_levels_per_dispatch,
        }
    }

    /// The dispatches one step of the updated cascades records, per pass in order (the initial
    /// spectrum aside), with the foam pass when `write_foam`. A dispatch covers every updated
    /// cascade (workgroup z indexes them), so the count does not grow with the cascades. Each
    /// depends on the one before:
    /// - the Stockham FFT's rows and columns (the transpose between them is the dependency),
    ///   the columns writing the textures' level 0;
    /// - the mips, reading level 0 (one dispatch for the chains of both textures where the
    ///   device binds every level, else one per [`Self::mip_levels_per_dispatch`] levels);
    /// - the foam, sampling every cascade at its foam texel's level, then its own chain.
    ///
    /// The bind groups are built from the same plan ([`mip_groups`]) and the pass system
    /// counts what it records in [`super::OceanFrameStats::dispatches`]; a GPU test checks
    /// that the two agree.
    pub fn dispatches(&self, write_foam: bool) -> Vec<(OceanPass, u32)> {
        let count = |size| mip_groups(size, self.mip_levels_per_dispatch).len() as u32;
        let mut dispatches = match self.algorithm {
            OceanFftAlgorithm::Stockham => {
                vec![(OceanPass::FftRows, 1), (OceanPass::FftColumns, 1)]
            }
            OceanFftAlgorithm::Radix2Baseline => vec![
                (OceanPass::Radix2Evolve, 1),
                (OceanPass::Radix2Butterfly, 2 * self.fft_size.ilog2()),
                (OceanPass::Assemble, 1),
            ],
        };
        dispatches.push((OceanPass::Mips, count(self.fft_size)));
        if write_foam {
            dispatches.push((OceanPass::Foam, 1 + count(self.foam_size)));
        }
        dispatches
    }

    /// The dispatches of one step in all ([`Self::dispatches`]).
    pub fn dispatch_count(&self, write_foam: bool) -> u32 {
        self.dispatches(write_foam).iter().map(|(_, n)| n).sum()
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

    /// The dispatch count per step of each key configuration, pinned: a change that adds a
    /// dependent dispatch fails here.
    #[test]
    fn a_step_dispatches_what_is_pinned_here() {
        let shape = |algorithm, fft_size, foam_size, mip_levels_per_dispatch| OceanStepShape {
            algorithm,
            fft_size,
            foam_size,
            mip_levels_per_dispatch,
        };
        let stockham = OceanFftAlgorithm::Stockham;
        // A device that binds every level (20 storage textures or more): rows, columns, the
        // mips of both textures, the foam and the foam's mips.
        for (n, foam) in [(64, 256), (256, 256), (512, 512), (1024, 1024)] {
            let full = shape(stockham, n, foam, 10);
            assert_eq!(full.dispatch_count(true), 5, "{n}² all + foam");
            assert_eq!(full.dispatch_count(false), 3, "{n}² without foam");
            assert_eq!(
                full.dispatches(true),
                [
                    (OceanPass::FftRows, 1),
                    (OceanPass::FftColumns, 1),
                    (OceanPass::Mips, 1),
                    (OceanPass::Foam, 2),
                ]
            );
        }
        // WebGPU's default limits (4 storage textures: two levels per dispatch).
        assert_eq!(
            shape(stockham, 512, 512, 2).dispatch_count(true),
            2 + 5 + 1 + 5
        );
        assert_eq!(
            shape(stockham, 64, 256, 2).dispatch_count(true),
            2 + 3 + 1 + 4
        );
        // The radix-2 baseline: evolution, 2 log₂N stages, assembly, then the same mips.
        let radix2 = shape(OceanFftAlgorithm::Radix2Baseline, 512, 512, 10);
        assert_eq!(radix2.dispatch_count(true), 1 + 18 + 1 + 1 + 2);
    }
}
