// Every resource of the simulation passes at its index of the binding map (src/sim/bindings.rs,
// `OceanBinding`; the indices arrive as shader defs). Import-only library: a pass imports the
// resources it uses, and its layout (`OceanPass::bindings`) lists the same ones.

#define_import_path bevy_ocean::bindings

#import bevy_ocean::types::{OceanSpectrumParams, OceanFrame, MipGroup, Butterfly, RadixStage}

@group(0) @binding(#{BINDING_PARAMS}) var<uniform> params: OceanSpectrumParams;
@group(0) @binding(#{BINDING_FRAME}) var<uniform> frame: OceanFrame;
// h₀(k⃗) and conj(h₀(−k⃗)) per bin: written by the initial spectrum, read by the FFT.
@group(0) @binding(#{BINDING_H0}) var<storage, read_write> h0: array<vec4<f32>>;
@group(0) @binding(#{BINDING_FREQUENCY_INDEX}) var<storage, read> frequency_index: array<u32>;
@group(0) @binding(#{BINDING_TWIDDLES}) var<storage, read> twiddles: array<vec2<f32>>;
@group(0) @binding(#{BINDING_FIELDS}) var<storage, read_write> fields: array<vec2<f32>>;
@group(0) @binding(#{BINDING_FOAM_STATE}) var<storage, read_write> foam_state: array<f32>;
#ifdef FULL_PRECISION
@group(0) @binding(#{BINDING_DISPLACEMENT}) var displacement: texture_storage_2d_array<rgba32float, write>;
@group(0) @binding(#{BINDING_DERIVATIVES}) var derivatives: texture_storage_2d_array<rgba32float, write>;
@group(0) @binding(#{BINDING_FOAM}) var foam: texture_storage_2d_array<rgba32float, write>;
#else
@group(0) @binding(#{BINDING_DISPLACEMENT}) var displacement: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(#{BINDING_DERIVATIVES}) var derivatives: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(#{BINDING_FOAM}) var foam: texture_storage_2d_array<rgba16float, write>;
#endif
// A mips dispatch: the level below its first of both textures and its continuation (the
// levels it writes are declared in mips.wgsl, which alone binds them).
@group(0) @binding(#{BINDING_MIP_SOURCE_A}) var mip_source_a: texture_2d_array<f32>;
@group(0) @binding(#{BINDING_MIP_SOURCE_B}) var mip_source_b: texture_2d_array<f32>;
@group(0) @binding(#{BINDING_MIP_TAIL}) var<storage, read_write> mip_tail: array<atomic<u32>>;
// Every mip of the displacement and derivatives textures, for the foam pass.
@group(0) @binding(#{BINDING_SAMPLED_DISPLACEMENT}) var sampled_displacement: texture_2d_array<f32>;
@group(0) @binding(#{BINDING_SAMPLED_DERIVATIVES}) var sampled_derivatives: texture_2d_array<f32>;
@group(0) @binding(#{BINDING_MIP_GROUP}) var<uniform> mip_group: MipGroup;
@group(0) @binding(#{BINDING_RADIX2_BUTTERFLIES}) var<storage, read> butterflies: array<Butterfly>;
@group(0) @binding(#{BINDING_RADIX2_SOURCE}) var<storage, read> radix2_source: array<vec2<f32>>;
@group(0) @binding(#{BINDING_RADIX2_TARGET}) var<storage, read_write> radix2_target: array<vec2<f32>>;
@group(0) @binding(#{BINDING_RADIX2_STAGE}) var<uniform> radix2_stage: RadixStage;
