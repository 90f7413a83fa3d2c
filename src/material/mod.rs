//! Water shading (design §1.2.6). So far its BRDF: [`brdf`] in plain Rust (the microfacet BRDF,
//! Fresnel, Blinn–Phong and the Atlas subsurface term) and `brdf.wgsl`, its line-by-line WGSL
//! port, which a GPU test compares with the Rust one.

pub mod brdf;

use bevy::{prelude::*, shader::load_shader_library};

/// Registers the material's WGSL libraries (`bevy_ocean::brdf`). Added by [`crate::OceanPlugin`].
pub struct OceanMaterialPlugin;

impl Plugin for OceanMaterialPlugin {
    fn build(&self, app: &mut App) {
        load_shader_library!(app, "brdf.wgsl");
    }
}
