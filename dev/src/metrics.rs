//! The simulation's output channels and how far they are from the f64 reference.

use bevy::prelude::*;
use bevy_ocean::{
    reference::{Field, ReferenceFields},
    sea::OceanSea,
    sim::{OceanClock, OceanImages},
};

use crate::harness::{GpuApp, TextureData};

/// One of the simulation's output textures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OceanTexture {
    /// `OceanImages::displacement`.
    Displacement,
    /// `OceanImages::derivatives`.
    Derivatives,
    /// `OceanImages::foam`.
    Foam,
}

/// What a channel holds in the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelSource {
    /// A field of the reference (times λ when `choppy`).
    Field(Field),
}

/// One output channel: where it is, and what it should hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OceanChannel {
    /// Its name in messages.
    pub name: &'static str,
    /// Its texture.
    pub texture: OceanTexture,
    /// Its channel (r, g, b, a = 0..3).
    pub channel: u32,
    /// What it holds.
    pub source: ChannelSource,
    /// Scaled by the choppiness λ.
    pub choppy: bool,
}

const fn field(
    name: &'static str,
    texture: OceanTexture,
    channel: u32,
    field: Field,
    choppy: bool,
) -> OceanChannel {
    OceanChannel {
        name,
        texture,
        channel,
        source: ChannelSource::Field(field),
        choppy,
    }
}

/// The eight field channels of the displacement and derivatives textures, as
/// `bevy_ocean::sim::OceanImages` documents them.
pub const FIELD_CHANNELS: [OceanChannel; 8] = [
    field(
        "λD_x",
        OceanTexture::Displacement,
        0,
        Field::DisplacementX,
        true,
    ),
    field("h", OceanTexture::Displacement, 1, Field::Height, false),
    field(
        "λD_z",
        OceanTexture::Displacement,
        2,
        Field::DisplacementZ,
        true,
    ),
    field("λ∂D_x/∂z", OceanTexture::Displacement, 3, Field::DxDz, true),
    field("∂h/∂x", OceanTexture::Derivatives, 0, Field::SlopeX, false),
    field("∂h/∂z", OceanTexture::Derivatives, 1, Field::SlopeZ, false),
    field("λ∂D_x/∂x", OceanTexture::Derivatives, 2, Field::DxDx, true),
    field("λ∂D_z/∂z", OceanTexture::Derivatives, 3, Field::DzDz, true),
];

impl OceanChannel {
    /// The reference values of this channel of one cascade, with choppiness `lambda`.
    pub fn expected(&self, fields: &ReferenceFields, lambda: f64) -> Vec<f64> {
        let scale = if self.choppy { lambda } else { 1.0 };
        let ChannelSource::Field(f) = self.source;
        fields.get(f).iter().map(|v| v * scale).collect()
    }

    /// Whether the sea's field set computes this channel (others are zero).
    pub fn computed(&self, sea: &OceanSea) -> bool {
        let count = sea.packed_field_count;
        let ChannelSource::Field(f) = self.source;
        match f {
            Field::Height => true,
            // Rides along with h in packed field 0.
            Field::DxDz => sea.settings.choppiness > 0.0,
            Field::SlopeX | Field::SlopeZ => count >= 2,
            Field::DisplacementX | Field::DisplacementZ => count >= 3,
            Field::DxDx | Field::DzDz => count >= 4,
        }
    }
}

/// Relative L2 error of GPU values against reference values: ‖gpu − reference‖ / ‖reference‖
/// (0 when both are zero).
pub fn relative_l2(gpu: &[f32], reference: &[f64]) -> f64 {
    assert_eq!(gpu.len(), reference.len(), "channel sizes differ");
    let (mut err, mut norm) = (0.0, 0.0);
    for (&g, &r) in gpu.iter().zip(reference) {
        err += (f64::from(g) - r).powi(2);
        norm += r * r;
    }
    if norm == 0.0 {
        if err == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        (err / norm).sqrt()
    }
}

/// The three output textures read back at the simulated time they show.
pub struct Readback {
    /// Displacement.
    pub displacement: TextureData,
    /// Derivatives.
    pub derivatives: TextureData,
    /// Foam and Jacobian.
    pub foam: TextureData,
    /// The simulated time of the frame read, s.
    pub time: f64,
}

impl Readback {
    /// Reads mip 0 of every output texture of the app.
    pub fn of(app: &GpuApp) -> Self {
        let images = app.app.world().resource::<OceanImages>().clone();
        Self {
            displacement: app.read_texture(&images.displacement),
            derivatives: app.read_texture(&images.derivatives),
            foam: app.read_texture(&images.foam),
            time: app.app.world().resource::<OceanClock>().seconds,
        }
    }

    /// The texture a channel lives in.
    pub fn texture(&self, texture: OceanTexture) -> &TextureData {
        match texture {
            OceanTexture::Displacement => &self.displacement,
            OceanTexture::Derivatives => &self.derivatives,
            OceanTexture::Foam => &self.foam,
        }
    }

    /// One channel of one cascade.
    pub fn channel(&self, channel: &OceanChannel, cascade: u32) -> Vec<f32> {
        self.texture(channel.texture)
            .channel(cascade, channel.channel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_l2_of_known_errors() {
        assert_eq!(relative_l2(&[1.0, 2.0], &[1.0, 2.0]), 0.0);
        assert!((relative_l2(&[1.1, 0.0], &[1.0, 0.0]) - 0.1).abs() < 1e-6);
        assert_eq!(relative_l2(&[0.0], &[0.0]), 0.0);
        assert_eq!(relative_l2(&[1.0], &[0.0]), f64::INFINITY);
    }
}
