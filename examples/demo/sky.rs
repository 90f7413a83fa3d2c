//! The sky the demo starts with: Bevy's atmosphere, a procedural gradient sky, or an image
//! (`--sky`).

use bevy::prelude::*;
use bevy_ocean::{
    prelude::*,
    sky::{clear_sky_image, load_sky_image},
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
            image: images.add(clear_sky_image(Scene::default().sun_direction())),
            brightness: 4000.0,
        },
        SkyChoice::Image(path) => OceanSky::Equirectangular {
            image: images.add(load_sky_image(path)?),
            brightness: 1000.0,
        },
    })
}
