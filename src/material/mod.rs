//! Water shading (docs/physics.md, *Water shading*): [`OceanMaterial`], a Bevy [`Material`]
//! that displaces the [`crate::surface`] clipmap by the simulation's textures and shades it.
//!
//! Takes the textures of [`crate::sim::OceanImages`], the scene's first `DirectionalLight`
//! (direction, colour, illuminance, shadow maps, and the atmosphere's transmittance when the
//! camera has Bevy's `Atmosphere`), the view's environment map (Bevy's atmosphere-generated
//! one, or [`crate::sky`]'s cubemap of an EXR/HDR image) and `DistanceFog`; produces the lit,
//! fogged, tonemapped (when the camera tonemaps in shader) surface in the forward pass, and the
//! displaced surface in the depth, normal and shadow prepasses.
//!
//! The radiance toward the eye is (Tessendorf 2004; Atlas's subsurface model, docs/physics.md)
//!
//! `L_eye = (1 − F) L_scatter + L_specular + F L_env`, then lerped toward the foam colour by
//! the foam coverage,
//!
//! with `F` Schlick's Fresnel at `N·V` from the refractive indices, `L_specular` the GGX (or
//! Beckmann, [`OceanSpecularModel`])
//! microfacet BRDF with height-correlated Smith masking–shadowing (Heitz, *Understanding the
//! masking-shadowing function*, 2014) or normalised Blinn–Phong, `L_scatter` the empirical
//! subsurface term of Atlas (Mihelich and Tcheblokov, GDC 2019) plus the sky's light scattered
//! by the water body, and `L_env` the environment at the reflected direction with a
//! roughness-dependent mip. Normals are per pixel, from the summed slope and displacement
//! derivatives of every cascade (the exact, chop-corrected normal of the displaced surface).
//!
//! Distance filtering: the vertex stage samples each cascade's displacement at the mip whose
//! texel matches the ring's cell size, so far rings do not alias; the fragment stage samples
//! with hardware mips and adds the slope variance the mips remove (from the spectrum, per
//! cascade and mip level) and that of the waves shorter than the finest cascade to the GGX
//! roughness, a LEADR-style filter (Dupuy et al., *Linear efficient antialiased displacement
//! and reflectance mapping*, 2013): far water gets the broad, dim sun glitter it has in reality
//! instead of sparkling noise.
//!
//! [`brdf`] is the BRDF in plain Rust, mirrored line by line by `brdf.wgsl` and compared with
//! it on the GPU.

pub mod brdf;
mod placement;

pub use placement::{ANCHOR_CELL, MAX_RING_LEVELS, OceanPlacement};

use bevy::{
    asset::embedded_asset,
    mesh::MeshVertexBufferLayoutRef,
    pbr::{MaterialPipeline, MaterialPipelineKey},
    prelude::*,
    reflect::GetPath,
    render::{
        render_asset::RenderAssets,
        render_resource::{
            AsBindGroup, AsBindGroupShaderType, RenderPipelineDescriptor, ShaderType,
            SpecializedMeshPipelineError,
        },
        texture::GpuImage,
    },
    shader::{ShaderDefVal, ShaderRef, load_shader_library},
};

use crate::{
    OceanSystems,
    sea::OceanSea,
    settings::{Checker, MAX_CASCADES, OceanRange, OceanWarning, ranges},
    sim::OceanImages,
    spectrum,
};

/// Mip levels of the slope-variance table: enough for a 1024² cascade (11 mips) plus one for
/// "everything filtered out".
pub const SLOPE_VARIANCE_LEVELS: usize = 12;

/// Cutoff of a box filter of width w: its power transfer |sinc(kw/2)|² falls to ½ at
/// k = 2.78/w, rad (used for the slopes a mip level removes).
pub const BOX_FILTER_CUTOFF: f64 = 2.783;

/// Registers [`OceanMaterial`] and its shaders. Added by [`crate::OceanPlugin`]. It needs
/// [`crate::sim::OceanSimulationPlugin`]: the material samples its textures, and its shaders import
/// the simulation's WGSL sampling library (`bevy_ocean::sampling`), which that plugin registers.
pub struct OceanMaterialPlugin;

impl Plugin for OceanMaterialPlugin {
    fn build(&self, app: &mut App) {
        load_shader_library!(app, "brdf.wgsl");
        load_shader_library!(app, "surface.wgsl");
        embedded_asset!(app, "ocean_surface.wgsl");
        embedded_asset!(app, "ocean_surface_prepass.wgsl");
        app.add_plugins(MaterialPlugin::<OceanMaterial>::default())
            .register_type::<OceanSpecularModel>()
            .register_type::<OceanDebugView>()
            .add_systems(
                PostUpdate,
                (validate_ocean_materials, sync_ocean_materials)
                    .chain()
                    .after(OceanSystems::Simulate),
            );
    }
}

/// The specular model of the sun's reflection.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
pub enum OceanSpecularModel {
    /// GGX microfacet BRDF with height-correlated Smith masking–shadowing and Schlick Fresnel at
    /// the half vector.
    #[default]
    Ggx,
    /// Normalised Blinn–Phong `(s + 8)/(8π) (N·H)^s` times Schlick Fresnel (Blinn 1977:
    /// the cheaper alternative; `s` from [`OceanMaterial::shininess`]).
    BlinnPhong,
    /// Beckmann's distribution with Smith masking–shadowing (Walter et al. 2007) and Schlick
    /// Fresnel: Gaussian microfacet slopes (Beckmann & Spizzichino 1963), the distribution
    /// the LEADR-style filter's slope variance maps to exactly (α² = σ²).
    Beckmann,
}

/// What the surface shows: the shaded water, or one input of the shading for debugging.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
pub enum OceanDebugView {
    /// The shaded surface.
    #[default]
    Shaded,
    /// World-space normal as colour (`0.5 + 0.5 N`).
    Normal,
    /// Foam coverage (white) over the Jacobian (red where J < 1, the crests).
    Foam,
    /// The GGX roughness after the distance filter (grey level).
    Roughness,
    /// Fresnel reflectance F at N·V.
    Fresnel,
    /// Which cascades contribute: red, green, blue, white for cascades 0–3, by the weight of
    /// their slopes.
    Cascades,
    /// The wave height at the surface, m, unscaled: red above sea level, green below (red −
    /// green is the height), blue 0. Crests red and troughs green on screen; exact metres in a
    /// float render target.
    Height,
}

/// The ocean's material. Every field is live: edit the asset (`Assets<OceanMaterial>`) and
/// the next frame shows it. Values out of range are clamped in the shader uniform (NaN gives
/// the default).
///
/// The textures and the simulation's geometry fields (`images`, `tile_lengths`, …) are
/// written by the plugin from [`OceanImages`] and the [`OceanSea`] every time those change.
#[derive(Asset, AsBindGroup, Clone, Debug, Reflect)]
#[uniform(100, GpuOceanMaterial)]
#[reflect(Debug)]
pub struct OceanMaterial {
    /// Refractive index of the water, in [1, 3]. Default 1.333 (F0 ≈ 0.020 against air).
    pub water_ior: f32,
    /// Refractive index of the air, in [1, 3]. Default 1.0.
    pub air_ior: f32,
    /// Perceptual roughness of the water where the simulation resolves every wave, in
    /// [0.03, 1]. Default 0.04. The distance filter and foam add to it.
    pub roughness: f32,
    /// Scale of the slope variance the filter adds for unresolved and filtered-out waves, in
    /// [0, 4]. Default 1 (as the spectrum predicts); 0 turns the LEADR-style filter off.
    pub roughness_filter: f32,
    /// The sun's specular model. Default [`OceanSpecularModel::Ggx`].
    pub specular_model: OceanSpecularModel,
    /// Blinn–Phong shininess s, in [1, 100 000]. Default 1000. Only for
    /// [`OceanSpecularModel::BlinnPhong`].
    pub shininess: f32,
    /// Water scatter colour C_ss (linear RGB albedo-like factor), each in [0, 1].
    /// Default (0.016, 0.070, 0.110).
    pub scatter_color: LinearRgba,
    /// k₁ of Atlas: light through wave crests toward a viewer looking at the sun, per metre of
    /// wave height, in [0, 100]. Default 0.6.
    pub crest_scatter: f32,
    /// k₂ of Atlas: light scattered up toward the viewer, in [0, 100]. Default 0.05.
    pub view_scatter: f32,
    /// k₃ of Atlas: Lambertian scattering of the sun, in [0, 100]. Default 0.02.
    pub lambert_scatter: f32,
    /// k₄ of Atlas: light scattered by air bubbles, in [0, 100]. Default 0.4.
    pub bubble_scatter: f32,
    /// Air bubble colour C_f (linear RGB), each in [0, 1]. Default (0.0, 0.02, 0.016).
    pub bubble_color: LinearRgba,
    /// Air bubble density P_f of clear water, in [0, 1]; foam adds its coverage. Default 0.1.
    pub bubble_density: f32,
    /// Sky light scattered by the water body (irradiance of the environment at the normal times
    /// C_ss), in [0, 10]. Default 0.3. An addition to Atlas's model, which has no ambient term.
    pub ambient_scatter: f32,
    /// Foam albedo (linear RGB), each in [0, 1]. Default (0.80, 0.85, 0.87).
    pub foam_color: LinearRgba,
    /// Perceptual roughness of foam-covered water, in [0.03, 1]. Default 0.7.
    pub foam_roughness: f32,
    /// Scale of the foam coverage, in [0, 10]; 0 hides foam. Default 1.
    pub foam_strength: f32,
    /// Scale of the environment's radiance, in [0, 100]. Default 1.
    pub environment_intensity: f32,
    /// Sky radiance reflected when the view has no environment map: zenith colour (linear
    /// RGB, times the camera's exposure like any radiance). Default (0.2, 0.4, 0.9)·3000.
    pub fallback_sky_zenith: LinearRgba,
    /// Fallback sky radiance at the horizon (see `fallback_sky_zenith`). Default
    /// (0.7, 0.8, 0.9)·4000.
    pub fallback_sky_horizon: LinearRgba,
    /// Radius of the planet the surface curves with, m: 0 draws a flat sea, else in
    /// [1 000 000, 100 000 000]. Default 6 360 000 (Bevy's `Atmosphere::earth`), so the sea
    /// meets the sky at the true horizon.
    pub planet_radius: f32,
    /// Mip bias of the vertex displacement, in [-4, 4]: negative keeps more detail in the
    /// geometry at the risk of aliasing. Default 0.
    pub displacement_lod_bias: f32,
    /// What to show. Default [`OceanDebugView::Shaded`].
    pub debug_view: OceanDebugView,

    /// Displacement and height ([`OceanImages::displacement`]); set by the plugin.
    #[texture(101, dimension = "2d_array")]
    #[sampler(102)]
    pub displacement: Handle<Image>,
    /// Slopes and displacement derivatives ([`OceanImages::derivatives`]); set by the plugin.
    #[texture(103, dimension = "2d_array")]
    pub derivatives: Handle<Image>,
    /// Foam coverage and Jacobian ([`OceanImages::foam`]); set by the plugin.
    #[texture(104, dimension = "2d_array")]
    pub foam: Handle<Image>,
    /// What the shader needs of the simulation; set by the plugin.
    pub simulation: OceanMaterialSimulation,
    /// Where the surface samples the sea from (its anchor and tile phases, for precision far
    /// from the origin); set by the plugin from the followed camera and the
    /// [`crate::surface::OceanOrigin`].
    pub placement: OceanPlacement,
}

/// The simulation's geometry as the material needs it; written by the plugin.
#[derive(Clone, Debug, Default, PartialEq, Reflect)]
pub struct OceanMaterialSimulation {
    /// Tile length of each cascade, m (unused entries 0).
    pub tile_lengths: [f32; MAX_CASCADES],
    /// Number of cascades.
    pub cascades: u32,
    /// Texels per side N.
    pub fft_size: u32,
    /// Slope variance (both axes summed) that mip level m of cascade i leaves out:
    /// `slope_variance[m][i]`, from the spectrum.
    pub slope_variance: [[f32; MAX_CASCADES]; SLOPE_VARIANCE_LEVELS],
    /// Slope variance of the waves shorter than the finest cascade (to
    /// [`spectrum::SHORTEST_RENDERED_WAVELENGTH`]), both axes: [`OceanSea`]'s.
    pub unresolved_slope_variance: f32,
}

impl OceanMaterialSimulation {
    /// The simulation's geometry for `sea`.
    pub fn from_sea(sea: &OceanSea) -> Self {
        let params = &sea.spectrum;
        let bands = &sea.bands;
        let n = sea.fft_size();
        let mut out = Self {
            cascades: bands.len() as u32,
            fft_size: n,
            ..default()
        };
        for (i, band) in bands.iter().enumerate().take(MAX_CASCADES) {
            out.tile_lengths[i] = band.tile_length as f32;
            let texel = band.tile_length / f64::from(n);
            let k_low = band.k_min.max(band.delta_k());
            let mut removed = 0.0_f32;
            for (m, level) in out.slope_variance.iter_mut().enumerate() {
                let cutoff = BOX_FILTER_CUTOFF / (texel * (m as f64).exp2());
                let variance = if m + 1 == SLOPE_VARIANCE_LEVELS {
                    spectrum::band_slope_variance(params, k_low, band.k_max)
                } else {
                    spectrum::band_slope_variance(params, cutoff.max(k_low), band.k_max)
                } as f32;
                // A coarser level removes at least what a finer one did (equal bands differ
                // only by the integration's rounding).
                removed = removed.max(variance);
                level[i] = removed;
            }
        }
        out.unresolved_slope_variance = sea.unresolved_slope_variance as f32;
        out
    }
}

impl Default for OceanMaterial {
    fn default() -> Self {
        Self {
            water_ior: ranges::WATER_IOR.default,
            air_ior: ranges::AIR_IOR.default,
            roughness: ranges::ROUGHNESS.default,
            roughness_filter: ranges::ROUGHNESS_FILTER.default,
            specular_model: OceanSpecularModel::Ggx,
            shininess: ranges::SHININESS.default,
            scatter_color: LinearRgba::rgb(0.016, 0.070, 0.110),
            crest_scatter: ranges::CREST_SCATTER.default,
            view_scatter: ranges::VIEW_SCATTER.default,
            lambert_scatter: ranges::LAMBERT_SCATTER.default,
            bubble_scatter: ranges::BUBBLE_SCATTER.default,
            bubble_color: LinearRgba::rgb(0.0, 0.02, 0.016),
            bubble_density: ranges::BUBBLE_DENSITY.default,
            ambient_scatter: ranges::AMBIENT_SCATTER.default,
            foam_color: LinearRgba::rgb(0.80, 0.85, 0.87),
            foam_roughness: ranges::FOAM_ROUGHNESS.default,
            foam_strength: ranges::FOAM_STRENGTH.default,
            environment_intensity: ranges::ENVIRONMENT_INTENSITY.default,
            fallback_sky_zenith: LinearRgba::rgb(0.2, 0.4, 0.9) * 3000.0,
            fallback_sky_horizon: LinearRgba::rgb(0.7, 0.8, 0.9) * 4000.0,
            planet_radius: ranges::PLANET_RADIUS.default,
            displacement_lod_bias: ranges::DISPLACEMENT_LOD_BIAS.default,
            debug_view: OceanDebugView::Shaded,
            displacement: Handle::default(),
            derivatives: Handle::default(),
            foam: Handle::default(),
            simulation: OceanMaterialSimulation::default(),
            placement: OceanPlacement::default(),
        }
    }
}

/// The material's uniform, `OceanMaterial` in `surface.wgsl`.
#[derive(Clone, Copy, Debug, Default, ShaderType)]
pub struct GpuOceanMaterial {
    /// Tile length per cascade, m.
    pub tile_lengths: Vec4,
    /// xy: the placement's anchor (world x, z), m.
    pub anchor: Vec4,
    /// Tile phase along x per cascade.
    pub phase_x: Vec4,
    /// Tile phase along z per cascade.
    pub phase_z: Vec4,
    /// Lattice offsets of the rings relative to the anchor, m: xy ring 2j, zw ring 2j + 1.
    pub ring_offsets: [Vec4; MAX_RING_LEVELS / 2],
    /// Cell of the finest ring, m.
    pub finest_cell: f32,
    /// `slope_variance[m]`: per cascade.
    pub slope_variance: [Vec4; SLOPE_VARIANCE_LEVELS],
    /// rgb: C_ss; a: k₁.
    pub scatter: Vec4,
    /// rgb: C_f; a: P_f.
    pub bubbles: Vec4,
    /// rgb: foam albedo; a: foam roughness.
    pub foam: Vec4,
    /// rgb: fallback zenith radiance.
    pub sky_zenith: Vec4,
    /// rgb: fallback horizon radiance.
    pub sky_horizon: Vec4,
    /// Number of cascades.
    pub cascade_count: u32,
    /// N as a float.
    pub fft_size: f32,
    /// Unresolved slope variance × filter scale.
    pub unresolved_slope_variance: f32,
    /// Filter scale on the table.
    pub roughness_filter: f32,
    /// Base perceptual roughness.
    pub roughness: f32,
    /// Fresnel F0.
    pub normal_reflectance: f32,
    /// 0 GGX, 1 Blinn–Phong, 2 Beckmann.
    pub specular_model: u32,
    /// Blinn–Phong exponent.
    pub shininess: f32,
    /// k₂.
    pub view_scatter: f32,
    /// k₃.
    pub lambert_scatter: f32,
    /// k₄.
    pub bubble_scatter: f32,
    /// Ambient scatter.
    pub ambient_scatter: f32,
    /// Foam coverage scale.
    pub foam_strength: f32,
    /// Environment scale.
    pub environment_intensity: f32,
    /// Planet radius, m (0: flat).
    pub planet_radius: f32,
    /// Vertex mip bias.
    pub displacement_lod_bias: f32,
    /// [`OceanDebugView`] as an index.
    pub debug_view: u32,
}

/// `value` clamped into `range`, `default` when NaN or infinite.
fn bounded(value: f32, range: &OceanRange, default: f32) -> f32 {
    if value.is_finite() {
        range.clamp(value)
    } else {
        default
    }
}

fn bounded_color(color: LinearRgba, range: &OceanRange, default: LinearRgba) -> Vec3 {
    let c = color.to_vec3();
    let d = default.to_vec3();
    Vec3::new(
        bounded(c.x, range, d.x),
        bounded(c.y, range, d.y),
        bounded(c.z, range, d.z),
    )
}

impl OceanMaterial {
    /// Every range of the material ([`ranges::MATERIAL`]): one per `f32` field, by its
    /// reflected path, then the colour channels' ([`ranges::ALBEDO_CHANNEL`],
    /// [`ranges::RADIANCE_CHANNEL`]).
    pub const RANGES: &[OceanRange] = &ranges::MATERIAL;

    /// Clamps every shading parameter into its documented range (NaN and infinities give the
    /// default) and returns one warning per field that changed. The uniform clamps the same
    /// way, so an unvalidated material never puts NaN on screen either.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let d = OceanMaterial::default();
        let mut checker = Checker::new("OceanMaterial");
        // Every range but the colour channels' names an `f32` field (tested); the special value
        // of `planet_radius`, 0, is a flat sea.
        for range in Self::RANGES {
            if let Ok(value) = self.path_mut::<f32>(range.field) {
                checker.clamp(range, value);
            }
        }
        let mut color =
            |name: &str, c: &mut LinearRgba, range: &OceanRange, default: LinearRgba| {
                let fixed = bounded_color(*c, range, default);
                if fixed != c.to_vec3() {
                    let message = format!(
                        "{c:?} has channels outside [{}, {}]; using {fixed}",
                        range.min, range.max
                    );
                    checker.warn(name, message);
                    *c = LinearRgba::from_vec3(fixed);
                }
            };
        let (albedo, radiance) = (&ranges::ALBEDO_CHANNEL, &ranges::RADIANCE_CHANNEL);
        color(
            "scatter_color",
            &mut self.scatter_color,
            albedo,
            d.scatter_color,
        );
        color(
            "bubble_color",
            &mut self.bubble_color,
            albedo,
            d.bubble_color,
        );
        color("foam_color", &mut self.foam_color, albedo, d.foam_color);
        color(
            "fallback_sky_zenith",
            &mut self.fallback_sky_zenith,
            radiance,
            d.fallback_sky_zenith,
        );
        color(
            "fallback_sky_horizon",
            &mut self.fallback_sky_horizon,
            radiance,
            d.fallback_sky_horizon,
        );
        checker.finish()
    }
}

/// Validates [`OceanMaterial`]s when they are added or changed: out-of-range fields are clamped
/// in the asset with one warning per field.
pub fn validate_ocean_materials(
    mut events: MessageReader<AssetEvent<OceanMaterial>>,
    mut materials: ResMut<Assets<OceanMaterial>>,
) {
    let ids: Vec<_> = events
        .read()
        .filter_map(|e| match e {
            AssetEvent::Added { id } | AssetEvent::Modified { id } => Some(*id),
            _ => None,
        })
        .collect();
    for id in ids {
        let Some(material) = materials.get(id) else {
            continue;
        };
        let mut fixed = material.clone();
        let warnings = fixed.validate();
        if warnings.is_empty() {
            continue;
        }
        for warning in warnings {
            warn!("bevy_ocean: {warning}");
        }
        if let Some(mut material) = materials.get_mut(id) {
            *material = fixed;
        }
    }
}

impl AsBindGroupShaderType<GpuOceanMaterial> for OceanMaterial {
    fn as_bind_group_shader_type(&self, _images: &RenderAssets<GpuImage>) -> GpuOceanMaterial {
        // The ranges live in `validate` alone; a material changed after validation is clamped
        // here the same way (silently: `validate_ocean_materials` warns).
        let mut m = self.clone();
        m.validate();
        let sim = &m.simulation;
        let mut slope_variance = [Vec4::ZERO; SLOPE_VARIANCE_LEVELS];
        for (out, level) in slope_variance.iter_mut().zip(sim.slope_variance) {
            // NaN.max(0) is 0.
            *out = Vec4::from_array(level).max(Vec4::ZERO);
        }
        let placement = &m.placement;
        let finite = |v: Vec2| if v.is_finite() { v } else { Vec2::ZERO };
        let phases = placement.phases.map(finite);
        let anchor = finite(placement.anchor);
        GpuOceanMaterial {
            tile_lengths: Vec4::from_array(sim.tile_lengths),
            anchor: Vec4::new(anchor.x, anchor.y, 0.0, 0.0),
            phase_x: Vec4::from_array(phases.map(|p| p.x)),
            phase_z: Vec4::from_array(phases.map(|p| p.y)),
            ring_offsets: std::array::from_fn(|j| {
                let [a, b] = [2 * j, 2 * j + 1].map(|l| finite(placement.lattice_offsets[l]));
                Vec4::new(a.x, a.y, b.x, b.y)
            }),
            finest_cell: if placement.finest_cell.is_finite() && placement.finest_cell > 0.0 {
                placement.finest_cell
            } else {
                1.0
            },
            slope_variance,
            scatter: m.scatter_color.to_vec3().extend(m.crest_scatter),
            bubbles: m.bubble_color.to_vec3().extend(m.bubble_density),
            foam: m.foam_color.to_vec3().extend(m.foam_roughness),
            sky_zenith: m.fallback_sky_zenith.to_vec3().extend(0.0),
            sky_horizon: m.fallback_sky_horizon.to_vec3().extend(0.0),
            cascade_count: sim.cascades.min(MAX_CASCADES as u32),
            fft_size: sim.fft_size.max(1) as f32,
            unresolved_slope_variance: sim.unresolved_slope_variance.max(0.0),
            roughness_filter: m.roughness_filter,
            roughness: m.roughness,
            normal_reflectance: brdf::fresnel_f0(m.air_ior, m.water_ior),
            specular_model: match m.specular_model {
                OceanSpecularModel::Ggx => 0,
                OceanSpecularModel::BlinnPhong => 1,
                OceanSpecularModel::Beckmann => 2,
            },
            shininess: m.shininess,
            view_scatter: m.view_scatter,
            lambert_scatter: m.lambert_scatter,
            bubble_scatter: m.bubble_scatter,
            ambient_scatter: m.ambient_scatter,
            foam_strength: m.foam_strength,
            environment_intensity: m.environment_intensity,
            planet_radius: m.planet_radius,
            displacement_lod_bias: m.displacement_lod_bias,
            debug_view: m.debug_view as u32,
        }
    }
}

/// The WGSL constants of the surface shaders, defined here once.
pub fn surface_shader_defs() -> Vec<ShaderDefVal> {
    let mut defs = brdf::brdf_shader_defs();
    defs.push(ShaderDefVal::UInt(
        "OCEAN_MAX_CASCADES".into(),
        MAX_CASCADES as u32,
    ));
    defs.push(ShaderDefVal::UInt(
        "SLOPE_VARIANCE_LEVELS".into(),
        SLOPE_VARIANCE_LEVELS as u32,
    ));
    defs.push(ShaderDefVal::UInt(
        "OCEAN_RING_OFFSET_VECTORS".into(),
        (MAX_RING_LEVELS / 2) as u32,
    ));
    defs
}

impl Material for OceanMaterial {
    fn vertex_shader() -> ShaderRef {
        "embedded://bevy_ocean/material/ocean_surface.wgsl".into()
    }

    fn fragment_shader() -> ShaderRef {
        "embedded://bevy_ocean/material/ocean_surface.wgsl".into()
    }

    fn prepass_vertex_shader() -> ShaderRef {
        "embedded://bevy_ocean/material/ocean_surface_prepass.wgsl".into()
    }

    fn specialize(
        _pipeline: &MaterialPipeline,
        descriptor: &mut RenderPipelineDescriptor,
        _layout: &MeshVertexBufferLayoutRef,
        _key: MaterialPipelineKey<Self>,
    ) -> Result<(), SpecializedMeshPipelineError> {
        let defs = surface_shader_defs();
        descriptor.vertex.shader_defs.extend(defs.iter().cloned());
        if let Some(fragment) = descriptor.fragment.as_mut() {
            fragment.shader_defs.extend(defs);
        }
        // Steep crests show their back faces at grazing angles: draw both sides.
        descriptor.primitive.cull_mode = None;
        Ok(())
    }
}

/// Writes the simulation's textures and geometry into every [`OceanMaterial`] whose copy is
/// stale: when [`OceanImages`] or the [`OceanSea`] change, and into new materials.
pub fn sync_ocean_materials(
    sea: Res<OceanSea>,
    images: Option<Res<OceanImages>>,
    mut materials: ResMut<Assets<OceanMaterial>>,
    mut events: MessageReader<AssetEvent<OceanMaterial>>,
    mut cached: Local<Option<(u64, OceanMaterialSimulation)>>,
) {
    let Some(images) = images else {
        return;
    };
    let added = events.read().any(|e| {
        matches!(
            e,
            AssetEvent::Added { .. } | AssetEvent::LoadedWithDependencies { .. }
        )
    });
    if cached
        .as_ref()
        .is_none_or(|(revision, _)| *revision != sea.revision)
    {
        *cached = Some((sea.revision, OceanMaterialSimulation::from_sea(&sea)));
    } else if !added && !images.is_changed() {
        return;
    }
    let Some((_, simulation)) = cached.as_ref() else {
        return;
    };
    let stale: Vec<AssetId<OceanMaterial>> = materials
        .iter()
        .filter(|(_, m)| {
            m.displacement != images.displacement
                || m.derivatives != images.derivatives
                || m.foam != images.foam
                || m.simulation != *simulation
        })
        .map(|(id, _)| id)
        .collect();
    for id in stale {
        if let Some(mut material) = materials.get_mut(id) {
            material.displacement = images.displacement.clone();
            material.derivatives = images.derivatives.clone();
            material.foam = images.foam.clone();
            material.simulation = simulation.clone();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ranges::checks;

    #[test]
    fn defaults_are_valid_and_bad_values_are_clamped_once() {
        let mut material = OceanMaterial::default();
        assert!(material.validate().is_empty());
        material.roughness = f32::NAN;
        material.water_ior = 0.2;
        material.foam_color = LinearRgba::rgb(2.0, -1.0, 0.5);
        material.planet_radius = 10.0;
        let warnings = material.validate();
        assert_eq!(warnings.len(), 4, "{warnings:?}");
        for field in ["roughness", "water_ior", "foam_color", "planet_radius"] {
            assert!(
                warnings.iter().any(|w| w.field == field),
                "{field}: {warnings:?}"
            );
        }
        assert!(
            warnings
                .iter()
                .all(|w| w.to_string().starts_with("OceanMaterial."))
        );
        assert_eq!(material.roughness, OceanMaterial::default().roughness);
        assert_eq!(material.water_ior, 1.0);
        assert!(
            material.validate().is_empty(),
            "a second pass changes nothing"
        );
        // 0 keeps the flat sea.
        material.planet_radius = 0.0;
        assert!(material.validate().is_empty());
    }

    /// A new `f32` field without a range, or a range that `validate` misses, fails here.
    #[test]
    fn every_f32_field_has_a_range_and_every_range_is_validated() {
        let colour = "a colour: every channel is clamped to ALBEDO_CHANNEL";
        let radiance = "a radiance: every channel is clamped to RADIANCE_CHANNEL";
        checks::assert_every_f32_is_ranged(
            "OceanMaterial",
            &OceanMaterial::default(),
            OceanMaterial::RANGES,
            &[],
            &[
                ("scatter_color", colour),
                ("bubble_color", colour),
                ("foam_color", colour),
                ("fallback_sky_zenith", radiance),
                ("fallback_sky_horizon", radiance),
                (
                    "simulation",
                    "written by the plugin from the sea, not a setting",
                ),
                (
                    "placement",
                    "written by the plugin from the camera and the origin, not a setting",
                ),
            ],
        );
        checks::assert_every_range_is_validated(
            "OceanMaterial",
            OceanMaterial::RANGES,
            &[ranges::ALBEDO_CHANNEL, ranges::RADIANCE_CHANNEL],
            OceanMaterial::validate,
        );
    }

    #[test]
    fn the_uniform_is_finite_for_any_input() {
        let mut material = OceanMaterial {
            roughness: f32::INFINITY,
            shininess: f32::NAN,
            scatter_color: LinearRgba::rgb(f32::NAN, 1e30, -3.0),
            ..default()
        };
        material.simulation.slope_variance[3][1] = f32::NAN;
        let images = RenderAssets::<GpuImage>::default();
        let gpu: GpuOceanMaterial = material.as_bind_group_shader_type(&images);
        let values = [gpu.roughness, gpu.shininess, gpu.normal_reflectance]
            .into_iter()
            .chain(gpu.scatter.to_array())
            .chain(
                gpu.slope_variance
                    .iter()
                    .flat_map(bevy::prelude::Vec4::to_array),
            );
        for v in values {
            assert!(v.is_finite(), "{gpu:?}");
        }
        assert!((gpu.normal_reflectance - 0.0204).abs() < 1e-3);
    }

    #[test]
    fn filtered_slope_variance_grows_with_the_mip_level() {
        let sim = OceanMaterialSimulation::from_sea(&OceanSea::default());
        assert_eq!(sim.cascades, 3);
        for i in 0..3 {
            // Mip 0 keeps every simulated wave; each level filters out more; the last entry is
            // the cascade's whole slope variance.
            assert_eq!(sim.slope_variance[0][i], 0.0);
            for m in 1..SLOPE_VARIANCE_LEVELS {
                assert!(
                    sim.slope_variance[m][i] >= sim.slope_variance[m - 1][i],
                    "cascade {i}, level {m}: {:?}",
                    sim.slope_variance.map(|l| l[i])
                );
            }
            assert!(sim.slope_variance[SLOPE_VARIANCE_LEVELS - 1][i] > 0.0);
        }
        // Waves shorter than the finest cascade hold slope variance too (the spectrum's tail).
        assert!(sim.unresolved_slope_variance > 0.0 && sim.unresolved_slope_variance < 0.1);
    }
}
