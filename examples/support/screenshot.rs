//! What the examples' headless screenshots share: the image a camera renders into, and writing
//! it as a PNG. Included with `#[path]` beside `headless.rs`; not an example itself.

use bevy::{
    asset::RenderAssetUsages,
    prelude::*,
    render::{
        RenderApp,
        render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages},
    },
};
use bevy_ocean::readback::read_texture;

/// The image the headless camera renders into.
#[derive(Resource)]
pub struct ScreenshotTarget(pub Handle<Image>);

/// Adds an RGBA8 sRGB render target of `size` pixels as the [`ScreenshotTarget`] resource.
pub fn add_screenshot_target(app: &mut App, size: UVec2) {
    let mut image = Image::new_uninit(
        Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.usage |= TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
    let target = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    app.insert_resource(ScreenshotTarget(target));
}

/// Reads the [`ScreenshotTarget`] back and writes it to `path` as a PNG.
pub fn save_screenshot(app: &App, path: &std::path::Path) -> Result<(), String> {
    let target = &app.world().resource::<ScreenshotTarget>().0;
    let data = read_texture(app.sub_app(RenderApp).world(), target, 0)?;
    let bytes: Vec<u8> = data
        .layer(0)
        .iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    image::save_buffer(
        path,
        &bytes,
        data.width,
        data.height,
        image::ColorType::Rgba8,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
