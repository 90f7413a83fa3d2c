//! The simulation's compute pipelines: one layout per pass from the binding map, the shaders,
//! their specialisation by FFT size (constants as shader defs), and the queue system that asks
//! the pipeline cache for them when N changes.

use bevy::{
    asset::load_embedded_asset,
    prelude::*,
    render::{
        render_resource::{
            BindGroupLayoutDescriptor, CachedComputePipelineId, ComputePipelineDescriptor,
            PipelineCache, SpecializedComputePipeline, SpecializedComputePipelines,
        },
        renderer::RenderDevice,
    },
    shader::ShaderDefVal,
};

use super::{
    bindings::OceanBinding, extract::ExtractedOcean, gpu_types, images::OceanTexturePrecision,
    mips, pass::OceanPass,
};
use crate::{
    fft::OceanFftKernel,
    settings::{MAX_CASCADES, OceanFftAlgorithm},
    spectrum::noise::SECOND_UNIFORM_SALT,
};

/// Key of a specialised simulation pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OceanPipelineKey {
    /// The pass.
    pub pass: OceanPass,
    /// FFT size N.
    pub fft_size: u32,
    /// Packed fields, 1..=4, for the passes specialised per field count
    /// ([`OceanPass::per_field_count`]); 4 for the others.
    pub fields: u32,
}

/// Bind group layouts and shaders of the simulation passes.
#[derive(Resource)]
pub struct OceanPipelines {
    layouts: Vec<(OceanPass, BindGroupLayoutDescriptor)>,
    shaders: Vec<(&'static str, Handle<Shader>)>,
    precision: OceanTexturePrecision,
    /// The device's `max_compute_workgroup_storage_size`, bytes (the FFT kernel's layout).
    workgroup_storage: u32,
    /// Levels one mips dispatch writes on this device
    /// ([`crate::device::OceanDeviceLimits::mip_levels_per_dispatch`]).
    mip_levels: u32,
}

impl OceanPipelines {
    /// The layout of `pass`'s bind group.
    pub fn layout(&self, pass: OceanPass) -> &BindGroupLayoutDescriptor {
        &self
            .layouts
            .iter()
            .find(|(p, _)| *p == pass)
            .expect("every pass has a layout")
            .1
    }

    /// Levels one mips dispatch writes (the mips layout binds that many per texture).
    pub fn mip_levels(&self) -> u32 {
        self.mip_levels
    }

    fn shader(&self, file: &str) -> &Handle<Shader> {
        &self
            .shaders
            .iter()
            .find(|(f, _)| *f == file)
            .expect("every pass's shader is loaded")
            .1
    }
}

impl FromWorld for OceanPipelines {
    fn from_world(world: &mut World) -> Self {
        let precision = *world.resource::<OceanTexturePrecision>();
        let workgroup_storage = world
            .resource::<RenderDevice>()
            .limits()
            .max_compute_workgroup_storage_size;
        let mip_levels = world
            .resource::<crate::device::OceanDeviceLimits>()
            .mip_levels_per_dispatch;
        let format = precision.format();
        let layouts = OceanPass::ALL
            .into_iter()
            .map(|pass| {
                (
                    pass,
                    OceanBinding::layout(pass.label(), pass.bindings(), format, mip_levels),
                )
            })
            .collect();
        let shaders = vec![
            (
                "initial_spectrum.wgsl",
                load_embedded_asset!(world, "initial_spectrum.wgsl"),
            ),
            ("fft.wgsl", load_embedded_asset!(world, "fft.wgsl")),
            (
                "fft_radix2.wgsl",
                load_embedded_asset!(world, "fft_radix2.wgsl"),
            ),
            (
                "assemble.wgsl",
                load_embedded_asset!(world, "assemble.wgsl"),
            ),
            ("mips.wgsl", load_embedded_asset!(world, "mips.wgsl")),
            ("foam.wgsl", load_embedded_asset!(world, "foam.wgsl")),
        ];
        Self {
            layouts,
            shaders,
            precision,
            workgroup_storage,
            mip_levels,
        }
    }
}

/// The shader defs of the simulation passes for the FFT kernel `fft` (its size N, field count
/// and layout on the device) and `mip_levels` levels per mips dispatch: every constant is
/// defined once in Rust and handed to WGSL here.
pub fn simulation_shader_defs(
    fft: &OceanFftKernel,
    precision: OceanTexturePrecision,
    mip_levels: u32,
) -> Vec<ShaderDefVal> {
    let n = fft.n;
    let mut defs = vec![
        ShaderDefVal::UInt("FFT_SIZE".into(), n),
        ShaderDefVal::UInt("LOG2_FFT_SIZE".into(), n.ilog2()),
        ShaderDefVal::UInt("FFT_FIELDS".into(), fft.fields),
        ShaderDefVal::UInt("FFT_LINES".into(), fft.lines),
        ShaderDefVal::UInt("FFT_FIELD_CHUNK".into(), fft.field_chunk),
        ShaderDefVal::UInt("FFT_INVOCATIONS".into(), fft.workgroup_size()),
        ShaderDefVal::UInt("FFT_ELEMENTS".into(), crate::fft::ELEMENTS),
        ShaderDefVal::UInt("FFT_LINE_INVOCATIONS".into(), fft.invocations_per_line()),
        ShaderDefVal::UInt("FFT_PADDED".into(), crate::fft::padded_index(n)),
        ShaderDefVal::UInt("FFT_PAD_SHIFT".into(), crate::fft::PAD_SHIFT),
        ShaderDefVal::UInt("FFT_REGISTERS".into(), fft.fields * crate::fft::ELEMENTS),
        ShaderDefVal::UInt("FFT_SCRATCH".into(), fft.scratch_words()),
        ShaderDefVal::UInt("FFT_STAGES".into(), fft.radices.len() as u32),
        ShaderDefVal::UInt("MAX_CASCADES".into(), MAX_CASCADES as u32),
        ShaderDefVal::UInt(
            "DOPPLER_FRACTION_BITS".into(),
            crate::spectrum::phase::DOPPLER_FRACTION_BITS,
        ),
        ShaderDefVal::UInt(
            "TEXEL_WORKGROUP_SIZE".into(),
            gpu_types::TEXEL_WORKGROUP_SIZE,
        ),
        ShaderDefVal::UInt("SECOND_UNIFORM_SALT".into(), SECOND_UNIFORM_SALT),
        ShaderDefVal::UInt("MIP_TILE".into(), mips::MIP_TILE),
        ShaderDefVal::UInt("MIP_BLOCK".into(), mips::MIP_BLOCK),
        ShaderDefVal::UInt("MIP_LEVELS_PER_BLOCK".into(), mips::MIP_LEVELS_PER_BLOCK),
        ShaderDefVal::UInt("MIP_TAIL_SLOTS".into(), mips::MIP_TAIL_SLOTS),
        ShaderDefVal::UInt("MIP_TAIL_TEXELS".into(), mips::MIP_TAIL_TEXELS),
        ShaderDefVal::UInt("MIP_LEVELS_PER_DISPATCH".into(), mip_levels),
    ];
    let mut span = 1;
    for (stage, &radix) in fft.radices.iter().enumerate() {
        defs.push(ShaderDefVal::UInt(format!("FFT_RADIX_{stage}"), radix));
        defs.push(ShaderDefVal::UInt(format!("FFT_SPAN_{stage}"), span));
        span *= radix;
    }
    defs.extend(OceanBinding::shader_defs());
    if precision == OceanTexturePrecision::Full {
        // `#ifdef` tests presence, not value: the def exists only for full precision.
        defs.push("FULL_PRECISION".into());
    }
    defs
}

impl SpecializedComputePipeline for OceanPipelines {
    type Key = OceanPipelineKey;

    fn specialize(&self, key: Self::Key) -> ComputePipelineDescriptor {
        let (file, entry_point) = key.pass.shader();
        ComputePipelineDescriptor {
            label: Some(key.pass.label().into()),
            layout: vec![self.layout(key.pass).clone()],
            shader: self.shader(file).clone(),
            shader_defs: simulation_shader_defs(
                &OceanFftKernel::new(key.fft_size, key.fields, self.workgroup_storage),
                self.precision,
                self.mip_levels,
            ),
            entry_point: Some(entry_point.into()),
            // Every pass writes its workgroup memory before reading it.
            zero_initialize_workgroup_memory: false,
            ..default()
        }
    }
}

/// The specialised pipelines for the current FFT size: every pass, and the FFT passes for every
/// packed field count (all compiled up front, so a change of the field set never waits).
#[derive(Resource, Clone, Debug)]
pub struct OceanPipelineIds {
    /// FFT size they were specialised for.
    pub fft_size: u32,
    ids: Vec<(OceanPipelineKey, CachedComputePipelineId)>,
}

impl OceanPipelineIds {
    /// The keys of every pipeline at size `fft_size`.
    fn keys(fft_size: u32) -> impl Iterator<Item = OceanPipelineKey> {
        OceanPass::ALL.into_iter().flat_map(move |pass| {
            let counts = if pass.per_field_count() { 1..=4 } else { 4..=4 };
            counts.map(move |fields| OceanPipelineKey {
                pass,
                fft_size,
                fields,
            })
        })
    }

    /// The pipeline of `pass` for `fields` packed fields (ignored by the passes not
    /// specialised per field count).
    pub fn id(&self, pass: OceanPass, fields: u32) -> CachedComputePipelineId {
        let fields = if pass.per_field_count() {
            fields.clamp(1, 4)
        } else {
            4
        };
        self.ids
            .iter()
            .find(|(key, _)| key.pass == pass && key.fields == fields)
            .expect("every pass is specialised")
            .1
    }

    /// Whether every pipeline the chosen FFT algorithm uses has compiled, for every field count.
    pub fn ready(&self, cache: &PipelineCache, algorithm: OceanFftAlgorithm) -> bool {
        let passes: Vec<OceanPass> = std::iter::once(OceanPass::InitialSpectrum)
            .chain(OceanPass::step(algorithm).iter().copied())
            .collect();
        self.ids
            .iter()
            .filter(|(key, _)| passes.contains(&key.pass))
            .all(|(_, id)| cache.get_compute_pipeline(*id).is_some())
    }
}

/// Specialises (or looks up) the pipelines for the current FFT size.
pub fn queue_ocean_pipelines(
    mut commands: Commands,
    ocean: Option<Res<ExtractedOcean>>,
    pipelines: Res<OceanPipelines>,
    mut specialized: ResMut<SpecializedComputePipelines<OceanPipelines>>,
    cache: Res<PipelineCache>,
    ids: Option<Res<OceanPipelineIds>>,
) {
    let Some(ocean) = ocean else {
        return;
    };
    let fft_size = ocean.sea.fft_size();
    if ids.is_some_and(|ids| ids.fft_size == fft_size) {
        return;
    }
    let ids = OceanPipelineIds::keys(fft_size)
        .map(|key| (key, specialized.specialize(&cache, &pipelines, key)))
        .collect();
    commands.insert_resource(OceanPipelineIds { fft_size, ids });
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use naga_oil::compose::{
        ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue,
    };

    use super::*;
    use crate::fft::FFT_SIZES;

    /// The import libraries of the simulation, in dependency order.
    const LIBRARIES: [(&str, &str); 5] = [
        ("types.wgsl", include_str!("types.wgsl")),
        ("bindings.wgsl", include_str!("bindings.wgsl")),
        ("spectrum.wgsl", include_str!("spectrum.wgsl")),
        ("evolve.wgsl", include_str!("evolve.wgsl")),
        ("sampling.wgsl", include_str!("sampling.wgsl")),
    ];

    /// The functions of `sampling.wgsl`.
    const SAMPLING_FUNCTIONS: [&str; 4] = [
        "texture_coordinate",
        "bilinear",
        "trilinear",
        "trilinear_any_lod",
    ];

    /// A composer holding the import libraries `modules` (file name, text), each composed with
    /// `shader_defs`.
    fn composer_of(
        modules: &[(&str, &str)],
        shader_defs: &HashMap<String, ShaderDefValue>,
    ) -> Composer {
        let mut composer = Composer::default();
        for (file, text) in modules {
            composer
                .add_composable_module(ComposableModuleDescriptor {
                    source: text,
                    file_path: file,
                    shader_defs: shader_defs.clone(),
                    ..default()
                })
                .unwrap_or_else(|e| panic!("{file}: {e:?}"));
        }
        composer
    }

    /// Validates a composed probe module with every validation and capability, panicking with
    /// `what` and the error.
    fn validate(module: &naga::Module, what: &str) {
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(module)
        .unwrap_or_else(|e| panic!("{what}: {e:?}"));
    }

    /// Every function of the sampling library composes and validates, also those no pass of the
    /// simulation uses (the surface's vertex stage does), without shader defs.
    #[test]
    fn the_sampling_library_composes_and_validates() {
        let mut composer = composer_of(
            &[("sampling.wgsl", include_str!("sampling.wgsl"))],
            &HashMap::new(),
        );
        let probe = format!(
            "#import bevy_ocean::sampling::{{{}}}
            @group(0) @binding(0) var t: texture_2d_array<f32>;
            @group(0) @binding(1) var<storage, read_write> result: vec4<f32>;
            @compute @workgroup_size(1)
            fn main() {{
                let uv = texture_coordinate(vec2(3.0, 4.0), 250.0, 256.0);
                result = bilinear(t, uv, 0u, 1u) + trilinear(t, uv, 0u, 1.5)
                    + trilinear_any_lod(t, uv, 0u, 2.5);
            }}",
            SAMPLING_FUNCTIONS.join(", ")
        );
        let module = composer
            .make_naga_module(NagaModuleDescriptor {
                source: &probe,
                file_path: "sampling_probe.wgsl",
                ..default()
            })
            .unwrap_or_else(|e| panic!("the sampling probe: {e:?}"));
        validate(&module, "the sampling probe");
    }

    /// The material's `surface.wgsl`, the other user of the sampling library, composes with it
    /// and validates in a vertex and a fragment stage (Bevy's mesh functions stubbed).
    #[test]
    fn the_surface_composes_with_the_sampling_library() {
        let shader_defs = def_values(
            crate::material::surface_shader_defs()
                .into_iter()
                .chain([ShaderDefVal::UInt("MATERIAL_BIND_GROUP".into(), 3)]),
        );
        let mesh_functions = "#define_import_path bevy_pbr::mesh_functions
            fn get_world_from_local(instance_index: u32) -> mat4x4<f32> {
                return mat4x4<f32>(vec4(1.0, 0.0, 0.0, 0.0), vec4(0.0, 1.0, 0.0, 0.0),
                    vec4(0.0, 0.0, 1.0, 0.0), vec4(f32(instance_index), 0.0, 0.0, 1.0));
            }";
        let mut composer = composer_of(
            &[
                ("mesh_functions.wgsl", mesh_functions),
                ("sampling.wgsl", include_str!("sampling.wgsl")),
                ("surface.wgsl", include_str!("../material/surface.wgsl")),
            ],
            &shader_defs,
        );
        let probe = "#import bevy_ocean::surface::{place_vertex, sample_surface}
            @vertex
            fn vertex(@builtin(instance_index) i: u32, @location(0) p: vec3<f32>)
                -> @builtin(position) vec4<f32> {
                return vec4(place_vertex(p, i).world_position, 1.0);
            }
            @fragment
            fn fragment(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
                let s = sample_surface(at.xy);
                return vec4(s.normal, s.foam);
            }";
        let module = composer
            .make_naga_module(NagaModuleDescriptor {
                source: probe,
                file_path: "surface_probe.wgsl",
                shader_defs,
                ..default()
            })
            .unwrap_or_else(|e| panic!("the surface probe: {e:?}"));
        validate(&module, "the surface probe");
    }

    /// The shaders that sample the output textures import the library and define none of its
    /// functions again.
    #[test]
    fn sampling_is_written_once() {
        for (file, text) in [
            ("sim/foam.wgsl", include_str!("foam.wgsl")),
            (
                "material/surface.wgsl",
                include_str!("../material/surface.wgsl"),
            ),
        ] {
            assert!(
                text.contains("#import bevy_ocean::sampling"),
                "{file} does not import bevy_ocean::sampling"
            );
            for function in SAMPLING_FUNCTIONS {
                let definition = format!("fn {function}(");
                assert!(
                    !text.contains(&definition),
                    "{file} defines {function} again"
                );
            }
        }
    }

    fn source(file: &str) -> &'static str {
        match file {
            "initial_spectrum.wgsl" => include_str!("initial_spectrum.wgsl"),
            "fft.wgsl" => include_str!("fft.wgsl"),
            "fft_radix2.wgsl" => include_str!("fft_radix2.wgsl"),
            "assemble.wgsl" => include_str!("assemble.wgsl"),
            "mips.wgsl" => include_str!("mips.wgsl"),
            "foam.wgsl" => include_str!("foam.wgsl"),
            other => panic!("no source for {other}"),
        }
    }

    /// Bevy's shader defs as naga_oil's.
    fn def_values(defs: impl IntoIterator<Item = ShaderDefVal>) -> HashMap<String, ShaderDefValue> {
        defs.into_iter()
            .map(|def| match def {
                ShaderDefVal::Bool(name, value) => (name, ShaderDefValue::Bool(value)),
                ShaderDefVal::Int(name, value) => (name, ShaderDefValue::Int(value)),
                ShaderDefVal::UInt(name, value) => (name, ShaderDefValue::UInt(value)),
            })
            .collect()
    }

    fn defs(
        fft: &OceanFftKernel,
        precision: OceanTexturePrecision,
        mip_levels: u32,
    ) -> HashMap<String, ShaderDefValue> {
        def_values(simulation_shader_defs(fft, precision, mip_levels))
    }

    /// Every pass's WGSL composes with its libraries and validates with naga, for every FFT
    /// size, field count and workgroup-memory layout, both precisions and the mips pass's
    /// levels per dispatch, and declares its bindings at the binding map's indices: a shader
    /// error fails here in seconds, without a GPU.
    #[test]
    fn every_pass_composes_and_validates_with_naga() {
        let layouts = FFT_SIZES.into_iter().flat_map(|n| {
            // Every field count, with WebGPU's default workgroup memory and with more.
            (1..=4).flat_map(move |fields| {
                [16 << 10, 48 << 10].map(|storage| OceanFftKernel::new(n, fields, storage))
            })
        });
        for fft in layouts {
            let n = fft.n;
            let variants = [OceanTexturePrecision::Full, OceanTexturePrecision::Half]
                .into_iter()
                .flat_map(|precision| [1, 2, 6, mips::MAX_MIP_LEVELS].map(|m| (precision, m)));
            for (precision, mip_levels) in variants {
                let shader_defs = defs(&fft, precision, mip_levels);
                let mut composer = composer_of(&LIBRARIES, &shader_defs);
                for pass in OceanPass::ALL {
                    let (file, entry) = pass.shader();
                    let module = composer
                        .make_naga_module(NagaModuleDescriptor {
                            source: source(file),
                            file_path: file,
                            shader_defs: shader_defs.clone(),
                            ..default()
                        })
                        .unwrap_or_else(|e| panic!("{file} (N = {n}, {precision:?}): {e:?}"));
                    let info = naga::valid::Validator::new(
                        naga::valid::ValidationFlags::all(),
                        naga::valid::Capabilities::all(),
                    )
                    .validate(&module)
                    .unwrap_or_else(|e| panic!("{file} (N = {n}): {e:?}"));
                    let (index, _) = module
                        .entry_points
                        .iter()
                        .enumerate()
                        .find(|(_, e)| e.name == entry)
                        .unwrap_or_else(|| panic!("{file} has no entry point {entry}"));
                    // Every resource the entry point uses is in its pass's layout, at the map's
                    // index (group 0).
                    let uses = info.get_entry_point(index);
                    for (handle, global) in module.global_variables.iter() {
                        let Some(binding) = &global.binding else {
                            continue;
                        };
                        if uses[handle].is_empty() {
                            continue;
                        }
                        assert_eq!(binding.group, 0, "{file}");
                        assert!(
                            pass.bindings()
                                .iter()
                                .any(|b| b.indices(mip_levels).contains(&binding.binding)),
                            "{:?} uses binding {} ({:?}), not in its layout {:?}",
                            pass,
                            binding.binding,
                            global.name,
                            pass.bindings()
                        );
                    }
                }
            }
        }
    }
}
