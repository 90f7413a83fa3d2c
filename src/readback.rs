//! Blocking readback of simulation textures to the CPU, for baking, debugging and tests.
//!
//! Takes a texture of the render world (any mip, every array layer) and produces its texels as
//! `f32`: float formats as stored, unorm formats normalised to 0..=1 (sRGB *not* decoded),
//! integer formats converted. It waits for the GPU, so it is for tools and tests, not for a
//! game's frame loop.

use bevy::{
    prelude::*,
    render::{
        render_asset::RenderAssets,
        render_resource::{
            BufferDescriptor, BufferUsages, CommandEncoderDescriptor, Extent3d, MapMode, Origin3d,
            PollType, TexelCopyBufferInfo, TexelCopyBufferLayout, TexelCopyTextureInfo,
            TextureAspect, TextureFormat,
        },
        renderer::{RenderDevice, RenderQueue},
        texture::GpuImage,
    },
};

/// Reads one mip level of every layer of `image` back to the CPU, waiting for the GPU.
/// `render_world` is the render sub-app's world, after the frame that wrote the image.
pub fn read_texture(
    render_world: &World,
    image: &Handle<Image>,
    mip: u32,
) -> Result<OceanTextureData, String> {
    let gpu_image = render_world
        .resource::<RenderAssets<GpuImage>>()
        .get(image)
        .ok_or("the image is not on the GPU yet: step at least one frame before reading it")?;
    let desc = &gpu_image.texture_descriptor;
    if mip >= desc.mip_level_count {
        return Err(format!(
            "mip {mip} of a texture with {} levels",
            desc.mip_level_count
        ));
    }
    let format = desc.format;
    let (channels, decode) =
        texel_decoder(format).ok_or_else(|| format!("cannot read back {format:?}"))?;
    let texel_bytes = format
        .block_copy_size(None)
        .ok_or_else(|| format!("{format:?} has no block size"))?;
    let width = (desc.size.width >> mip).max(1);
    let height = (desc.size.height >> mip).max(1);
    let layers = desc.size.depth_or_array_layers;
    let row_bytes = width * texel_bytes;
    let padded_row_bytes = row_bytes.div_ceil(256) * 256;

    let device = render_world.resource::<RenderDevice>();
    let queue = render_world.resource::<RenderQueue>();
    let buffer = device.create_buffer(&BufferDescriptor {
        label: Some("ocean_readback"),
        size: u64::from(padded_row_bytes) * u64::from(height) * u64::from(layers),
        usage: BufferUsages::COPY_DST | BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&CommandEncoderDescriptor {
        label: Some("ocean_readback"),
    });
    encoder.copy_texture_to_buffer(
        TexelCopyTextureInfo {
            texture: &gpu_image.texture,
            mip_level: mip,
            origin: Origin3d::ZERO,
            aspect: TextureAspect::All,
        },
        TexelCopyBufferInfo {
            buffer: &buffer,
            layout: TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row_bytes),
                rows_per_image: Some(height),
            },
        },
        Extent3d {
            width,
            height,
            depth_or_array_layers: layers,
        },
    );
    queue.submit([encoder.finish()]);

    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    device
        .poll(PollType::Wait {
            submission_index: None,
            timeout: None,
        })
        .map_err(|e| format!("the GPU did not finish the readback: {e}"))?;
    receiver
        .recv()
        .map_err(|e| format!("the map callback did not run: {e}"))?
        .map_err(|e| format!("the readback buffer could not be mapped: {e}"))?;

    let bytes = slice.get_mapped_range();
    let mut texels = Vec::with_capacity((width * height * layers * channels) as usize);
    for row in bytes.chunks_exact(padded_row_bytes as usize) {
        for texel in row[..row_bytes as usize].chunks_exact(texel_bytes as usize) {
            decode(texel, &mut texels);
        }
    }
    drop(bytes);
    buffer.unmap();

    Ok(OceanTextureData {
        format,
        width,
        height,
        layers,
        channels,
        texels,
    })
}

type Decoder = fn(&[u8], &mut Vec<f32>);

/// Channel count and byte decoder of each format the tests read back.
fn texel_decoder(format: TextureFormat) -> Option<(u32, Decoder)> {
    fn f32s(texel: &[u8], out: &mut Vec<f32>) {
        out.extend(
            texel
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
    }
    fn f16s(texel: &[u8], out: &mut Vec<f32>) {
        out.extend(
            texel
                .chunks_exact(2)
                .map(|b| f16_to_f32(u16::from_le_bytes([b[0], b[1]]))),
        );
    }
    fn u32s(texel: &[u8], out: &mut Vec<f32>) {
        out.extend(
            texel
                .chunks_exact(4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32),
        );
    }
    fn unorm8(texel: &[u8], out: &mut Vec<f32>) {
        out.extend(texel.iter().map(|&b| f32::from(b) / 255.0));
    }
    fn bgra8(texel: &[u8], out: &mut Vec<f32>) {
        out.extend([texel[2], texel[1], texel[0], texel[3]].map(|b| f32::from(b) / 255.0));
    }
    use TextureFormat as F;
    Some(match format {
        F::Rgba32Float => (4, f32s),
        F::Rg32Float => (2, f32s),
        F::R32Float => (1, f32s),
        F::Rgba16Float => (4, f16s),
        F::Rg16Float => (2, f16s),
        F::R16Float => (1, f16s),
        F::R32Uint => (1, u32s),
        F::Rg32Uint => (2, u32s),
        F::Rgba32Uint => (4, u32s),
        F::R8Unorm => (1, unorm8),
        F::Rg8Unorm => (2, unorm8),
        F::Rgba8Unorm | F::Rgba8UnormSrgb => (4, unorm8),
        F::Bgra8Unorm | F::Bgra8UnormSrgb => (4, bgra8),
        _ => return None,
    })
}

/// IEEE 754 binary16 → binary32, exact for every value (subnormals, infinities, NaN).
pub fn f16_to_f32(bits: u16) -> f32 {
    let sign = u32::from(bits >> 15) << 31;
    let exponent = u32::from((bits >> 10) & 0x1f);
    let mantissa = u32::from(bits & 0x3ff);
    let magnitude = match (exponent, mantissa) {
        (0, 0) => 0,
        // Subnormal: value = mantissa · 2⁻²⁴, exactly representable in f32.
        (0, m) => {
            let value = m as f32 * 2f32.powi(-24);
            return if sign == 0 { value } else { -value };
        }
        (0x1f, 0) => 0xff << 23,
        (0x1f, m) => (0xff << 23) | (m << 13),
        (e, m) => ((e + 127 - 15) << 23) | (m << 13),
    };
    f32::from_bits(sign | magnitude)
}

/// A texture read back to the CPU: `texels[((layer · height + y) · width + x) · channels + c]`.
#[derive(Clone, Debug)]
pub struct OceanTextureData {
    /// The GPU format it was read from.
    pub format: TextureFormat,
    /// Width of the mip level read, in texels.
    pub width: u32,
    /// Height of the mip level read, in texels.
    pub height: u32,
    /// Array layers (1 for a plain 2D texture).
    pub layers: u32,
    /// Channels per texel (1, 2 or 4).
    pub channels: u32,
    /// All channels of all texels, layer-major, then row-major.
    pub texels: Vec<f32>,
}

impl OceanTextureData {
    /// Channel `c` of texel (x, y) of `layer`.
    pub fn get(&self, x: u32, y: u32, layer: u32, c: u32) -> f32 {
        assert!(x < self.width && y < self.height && layer < self.layers && c < self.channels);
        self.texels[(((layer * self.height + y) * self.width + x) * self.channels + c) as usize]
    }

    /// All channels of one layer, row-major.
    pub fn layer(&self, layer: u32) -> &[f32] {
        let len = (self.width * self.height * self.channels) as usize;
        &self.texels[layer as usize * len..(layer as usize + 1) * len]
    }

    /// One channel of one layer, row-major.
    pub fn channel(&self, layer: u32, c: u32) -> Vec<f32> {
        self.layer(layer)
            .iter()
            .skip(c as usize)
            .step_by(self.channels as usize)
            .copied()
            .collect()
    }

    /// True when every value is finite (no NaN, no ±∞).
    pub fn all_finite(&self) -> bool {
        self.texels.iter().all(|v| v.is_finite())
    }
}
