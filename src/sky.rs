//! The sky the ocean reflects: Bevy's physically based atmosphere by default, or an
//! equirectangular EXR/HDR image converted to a cubemap.
//!
//! Takes an [`OceanSky`] on a camera and produces what Bevy needs to draw and reflect it:
//!
//! - [`OceanSky::Atmosphere`]: Bevy's `Atmosphere` (Hillaire, *A scalable and production ready
//!   sky and atmosphere rendering technique*, 2020), with `AtmosphereSettings` and an
//!   `AtmosphereEnvironmentMapLight` on the camera, so reflections match the sky and follow
//!   the sun as it moves (rotate the `DirectionalLight`; use `lux::RAW_SUNLIGHT` and an
//!   exposure near EV100 13, as Bevy's atmosphere example does).
//! - [`OceanSky::Equirectangular`]: a longitude–latitude image (`.exr` or `.hdr`, loaded by
//!   Bevy's image loaders or by [`load_sky_image`] from any path) resampled by
//!   [`equirectangular_to_cubemap`] into a cubemap used as the `Skybox` and, filtered on the
//!   GPU by Bevy's `GeneratedEnvironmentMapLight`, as the reflected environment, both at the
//!   image's brightness clamped to the table's range (`ranges::SKY_BRIGHTNESS`).
//!
//! Image convention: longitude φ = atan2(x, −z) maps to u = ½ + φ/2π (the centre column
//! looks toward −Z, Bevy's forward; u = ¾ toward +X) and the angle from the zenith to v (the
//! top row is the zenith).

use bevy::{
    asset::RenderAssetUsages,
    camera::Hdr,
    image::{CompressedImageFormats, ImageSampler, ImageType},
    light::{
        Atmosphere, AtmosphereEnvironmentMapLight, GeneratedEnvironmentMapLight, Skybox,
        atmosphere::ScatteringMedium,
    },
    pbr::AtmosphereSettings,
    prelude::*,
    render::render_resource::{
        Extent3d, TextureDimension, TextureFormat, TextureViewDescriptor, TextureViewDimension,
    },
};

use crate::settings::ranges;

/// The sky of a camera. Add it to a `Camera3d`; changing it switches the sky.
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default)]
pub enum OceanSky {
    /// Bevy's atmosphere (makes the camera HDR). The default.
    #[default]
    Atmosphere,
    /// An equirectangular image (linear, HDR), as the skybox and the reflected environment.
    Equirectangular {
        /// The image, e.g. `asset_server.load("sky.exr")` or an [`Assets::add`]ed
        /// [`load_sky_image`].
        image: Handle<Image>,
        /// Luminance of an image value of 1, cd/m², in [1, 10⁶] (the table's
        /// [`SKY_BRIGHTNESS`](crate::settings::ranges::SKY_BRIGHTNESS): clamped when applied,
        /// NaN gives 1000). Typical: 1000 for an HDRI of a daylight sky in relative units.
        brightness: f32,
    },
}

/// Largest side of the cubemap faces made from equirectangular images, texels. Faces get the
/// image's resolution (a quarter of its width, rounded up to a power of two), at least
/// [`MIN_SKY_CUBEMAP_FACE_SIZE`].
pub const MAX_SKY_CUBEMAP_FACE_SIZE: u32 = 1024;

/// Smallest side of the cubemap faces made from equirectangular images, texels.
pub const MIN_SKY_CUBEMAP_FACE_SIZE: u32 = 16;

/// Face size of the cubemap made from an equirectangular image `width` texels wide: the
/// image's resolution at the horizon (four faces span its width), a power of two in
/// [[`MIN_SKY_CUBEMAP_FACE_SIZE`], [`MAX_SKY_CUBEMAP_FACE_SIZE`]].
pub fn sky_cubemap_face_size(width: u32) -> u32 {
    (width / 4)
        .next_power_of_two()
        .clamp(MIN_SKY_CUBEMAP_FACE_SIZE, MAX_SKY_CUBEMAP_FACE_SIZE)
}

/// Adds the sky systems. Added by [`crate::OceanPlugin`].
pub struct OceanSkyPlugin;

impl Plugin for OceanSkyPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<OceanSky>()
            .add_systems(PostUpdate, (apply_ocean_sky, build_sky_cubemaps).chain());
    }
}

/// Which equirectangular image a camera's cubemap (in its `Skybox`) was made from.
#[derive(Component)]
struct OceanSkyCubemap {
    source: AssetId<Image>,
}

/// Sets up the atmosphere, or waits for an equirectangular image, when a camera's
/// [`OceanSky`] is added or changed.
fn apply_ocean_sky(
    mut commands: Commands,
    cameras: Query<(Entity, &OceanSky), Changed<OceanSky>>,
    atmospheres: Query<(), With<Atmosphere>>,
    mut media: ResMut<Assets<ScatteringMedium>>,
) {
    let mut have_atmosphere = !atmospheres.is_empty();
    for (camera, sky) in &cameras {
        let mut entity = commands.entity(camera);
        entity.remove::<(OceanSkyCubemap, Skybox, GeneratedEnvironmentMapLight)>();
        match sky {
            OceanSky::Atmosphere => {
                if !have_atmosphere {
                    commands.spawn((
                        Name::new("Ocean atmosphere"),
                        Atmosphere::earth(media.add(ScatteringMedium::earth(256, 256))),
                    ));
                    have_atmosphere = true;
                }
                // Settings the app gave the camera itself are kept.
                commands.entity(camera).insert_if_new((
                    Hdr,
                    AtmosphereSettings::default(),
                    AtmosphereEnvironmentMapLight::default(),
                ));
            }
            OceanSky::Equirectangular { .. } => {
                entity.remove::<(AtmosphereSettings, AtmosphereEnvironmentMapLight)>();
            }
        }
    }
}

/// Converts equirectangular sky images into cubemaps once they are loaded, and attaches them.
fn build_sky_cubemaps(
    mut commands: Commands,
    cameras: Query<(Entity, &OceanSky, Option<&OceanSkyCubemap>)>,
    mut images: ResMut<Assets<Image>>,
    mut failed: Local<Vec<AssetId<Image>>>,
) {
    for (camera, sky, current) in &cameras {
        let OceanSky::Equirectangular { image, brightness } = sky else {
            continue;
        };
        let brightness = ranges::SKY_BRIGHTNESS.clamp(*brightness);
        if let Some(current) = current
            && current.source == image.id()
        {
            continue;
        }
        let Some(source) = images.get(image) else {
            continue;
        };
        let cubemap =
            match equirectangular_to_cubemap(source, sky_cubemap_face_size(source.width())) {
                Ok(cubemap) => images.add(cubemap),
                Err(reason) => {
                    if !failed.contains(&image.id()) {
                        warn!("bevy_ocean: OceanSky::Equirectangular: {reason}; no sky drawn");
                        failed.push(image.id());
                    }
                    continue;
                }
            };
        commands.entity(camera).insert((
            OceanSkyCubemap { source: image.id() },
            Skybox {
                image: Some(cubemap.clone()),
                brightness,
                ..default()
            },
            GeneratedEnvironmentMapLight {
                environment_map: cubemap,
                intensity: brightness,
                ..default()
            },
        ));
    }
}

/// Loads an `.exr` or `.hdr` sky image from any path (e.g. one the user picks at run time).
pub fn load_sky_image(path: &std::path::Path) -> Result<Image, String> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .ok_or_else(|| {
            format!(
                "{}: no file extension (expected .exr or .hdr)",
                path.display()
            )
        })?;
    if extension != "exr" && extension != "hdr" {
        return Err(format!(
            "{}: unsupported sky format .{extension} (expected .exr or .hdr)",
            path.display()
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Image::from_buffer(
        &bytes,
        ImageType::Extension(&extension),
        CompressedImageFormats::NONE,
        false,
        ImageSampler::Default,
        RenderAssetUsages::MAIN_WORLD | RenderAssetUsages::RENDER_WORLD,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

/// The unit direction (Bevy world space, y up) seen at texel centre (`x`, `y`) of cubemap face
/// `face` (+X, −X, +Y, −Y, +Z, −Z) of side `size`, as Bevy's skybox and environment-map
/// shaders sample it (they negate z: cubemaps are left-handed).
pub fn cubemap_direction(face: usize, x: u32, y: u32, size: u32) -> Vec3 {
    let u = 2.0 * (x as f32 + 0.5) / size as f32 - 1.0;
    let v = 2.0 * (y as f32 + 0.5) / size as f32 - 1.0;
    let cube = match face {
        0 => Vec3::new(1.0, -v, -u),
        1 => Vec3::new(-1.0, -v, u),
        2 => Vec3::new(u, 1.0, v),
        3 => Vec3::new(u, -1.0, -v),
        4 => Vec3::new(u, -v, 1.0),
        _ => Vec3::new(-u, -v, -1.0),
    };
    let world = Vec3::new(cube.x, cube.y, -cube.z);
    world.normalize()
}

/// Texture coordinates (u right, v down, in [0, 1]) of direction `d` in an equirectangular
/// image (see the module docs for the convention).
pub fn equirectangular_uv(d: Vec3) -> Vec2 {
    let longitude = d.x.atan2(-d.z);
    let latitude = d.y.clamp(-1.0, 1.0).acos();
    Vec2::new(
        0.5 + longitude / std::f32::consts::TAU,
        latitude / std::f32::consts::PI,
    )
}

/// An equirectangular sky image (Rgba32Float, linear) of `width × height` texels whose texel
/// centres hold `radiance(direction)`, in this module's convention (the inverse of
/// [`equirectangular_uv`]): for procedural skies and tests.
pub fn equirectangular_image(width: u32, height: u32, radiance: impl Fn(Vec3) -> Vec3) -> Image {
    let mut data = Vec::with_capacity((width * height * 16) as usize);
    for y in 0..height {
        for x in 0..width {
            let u = (x as f32 + 0.5) / width as f32;
            let v = (y as f32 + 0.5) / height as f32;
            let longitude = (u - 0.5) * std::f32::consts::TAU;
            let polar = v * std::f32::consts::PI;
            let d = Vec3::new(
                polar.sin() * longitude.sin(),
                polar.cos(),
                -polar.sin() * longitude.cos(),
            );
            let c = radiance(d);
            for value in [c.x, c.y, c.z, 1.0] {
                data.extend(value.to_le_bytes());
            }
        }
    }
    Image::new(
        Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        data,
        TextureFormat::Rgba32Float,
        RenderAssetUsages::MAIN_WORLD | RenderAssetUsages::RENDER_WORLD,
    )
}

/// A procedural clear sky: blue overhead, paler toward the horizon, darker below it, with a sun
/// disc (1.8° in radius, 2000 times the sky) toward `sun` (a unit vector). 512 × 256
/// texels, for [`OceanSky::Equirectangular`] with a brightness of about 4000 cd/m²: a sky where
/// Bevy's atmosphere is not available (it crashes Mesa's software Vulkan, lavapipe 22.3).
pub fn clear_sky_image(sun: Vec3) -> Image {
    equirectangular_image(512, 256, |d| {
        let up = d.y.max(0.0);
        let sky = Vec3::new(0.25, 0.45, 0.95).lerp(Vec3::new(0.75, 0.82, 0.92), (1.0 - up).powi(5));
        let disc = if d.dot(sun) > 0.9995 { 2000.0 } else { 0.0 };
        let below = if d.y < 0.0 { 0.3 } else { 1.0 };
        sky * below + Vec3::splat(disc)
    })
}

/// Resamples an equirectangular image (Rgba32Float, Rgba16Float or 8-bit RGBA) into a cubemap
/// of six `face_size`² faces (Rgba16Float, bilinear, wrapping in longitude). NaN and infinite
/// texels become 0; negative values are clamped to 0.
pub fn equirectangular_to_cubemap(source: &Image, face_size: u32) -> Result<Image, String> {
    let (w, h) = (source.width(), source.height());
    if w < 2 || h < 2 {
        return Err(format!("sky image of {w}×{h} texels is too small"));
    }
    let data = source
        .data
        .as_ref()
        .ok_or_else(|| "sky image has no CPU data".to_string())?;
    let texel = |x: u32, y: u32| -> Vec3 {
        let i = (y * w + x) as usize;
        let c = match source.texture_descriptor.format {
            TextureFormat::Rgba32Float => {
                let at = |c: usize| {
                    let o = (i * 4 + c) * 4;
                    f32::from_le_bytes([data[o], data[o + 1], data[o + 2], data[o + 3]])
                };
                Vec3::new(at(0), at(1), at(2))
            }
            TextureFormat::Rgba16Float => {
                let at = |c: usize| {
                    let o = (i * 4 + c) * 2;
                    crate::readback::f16_to_f32(u16::from_le_bytes([data[o], data[o + 1]]))
                };
                Vec3::new(at(0), at(1), at(2))
            }
            _ => {
                let o = i * 4;
                Vec3::new(data[o] as f32, data[o + 1] as f32, data[o + 2] as f32) / 255.0
            }
        };
        if c.is_finite() {
            c.max(Vec3::ZERO)
        } else {
            Vec3::ZERO
        }
    };
    match source.texture_descriptor.format {
        TextureFormat::Rgba32Float
        | TextureFormat::Rgba16Float
        | TextureFormat::Rgba8Unorm
        | TextureFormat::Rgba8UnormSrgb => {}
        other => return Err(format!("sky image format {other:?} is not supported")),
    }
    if data.len()
        < (w * h) as usize
            * source
                .texture_descriptor
                .format
                .block_copy_size(None)
                .unwrap_or(4) as usize
    {
        return Err("sky image data is shorter than its size".into());
    }
    let sample = |uv: Vec2| -> Vec3 {
        let x = uv.x * w as f32 - 0.5;
        let y = (uv.y * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let xi = |x: f32| (x as i64).rem_euclid(w as i64) as u32;
        let (xa, xb) = (xi(x0), xi(x0 + 1.0));
        let (ya, yb) = (y0 as u32, (y0 as u32 + 1).min(h - 1));
        let top = texel(xa, ya).lerp(texel(xb, ya), fx);
        let bottom = texel(xa, yb).lerp(texel(xb, yb), fx);
        top.lerp(bottom, fy)
    };
    let mut bytes = Vec::with_capacity((6 * face_size * face_size * 8) as usize);
    for face in 0..6 {
        for y in 0..face_size {
            for x in 0..face_size {
                let c = sample(equirectangular_uv(cubemap_direction(face, x, y, face_size)));
                for value in [c.x, c.y, c.z, 1.0] {
                    bytes.extend(half_bits(value.min(65_000.0)).to_le_bytes());
                }
            }
        }
    }
    let mut image = Image::new(
        Extent3d {
            width: face_size,
            height: face_size,
            depth_or_array_layers: 6,
        },
        TextureDimension::D2,
        bytes,
        TextureFormat::Rgba16Float,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_view_descriptor = Some(TextureViewDescriptor {
        dimension: Some(TextureViewDimension::Cube),
        ..default()
    });
    Ok(image)
}

/// IEEE half-precision bits of a finite, non-negative `value` (round to nearest).
fn half_bits(value: f32) -> u16 {
    let bits = value.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127 + 15;
    let mantissa = bits & 0x7f_ffff;
    if value <= 0.0 {
        0
    } else if exponent <= 0 {
        // Subnormal half.
        if exponent < -10 {
            return 0;
        }
        let m = (mantissa | 0x80_0000) >> (1 - exponent);
        ((m + 0x1000) >> 13) as u16
    } else if exponent >= 31 {
        0x7bff
    } else {
        let rounded = ((exponent as u32) << 10) + ((mantissa + 0x1000) >> 13);
        rounded.min(0x7bff) as u16
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::readback::f16_to_f32;

    fn cube_texel(image: &Image, face: usize, x: u32, y: u32) -> Vec3 {
        let size = image.width();
        let data = image.data.as_ref().unwrap();
        let i = ((face as u32 * size * size + y * size + x) * 8) as usize;
        let at = |c: usize| f16_to_f32(u16::from_le_bytes([data[i + 2 * c], data[i + 2 * c + 1]]));
        Vec3::new(at(0), at(1), at(2))
    }

    #[test]
    fn directions_round_trip_through_the_equirectangular_mapping() {
        for face in 0..6 {
            for (x, y) in [(0, 0), (7, 3), (15, 15)] {
                let d = cubemap_direction(face, x, y, 16);
                assert!((d.length() - 1.0).abs() < 1e-5);
                let uv = equirectangular_uv(d);
                let lon = (uv.x - 0.5) * std::f32::consts::TAU;
                let lat = uv.y * std::f32::consts::PI;
                let back = Vec3::new(lat.sin() * lon.sin(), lat.cos(), -lat.sin() * lon.cos());
                assert!((back - d).length() < 1e-4, "{face} {x} {y}: {d} vs {back}");
            }
        }
    }

    #[test]
    fn cubemap_faces_see_the_image_where_bevy_samples_them() {
        // The image encodes the direction it shows as colour: every cubemap texel must hold
        // (close to) the colour of the direction Bevy samples it for.
        let image = equirectangular_image(256, 128, |d| d * 0.5 + Vec3::splat(0.5));
        let cube = equirectangular_to_cubemap(&image, 32).unwrap();
        assert_eq!(cube.texture_descriptor.size.depth_or_array_layers, 6);
        let mut worst = 0.0f32;
        for face in 0..6 {
            for y in (0..32).step_by(3) {
                for x in (0..32).step_by(3) {
                    let expected = cubemap_direction(face, x, y, 32) * 0.5 + Vec3::splat(0.5);
                    worst = worst.max(
                        (cube_texel(&cube, face, x, y) - expected)
                            .abs()
                            .max_element(),
                    );
                }
            }
        }
        assert!(worst < 0.03, "worst texel error {worst}");
        // The +Y face is the zenith; the +Z face holds world −Z (Bevy's cubemaps are
        // left-handed), the image's centre column.
        assert!(cube_texel(&cube, 2, 16, 16).y > 0.99);
        assert!(cube_texel(&cube, 4, 16, 16).z < 0.01);
    }

    #[test]
    fn bad_texels_and_images_are_handled() {
        let image = equirectangular_image(8, 4, |_| Vec3::new(f32::NAN, f32::INFINITY, -5.0));
        let cube = equirectangular_to_cubemap(&image, 4).unwrap();
        for face in 0..6 {
            assert_eq!(cube_texel(&cube, face, 1, 1), Vec3::ZERO);
        }
        let tiny = equirectangular_image(1, 1, |_| Vec3::ONE);
        assert!(equirectangular_to_cubemap(&tiny, 4).is_err());
        assert!(load_sky_image(std::path::Path::new("sky.png")).is_err());
        assert!(load_sky_image(std::path::Path::new("/nonexistent/sky.exr")).is_err());
    }

    #[test]
    fn half_conversion_round_trips() {
        for v in [0.0f32, 1e-6, 0.25, 1.0, 2.5, 1000.0, 65_000.0] {
            let back = f16_to_f32(half_bits(v));
            assert!((back - v).abs() <= v * 1e-3 + 1e-7, "{v} -> {back}");
        }
    }
}
