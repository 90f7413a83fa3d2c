//! What the render world gets of the main world every frame.
//!
//! Takes the main world's [`OceanSea`], [`OceanClock`], [`OceanImages`] and [`OceanDemand`] and
//! produces [`ExtractedOcean`] in the render world ([`super::OceanRenderSystems::Extract`]).

use bevy::{prelude::*, render::Extract};

use super::{
    clock::OceanClock,
    images::OceanImages,
    resources::{ALL_CASCADES, OceanDemand},
};
use crate::sea::OceanSea;

/// The render world's copy of what the simulation needs this frame.
#[derive(Resource, Clone, Debug)]
pub struct ExtractedOcean {
    /// The sea (copied when its revision changes).
    pub sea: OceanSea,
    /// The clock.
    pub clock: OceanClock,
    /// The output textures.
    pub images: OceanImages,
    /// Run the simulation this frame ([`OceanDemand`]).
    pub simulate: bool,
    /// Bit c set: cascade c is resolved by some camera ([`OceanDemand::cascades`]).
    pub needed_cascades: u32,
}

/// Copies the clock and the demand into the render world every frame, the sea and the texture
/// handles when they change.
pub fn extract_ocean(
    mut commands: Commands,
    extracted: Option<ResMut<ExtractedOcean>>,
    sea: Extract<Option<Res<OceanSea>>>,
    clock: Extract<Res<OceanClock>>,
    images: Extract<Option<Res<OceanImages>>>,
    demand: Extract<Option<Res<OceanDemand>>>,
) {
    let (Some(sea), Some(images)) = (sea.as_ref(), images.as_ref()) else {
        return;
    };
    let simulate = demand.as_ref().is_none_or(|d| d.simulate);
    let needed_cascades = demand.as_ref().map_or(ALL_CASCADES, |d| d.cascades);
    match extracted {
        Some(mut extracted) => {
            if extracted.sea.revision != sea.revision {
                extracted.sea = (**sea).clone();
            }
            if images.is_changed() {
                extracted.images = (**images).clone();
            }
            extracted.clock = **clock;
            extracted.simulate = simulate;
            extracted.needed_cascades = needed_cascades;
        }
        None => commands.insert_resource(ExtractedOcean {
            sea: (**sea).clone(),
            clock: **clock,
            images: (**images).clone(),
            simulate,
            needed_cascades,
        }),
    }
}
