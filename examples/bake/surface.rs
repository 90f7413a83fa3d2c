//! The maps the bake writes: the surface as the material combines the cascades ([`Surface`]),
//! and float EXRs of a cascade's or the surface's channels.

use bevy_ocean::{prelude::*, readback::OceanTextureData};
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, SmallVec, WritableImage,
};

use crate::CASCADE_CHANNELS;

/// The surface as the material combines the cascades, on the first cascade's grid: each
/// cascade's tile divides the first, so the grid points are texels of every cascade.
pub struct Surface {
    /// Height, m, row-major.
    pub height: Vec<f32>,
    dx: Vec<f32>,
    dz: Vec<f32>,
    slope_x: Vec<f32>,
    slope_z: Vec<f32>,
    jacobian: Vec<f32>,
    /// Foam coverage, row-major.
    pub foam: Vec<f32>,
}

impl Surface {
    pub fn combine(
        sea: &OceanSea,
        displacement: &OceanTextureData,
        derivatives: &OceanTextureData,
        foam: &OceanTextureData,
    ) -> Self {
        let n = sea.fft_size();
        let texels = (n * n) as usize;
        let mut s = Self {
            height: vec![0.0; texels],
            dx: vec![0.0; texels],
            dz: vec![0.0; texels],
            slope_x: vec![0.0; texels],
            slope_z: vec![0.0; texels],
            jacobian: vec![0.0; texels],
            foam: vec![0.0; texels],
        };
        let (mut xx, mut zz, mut xz) = (vec![0.0f32; texels], vec![0.0; texels], vec![0.0; texels]);
        for (c, band) in sea.bands.iter().enumerate() {
            // Texel i of the first cascade is texel i·m of cascade c (m = L₀/L_c, whole).
            let m = (sea.first_tile() / band.tile_length).round() as u32;
            for j in 0..n {
                for i in 0..n {
                    let (x, z) = ((i * m) % n, (j * m) % n);
                    let at = (j * n + i) as usize;
                    let get = |t: &OceanTextureData, channel| t.get(x, z, c as u32, channel);
                    s.dx[at] += get(displacement, 0);
                    s.height[at] += get(displacement, 1);
                    s.dz[at] += get(displacement, 2);
                    xz[at] += get(displacement, 3);
                    s.slope_x[at] += get(derivatives, 0);
                    s.slope_z[at] += get(derivatives, 1);
                    xx[at] += get(derivatives, 2);
                    zz[at] += get(derivatives, 3);
                }
            }
        }
        for at in 0..texels {
            s.jacobian[at] = (1.0 + xx[at]) * (1.0 + zz[at]) - xz[at] * xz[at];
        }
        // The foam texture at the grid points, bilinear (it may have another size).
        let foam_size = foam.width;
        for j in 0..n {
            for i in 0..n {
                let scale = f64::from(foam_size) / f64::from(n);
                let (u, v) = (f64::from(i) * scale, f64::from(j) * scale);
                let (u0, v0) = (u.floor(), v.floor());
                let (fu, fv) = ((u - u0) as f32, (v - v0) as f32);
                let wrap = |k: f64| (k as u32) % foam_size;
                let at = |a: f64, b: f64| foam.get(wrap(a), wrap(b), 0, 0);
                let top = at(u0, v0) + (at(u0 + 1.0, v0) - at(u0, v0)) * fu;
                let bottom = at(u0, v0 + 1.0) + (at(u0 + 1.0, v0 + 1.0) - at(u0, v0 + 1.0)) * fu;
                s.foam[(j * n + i) as usize] = top + (bottom - top) * fv;
            }
        }
        s
    }

    pub fn channels(&self) -> [Vec<f32>; 5] {
        [
            self.height.clone(),
            self.dx.clone(),
            self.dz.clone(),
            self.jacobian.clone(),
            self.foam.clone(),
        ]
    }

    /// Mean of (∂h/∂x)² + (∂h/∂z)² over the grid.
    pub fn slope_variance(&self) -> f64 {
        self.slope_x
            .iter()
            .zip(&self.slope_z)
            .map(|(&x, &z)| f64::from(x).powi(2) + f64::from(z).powi(2))
            .sum::<f64>()
            / self.slope_x.len().max(1) as f64
    }
}

/// One cascade's nine channels as a float EXR.
pub fn write_cascade_exr(
    path: &std::path::Path,
    cascade: u32,
    displacement: &OceanTextureData,
    derivatives: &OceanTextureData,
) -> Result<(), String> {
    let sources = [
        (displacement, 0),
        (displacement, 1),
        (displacement, 2),
        (derivatives, 0),
        (derivatives, 1),
        (derivatives, 2),
        (derivatives, 3),
        (displacement, 3),
    ];
    let mut channels: Vec<(&str, Vec<f32>)> = CASCADE_CHANNELS
        .iter()
        .zip(sources)
        .map(|(name, (texture, channel))| (*name, texture.channel(cascade, channel)))
        .collect();
    let jacobian: Vec<f32> = (0..channels[5].1.len())
        .map(|at| {
            let (xx, zz, xz) = (channels[5].1[at], channels[6].1[at], channels[7].1[at]);
            (1.0 + xx) * (1.0 + zz) - xz * xz
        })
        .collect();
    channels.push(("jacobian", jacobian));
    let size = (displacement.width as usize, displacement.height as usize);
    write_exr(path, &format!("cascade_{cascade}"), size, channels)
}

/// Float channels as one EXR layer.
pub fn write_exr(
    path: &std::path::Path,
    layer_name: &str,
    size: (usize, usize),
    channels: Vec<(&str, Vec<f32>)>,
) -> Result<(), String> {
    let channels = channels
        .into_iter()
        .map(|(name, values)| AnyChannel::new(name, FlatSamples::F32(values)))
        .collect::<SmallVec<_>>();
    let layer = Layer::new(
        size,
        LayerAttributes::named(layer_name),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels),
    );
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}
