//! The sky the demo starts with: Bevy's atmosphere, a procedural gradient sky, or an image
//! (`--sky`).

use bevy::prelude::*;
use bevy_ocean::{
    prelude::*,
    sky::{equirectangular_image, load_sky_image},
};

use crate::args::SkyChoice;

/// The sky chosen on the command line.
#[derive(Resource)]
pub struct StartSky(pub OceanSky);

/// The sky of `--sky`, or an error for an unreadable image.
pub fn start_sky(choice: &SkyChoice, images: &mut Assets<Image>) -> Result<OceanSky, String> {
    Ok(match choice {
        SkyChoice::Atmosphere => OceanSky::Atmosphere,
        SkyChoice::Gradient => OceanSky::Equirectangular {
            image: images.add(gradient_sky()),
            brightness: 4000.0,
        },
        SkyChoice::Image(path) => OceanSky::Equirectangular {
            image: images.add(load_sky_image(path)?),
            brightness: 1000.0,
        },
    })
}

/// A clear blue sky brightening toward the horizon. No sun disc: the scene's directional light
/// is the sun, and its reflection is drawn from the light; a disc in the image would reflect it
/// a second time, and the filtered environment map can cut its glow at a cube face (a vertical
/// seam in the glitter at the horizon).
fn gradient_sky() -> Image {
    equirectangular_image(512, 256, |d| {
        let up = d.y.max(0.0);
        let sky = Vec3::new(0.25, 0.45, 0.95).lerp(Vec3::new(0.75, 0.82, 0.92), (1.0 - up).powi(5));
        // Darker below the horizon, without a seam: over 3° below it, where the sea's curved
        // horizon (below the horizontal from any height) leaves a band of this sky in view.
        let t = (-d.y / 0.05).clamp(0.0, 1.0);
        let below = 1.0 - 0.7 * t * t * (3.0 - 2.0 * t);
        sky * below
    })
}
