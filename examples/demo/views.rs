//! More than one view of the sea: split screen (`--views 2`, two players orbiting on their own)
//! and a picture in picture (`--pip`, a render-to-texture chart view from above shown in an egui
//! window). Every camera draws its own ocean surface (bevy_ocean's per-view surfaces); the
//! simulation is shared.

use bevy::{
    camera::{CameraOutputMode, Exposure, RenderTarget, Viewport},
    prelude::*,
    render::render_resource::{
        BlendState, Extent3d, TextureDimension, TextureFormat, TextureUsages,
    },
    window::PrimaryWindow,
};
use bevy_egui::{EguiContexts, EguiTextureHandle, PrimaryEguiContext, egui};

use crate::{camera::PanOrbit, scene::Scene};

/// The views the command line asked for.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DemoViews {
    /// Side-by-side players, 1 or 2.
    pub players: u32,
    /// A picture-in-picture view.
    pub picture_in_picture: bool,
}

/// A player's camera: its index from the left of the split screen.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Player(pub u32);

/// The picture-in-picture camera and its image.
#[derive(Component, Clone, Debug)]
pub struct PictureInPicture {
    /// The image it renders into.
    pub image: Handle<Image>,
}

/// Pixels of the picture-in-picture image.
pub const PICTURE_SIZE: UVec2 = UVec2::new(320, 180);

/// Where the second player starts: 2 km from the first, another part of the sea.
pub fn second_player_orbit() -> PanOrbit {
    PanOrbit {
        focus: Vec3::new(2000.0, 0.0, 300.0),
        radius: 60.0,
        yaw: -1.9,
        pitch: 0.2,
    }
}

/// The camera that draws egui over the whole window in split screen (the players' cameras
/// each have half of it): drawn last, on a transparent texture blended over the players'.
pub fn ui_camera() -> impl Bundle {
    (
        Camera2d,
        Camera {
            order: 100,
            clear_color: ClearColorConfig::Custom(Color::NONE),
            output_mode: CameraOutputMode::Write {
                blend_state: Some(BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                clear_color: ClearColorConfig::None,
            },
            ..default()
        },
        PrimaryEguiContext,
    )
}

/// The picture-in-picture camera: a chart view from 400 m above the first player's focus,
/// rendered before the players into its own image.
pub fn picture_camera(images: &mut Assets<Image>, scene: &Scene) -> impl Bundle + use<> {
    let mut image = Image::new_uninit(
        Extent3d {
            width: PICTURE_SIZE.x,
            height: PICTURE_SIZE.y,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        default(),
    );
    image.texture_descriptor.usage |=
        TextureUsages::RENDER_ATTACHMENT | TextureUsages::TEXTURE_BINDING | TextureUsages::COPY_SRC;
    let image = images.add(image);
    (
        Camera3d::default(),
        Camera {
            order: -1,
            ..default()
        },
        RenderTarget::Image(image.clone().into()),
        Exposure {
            ev100: scene.exposure,
        },
        scene.tonemapping,
        Transform::from_xyz(0.0, 400.0, 0.0).looking_to(Vec3::NEG_Y, Vec3::NEG_Z),
        PictureInPicture { image },
        Name::new("chart view"),
    )
}

/// Gives each player's camera its half of its target (left, right), as the target resizes.
pub fn lay_out_split_screen(mut players: Query<(&Player, &mut Camera)>) {
    let count = players.iter().count() as u32;
    if count < 2 {
        return;
    }
    for (player, mut camera) in &mut players {
        let Some(size) = camera.physical_target_size() else {
            continue;
        };
        let width = size.x / count;
        if width == 0 || size.y == 0 {
            continue;
        }
        let (position, extent) = (UVec2::new(player.0 * width, 0), UVec2::new(width, size.y));
        let same = camera
            .viewport
            .as_ref()
            .is_some_and(|v| v.physical_position == position && v.physical_size == extent);
        if !same {
            camera.viewport = Some(Viewport {
                physical_position: position,
                physical_size: extent,
                ..default()
            });
        }
    }
}

/// Keeps the picture-in-picture camera above the first player's focus.
pub fn follow_first_player(
    players: Query<(&Player, &PanOrbit)>,
    mut pictures: Query<&mut Transform, With<PictureInPicture>>,
) {
    let Some((_, orbit)) = players.iter().find(|(p, _)| p.0 == 0) else {
        return;
    };
    for mut transform in &mut pictures {
        let at = Vec3::new(orbit.focus.x, 400.0, orbit.focus.z);
        if transform.translation != at {
            transform.translation = at;
        }
    }
}

/// The egui window that shows the picture in picture.
pub fn picture_window(
    mut contexts: EguiContexts,
    pictures: Query<&PictureInPicture>,
    mut texture: Local<Option<egui::TextureId>>,
) -> Result {
    let Ok(picture) = pictures.single() else {
        return Ok(());
    };
    let id = *texture
        .get_or_insert_with(|| contexts.add_image(EguiTextureHandle::Weak(picture.image.id())));
    let ctx = contexts.ctx_mut()?;
    // At most a quarter of the window's width.
    let width = (PICTURE_SIZE.x as f32).min(ctx.content_rect().width() * 0.25);
    let height = width * PICTURE_SIZE.y as f32 / PICTURE_SIZE.x as f32;
    egui::Window::new("Chart view")
        .anchor(egui::Align2::RIGHT_BOTTOM, [-8.0, -8.0])
        .resizable(false)
        .show(ctx, |ui| {
            ui.image(egui::load::SizedTexture::new(id, [width, height]));
            ui.label("400 m above player 1, its own surface");
        });
    Ok(())
}

/// The player whose view is under the cursor (the first without a cursor or a window).
pub fn player_under_cursor(
    window: Option<&Window>,
    players: impl Iterator<Item = (u32, Option<URect>)>,
) -> u32 {
    let cursor = window.and_then(Window::physical_cursor_position);
    let mut first = 0;
    let mut chosen = None;
    for (i, (player, rect)) in players.enumerate() {
        if i == 0 {
            first = player;
        }
        if let (Some(c), Some(rect)) = (cursor, rect)
            && rect.as_rect().contains(c)
        {
            chosen = Some(player);
        }
    }
    chosen.unwrap_or(first)
}

/// The primary window, if any (none headless).
pub type PrimaryWindowQuery<'w, 's> = Query<'w, 's, &'static Window, With<PrimaryWindow>>;

#[cfg(test)]
mod tests {
    use bevy::math::DVec2;

    use super::*;

    #[test]
    fn the_cursor_picks_the_player_whose_half_it_is_in() {
        let halves = [
            (0, Some(URect::new(0, 0, 640, 720))),
            (1, Some(URect::new(640, 0, 1280, 720))),
        ];
        assert_eq!(player_under_cursor(None, halves.into_iter()), 0);
        let mut window = Window::default();
        window.set_physical_cursor_position(Some(DVec2::new(900.0, 100.0)));
        assert_eq!(player_under_cursor(Some(&window), halves.into_iter()), 1);
        window.set_physical_cursor_position(Some(DVec2::new(10.0, 700.0)));
        assert_eq!(player_under_cursor(Some(&window), halves.into_iter()), 0);
    }
}
