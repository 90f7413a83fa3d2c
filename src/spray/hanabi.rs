//! Feature `spray`: the spray of [`super`] drawn as bevy_hanabi GPU particles.
//!
//! Takes each frame's [`OceanSprayPlan`] and produces one particle effect's spawns: the plan's
//! sites go to the effect's properties (a position and a velocity per slot of
//! [`SPRAY_SITES`], the slots' first particle indices, the frame's total, the wind), and the
//! effect's spawner spawns the total. On the GPU, each new particle takes the slot its
//! particle counter falls in (the counter modulo the total runs once through 0 … total − 1 over
//! a frame's particles, so every slot gets exactly its count), spreads over the sampled points'
//! spacing, rises with a random share of `lift`, falls under gravity with a drag toward the
//! wind, fades in as it leaves the water and out as it comes back to it (over 0.3 m of height)
//! or nears its lifetime, and dies when it falls back to the height of the crest it left, or
//! comes within half the clearance of the camera. It is drawn as a soft round puff
//! facing the camera, of the plan's radiance ([`super::spray_radiance`]: the foam's colour lit
//! by the sun and the sky).
//!
//! The effect is rebuilt when a setting it is made of changes (capacity, clearance, lift, drag,
//! lifetime, size, opacity); the rate settings act at once. What it costs is the planner's CPU time
//! ([`super`]: one evaluation of the wave fields per sampled point) and one init and one
//! update dispatch of bevy_hanabi, plus the particles' draw.

use bevy::{
    asset::RenderAssetUsages,
    prelude::*,
    render::{
        RenderApp,
        render_resource::{Extent3d, TextureDimension, TextureFormat},
    },
};
use bevy_hanabi::{
    AccelModifier, Attribute, ColorBlendMask, ColorBlendMode, ColorOverLifetimeModifier,
    CompiledParticleEffect, EffectAsset, EffectMaterial, EffectProperties, EffectSpawner,
    EffectSystems, ExprWriter, Gradient, HanabiPlugin, ImageSampleMapping, KillAabbModifier,
    KillSphereModifier, OrientMode, OrientModifier, ParticleEffect, ParticleTextureModifier,
    ScalarType, SetAttributeModifier, SimulationCondition, SpawnerSettings, Value, VectorType,
};

use super::{OceanSpray, OceanSprayPlan, OceanSprayStats, SPRAY_SITES, plan_ocean_spray};
use crate::query::update_ocean_waves;

/// Spray from breaking crests, drawn with bevy_hanabi. Add it after `DefaultPlugins` and
/// [`crate::OceanPlugin`]; it adds `HanabiPlugin` unless the app has it already (add yours
/// first). Without a renderer the spray is planned but not drawn, with one warning.
pub struct OceanSprayPlugin;

/// The spray's systems in `PostUpdate`, in this order.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OceanSpraySystems {
    /// Plans the frame's sites from the wave queries ([`plan_ocean_spray`]).
    Plan,
    /// Keeps the effect in step with [`OceanSpray`] and hands it the plan (after
    /// bevy_hanabi's spawners tick).
    Emit,
}

/// Marks the spray's particle effect entity (spawned by the plugin).
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component)]
pub struct OceanSprayEffect {
    /// The settings the effect's asset is made of.
    look: SprayLook,
}

/// The settings an effect asset is made of: a change rebuilds it.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
struct SprayLook {
    max_particles: u32,
    clearance: f32,
    lift: f32,
    drag: f32,
    lifetime: f32,
    size: f32,
    opacity: f32,
}

impl SprayLook {
    fn of(spray: &OceanSpray) -> Self {
        Self {
            max_particles: spray.max_particles,
            clearance: spray.clearance,
            lift: spray.lift,
            drag: spray.drag,
            lifetime: spray.lifetime,
            size: spray.size,
            opacity: spray.opacity,
        }
    }
}

impl Plugin for OceanSprayPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<OceanSpray>()
            .register_type::<OceanSpray>()
            .register_type::<OceanSprayEffect>()
            .init_resource::<OceanSprayPlan>()
            .init_resource::<OceanSprayStats>();
        if !app.is_plugin_added::<HanabiPlugin>() {
            if app.get_sub_app(RenderApp).is_some() {
                app.add_plugins(HanabiPlugin);
            } else {
                warn!(
                    "bevy_ocean: OceanSprayPlugin without a renderer: the spray is planned \
                     (OceanSprayPlan) but not drawn"
                );
            }
        }
        app.configure_sets(
            PostUpdate,
            (
                OceanSpraySystems::Plan.after(update_ocean_waves),
                OceanSpraySystems::Emit
                    .after(OceanSpraySystems::Plan)
                    .after(EffectSystems::TickSpawners),
            ),
        )
        .add_systems(
            PostUpdate,
            (
                plan_ocean_spray.in_set(OceanSpraySystems::Plan),
                (sync_ocean_spray_effect, emit_ocean_spray)
                    .chain()
                    .in_set(OceanSpraySystems::Emit),
            ),
        );
    }
}

/// The names of the effect's properties, made once.
static NAMES: std::sync::LazyLock<PropertyNames> = std::sync::LazyLock::new(PropertyNames::new);

/// The names of the effect's per-site properties.
struct PropertyNames {
    positions: Vec<String>,
    velocities: Vec<String>,
    edges: Vec<String>,
}

impl PropertyNames {
    fn new() -> Self {
        let names = |prefix: &str, count: usize| -> Vec<String> {
            (0..count).map(|k| format!("{prefix}{k}")).collect()
        };
        Self {
            positions: names("site_position_", SPRAY_SITES),
            velocities: names("site_velocity_", SPRAY_SITES),
            edges: names("site_first_", SPRAY_SITES / 4),
        }
    }
}

/// The slots' first indices come four to a property.
const _: () = assert!(SPRAY_SITES.is_multiple_of(4));

/// The frame's total.
const TOTAL: &str = "total";
/// The sampled points' spacing, m.
const SPACING: &str = "spacing";
/// The wind's velocity, m/s.
const WIND: &str = "wind";
/// The sea's gravity, m/s².
const GRAVITY: &str = "gravity";
/// The primary camera's position, m.
const CAMERA: &str = "camera";
/// A puff's radiance times the exposure, and its opacity's share.
const LIGHT: &str = "light";

/// Height over which a puff fades in after leaving the water and out before meeting it, m.
const FADE_HEIGHT: f32 = 0.3;

/// Texels per side of the puff's texture.
const PUFF_SIZE: u32 = 32;

/// A soft round puff: opacity in red, a Gaussian of the distance from the centre that reaches 0
/// at the edge.
fn puff_image() -> Image {
    let texels = (0..PUFF_SIZE * PUFF_SIZE)
        .map(|i| {
            let centre = (PUFF_SIZE as f32 - 1.0) / 2.0;
            let (x, y) = (
                (i % PUFF_SIZE) as f32 - centre,
                (i / PUFF_SIZE) as f32 - centre,
            );
            let r2 = (x * x + y * y) / (centre * centre);
            let edge = (1.0 - r2).clamp(0.0, 1.0);
            ((-3.0 * r2).exp() * edge * 255.0).round() as u8
        })
        .collect();
    Image::new(
        Extent3d {
            width: PUFF_SIZE,
            height: PUFF_SIZE,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        texels,
        TextureFormat::R8Unorm,
        RenderAssetUsages::RENDER_WORLD,
    )
}

/// The spray's particle effect for `look`.
fn spray_effect(look: &SprayLook, names: &PropertyNames) -> EffectAsset {
    let w = ExprWriter::new();
    let total = w.add_property(TOTAL, Value::from(1u32));
    let spacing = w.add_property(SPACING, Value::from(1.0f32));
    let wind = w.add_property(WIND, Value::from(Vec3::ZERO));
    let gravity = w.add_property(GRAVITY, Value::from(0.0f32));
    let camera = w.add_property(CAMERA, Value::from(Vec3::ZERO));
    let light = w.add_property(LIGHT, Value::from(Vec4::ONE));
    let positions: Vec<_> = names
        .positions
        .iter()
        .map(|n| w.add_property(n.as_str(), Value::from(Vec3::ZERO)))
        .collect();
    let velocities: Vec<_> = names
        .velocities
        .iter()
        .map(|n| w.add_property(n.as_str(), Value::from(Vec3::ZERO)))
        .collect();
    let edges: Vec<_> = names
        .edges
        .iter()
        .map(|n| w.add_property(n.as_str(), Value::from(Vec4::splat(f32::MAX))))
        .collect();

    // The particle's index among the frame's: the counter runs through the total once. Slot k
    // holds the indices from its first, f_k, to the next slot's: its indicator is
    // step(f_k, i) − step(f_{k+1}, i), and the site's values are the sum of the slots' values
    // times their indicators (a sum, not a chain of selections: bevy_hanabi writes every use of
    // an expression out in full, so each term must name the index, not the previous term).
    let order = (w.attr(Attribute::PARTICLE_COUNTER) % w.prop(total)).cast(ScalarType::Float);
    let reached = |k: usize| -> Option<bevy_hanabi::WriterExpr> {
        (k < SPRAY_SITES).then(|| {
            let edge = w.prop(edges[k / 4]);
            let edge = match k % 4 {
                0 => edge.x(),
                1 => edge.y(),
                2 => edge.z(),
                _ => edge.w(),
            };
            order.clone().step(edge)
        })
    };
    let mut position = None;
    let mut velocity = None;
    for k in 0..SPRAY_SITES {
        let from = if k == 0 {
            w.lit(1.0)
        } else {
            reached(k).expect("k is a slot")
        };
        let inside = match reached(k + 1) {
            Some(next) => from - next,
            None => from,
        };
        let p = w.prop(positions[k]) * inside.clone();
        let v = w.prop(velocities[k]) * inside;
        position = Some(match position {
            Some(sum) => sum + p,
            None => p,
        });
        velocity = Some(match velocity {
            Some(sum) => sum + v,
            None => v,
        });
    }
    let (position, velocity) = (
        position.expect("at least one slot"),
        velocity.expect("at least one slot"),
    );
    let across = w.lit(Vec3::new(1.0, 0.0, 1.0));
    let jitter = (w.rand(VectorType::VEC3F) - w.lit(0.5)) * across.clone() * w.prop(spacing);
    let init_position = SetAttributeModifier::new(Attribute::POSITION, (position + jitter).expr());
    // The crest's height (the jitter is horizontal), read back after the position is set.
    let init_landing = SetAttributeModifier::new(
        Attribute::F32_0,
        (w.attr(Attribute::POSITION).y() - w.lit(0.05)).expr(),
    );
    let rise = w.lit(Vec3::Y * look.lift) * (w.lit(0.25) + w.rand(ScalarType::Float) * w.lit(0.75));
    let scatter = (w.rand(VectorType::VEC3F) - w.lit(0.5)) * across;
    let init_velocity =
        SetAttributeModifier::new(Attribute::VELOCITY, (velocity + rise + scatter).expr());
    let init_age = SetAttributeModifier::new(Attribute::AGE, w.lit(0.0).expr());
    // The puff's colour: the plan's light, its opacity fading in over the first FADE_HEIGHT
    // above the crest it left and out over the last above the water it lands on; set at
    // launch and again every frame (the light follows the sun).
    let color = || {
        let light = w.prop(light);
        let rgb = light.clone().x().vec3(light.clone().y(), light.clone().z());
        let above =
            (w.attr(Attribute::POSITION).y() - w.attr(Attribute::F32_0)) * w.lit(1.0 / FADE_HEIGHT);
        rgb.vec4_xyz_w(light.w() * above.saturate()).expr()
    };
    let init_color = SetAttributeModifier::new(Attribute::HDR_COLOR, color());
    let update_color = SetAttributeModifier::new(Attribute::HDR_COLOR, color());
    let init_lifetime = SetAttributeModifier::new(
        Attribute::LIFETIME,
        (w.lit(look.lifetime) * w.lit(0.6).uniform(w.lit(1.0))).expr(),
    );
    let init_size = SetAttributeModifier::new(
        Attribute::SIZE,
        (w.lit(look.size) * w.lit(0.5).uniform(w.lit(1.5))).expr(),
    );
    // Gravity, and the air's drag toward the wind.
    let accel = w.lit(Vec3::NEG_Y) * w.prop(gravity)
        + (w.prop(wind) - w.attr(Attribute::VELOCITY)) * w.lit(look.drag);
    let update_accel = AccelModifier::new(accel.expr());
    // Dies on falling back to the crest's height: inside a tall box whose top is there.
    let depth = 1.0e4;
    let here = w.attr(Attribute::POSITION);
    let below = here
        .clone()
        .x()
        .vec3(w.attr(Attribute::F32_0) - w.lit(depth), here.z());
    let update_land = KillAabbModifier {
        kill_inside: true,
        ..KillAabbModifier::new(below.expr(), w.lit(Vec3::new(1.0, depth, 1.0)).expr())
    };

    // Vanishes near the camera, where a sprite would fill the view.
    let clear = 0.5 * look.clearance;
    let update_clear = KillSphereModifier::new(w.prop(camera).expr(), w.lit(clear * clear).expr())
        .with_kill_inside(true);

    let mut fade = Gradient::new();
    // Multiplies the puff's colour: only its opacity changes over its life (out at the end of
    // a flight that lasts its whole lifetime).
    let white = |alpha: f32| Vec4::new(1.0, 1.0, 1.0, alpha);
    fade.add_key(0.0, white(look.opacity));
    fade.add_key(0.7, white(look.opacity));
    fade.add_key(1.0, white(0.0));

    let texture_slot = w.lit(0u32).expr();
    let mut module = w.finish();
    module.add_texture_slot("puff");
    EffectAsset::new(
        look.max_particles,
        SpawnerSettings::once(0.0.into()),
        module,
    )
    .with_name("ocean spray")
    .with_simulation_condition(SimulationCondition::Always)
    .with_alpha_mode(bevy_hanabi::AlphaMode::Blend)
    .init(init_position)
    .init(init_landing)
    .init(init_velocity)
    .init(init_age)
    .init(init_color)
    .init(init_lifetime)
    .init(init_size)
    .update(update_accel)
    .update(update_color)
    .update(update_land)
    .update(update_clear)
    .render(ParticleTextureModifier {
        texture_slot,
        sample_mapping: ImageSampleMapping::ModulateOpacityFromR,
    })
    .render(ColorOverLifetimeModifier {
        gradient: fade,
        blend: ColorBlendMode::Modulate,
        mask: ColorBlendMask::RGBA,
    })
    .render(OrientModifier::new(OrientMode::FaceCameraPosition))
}

/// Spawns the spray's effect, and rebuilds it when a setting it is made of changes.
pub fn sync_ocean_spray_effect(
    mut commands: Commands,
    spray: Res<OceanSpray>,
    mut assets: ResMut<Assets<EffectAsset>>,
    mut images: ResMut<Assets<Image>>,
    effects: Query<(Entity, &OceanSprayEffect)>,
    mut puff: Local<Option<Handle<Image>>>,
) {
    let look = SprayLook::of(&spray);
    let current = effects.iter().find(|(_, e)| e.look == look).is_some();
    if current && effects.iter().count() == 1 {
        return;
    }
    for (entity, _) in &effects {
        commands.entity(entity).despawn();
    }
    let handle = assets.add(spray_effect(&look, &NAMES));
    let puff = puff.get_or_insert_with(|| images.add(puff_image())).clone();
    commands.spawn((
        Name::new("ocean spray"),
        ParticleEffect::new(handle),
        EffectMaterial { images: vec![puff] },
        EffectProperties::default(),
        OceanSprayEffect { look },
        Transform::IDENTITY,
        Visibility::Visible,
    ));
}

/// Hands the frame's plan to the effect: its sites as properties, its total as the spawn count
/// (nothing while the effect is not ready; counted in [`OceanSprayStats::emitted`]).
pub fn emit_ocean_spray(
    plan: Res<OceanSprayPlan>,
    mut stats: ResMut<OceanSprayStats>,
    mut effects: Query<
        (
            &mut EffectSpawner,
            &mut EffectProperties,
            &CompiledParticleEffect,
        ),
        With<OceanSprayEffect>,
    >,
) {
    let names = &*NAMES;
    for (mut spawner, mut properties, compiled) in &mut effects {
        spawner.spawn_count = 0;
        if plan.total == 0 || !compiled.is_ready() {
            continue;
        }
        let mut first = [plan.total as f32; SPRAY_SITES];
        let mut start = 0;
        for (k, site) in plan.sites.iter().enumerate().take(SPRAY_SITES) {
            properties.set(&names.positions[k], Value::from(site.position));
            properties.set(&names.velocities[k], Value::from(site.velocity));
            first[k] = start as f32;
            start += site.count;
        }
        for (j, name) in names.edges.iter().enumerate() {
            let edge = Vec4::from_slice(&first[4 * j..4 * j + 4]);
            properties.set(name, Value::from(edge));
        }
        properties.set(TOTAL, Value::from(plan.total));
        properties.set(SPACING, Value::from(plan.spacing));
        properties.set(WIND, Value::from(plan.wind));
        properties.set(GRAVITY, Value::from(plan.gravity));
        properties.set(CAMERA, Value::from(plan.camera));
        properties.set(LIGHT, Value::from(plan.light));
        spawner.spawn_count = plan.total;
        stats.emitted += u64::from(plan.total);
    }
}
