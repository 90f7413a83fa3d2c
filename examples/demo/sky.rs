//! The sky the demo starts with: Bevy's atmosphere, a procedural gradient sky, or an image
//! (`--sky`).

use bevy::prelude::*;
use bevy_ocean::{
    prelude::*,
    sky::{equirectangular_image, load_sky_image},
};

use crate::{args::SkyChoice, scene::Scene};

/// The sky chosen on the command line.
#[derive(Resource)]
pub struct StartSky(pub OceanSky);

/// The sky of `--sky`, or an error for an unreadable image.
pub fn start_sky(choice: &SkyChoice, images: &mut Assets<Image>) -> Result<OceanSky, String> {
    Ok(match choice {
        SkyChoice::Atmosphere => OceanSky::Atmosphere,
        SkyChoice::Gradient => OceanSky::Equirectangular {
            image: images.add(gradient_sky(Scene::default().sun_direction())),
            brightness: 4000.0,
        },
        SkyChoice::Image(path) => OceanSky::Equirectangular {
            image: images.add(load_sky_image(path)?),
            brightness: 1000.0,
        },
    })
}

/// A clear blue sky brightening toward the horizon, with a sun disc toward `sun`.
fn gradient_sky(sun: Vec3) -> Image {
    equirectangular_image(512, 256, |d| {
        let up = d.y.max(0.0);
        let sky = Vec3::new(0.25, 0.45, 0.95).lerp(Vec3::new(0.75, 0.82, 0.92), (1.0 - up).powi(5));
        let disc = if d.dot(sun) > 0.9995 { 2000.0 } else { 0.0 };
        let below = if d.y < 0.0 { 0.3 } else { 1.0 };
        sky * below + Vec3::splat(disc)
    })
}
