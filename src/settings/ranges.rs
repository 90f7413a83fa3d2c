//! The table of ranges: every numeric setting's range, default, unit and slider scale, written
//! once.
//!
//! Takes nothing; produces one [`OceanRange`] per numeric field of [`super::OceanSettings`],
//! [`crate::material::OceanMaterial`], [`crate::surface::OceanSurface`],
//! [`crate::quality::OceanQualityController`], [`crate::query::OceanWaveQuerySettings`],
//! [`crate::buoyancy::OceanBuoyancy`], `OceanStepRepeat`, the panel's state and the debug texture, and one list per
//! owner ([`SETTINGS`], [`MATERIAL`], …), which the owner exposes as its `RANGES`; [`all`]
//! chains the lists. The defaults of those types, their `validate` methods, the panel's widgets
//! and the README's settings table (checked by a test) all read these constants: a range typed
//! a second time anywhere is a bug. Tests check that every `f32` field of the owners has its
//! range here and that every range here is in one owner's list.

/// How a slider shows a range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OceanScale {
    /// Equal steps of the value.
    Linear,
    /// Equal steps of its logarithm (quantities that span decades); a range starting at 0 is
    /// shown logarithmic from its smallest positive step.
    Logarithmic,
}

/// One numeric setting: its path, range, default, unit and slider scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OceanRange {
    /// Path of the field in its type, e.g. `wind_speed` or `foam.growth`.
    pub field: &'static str,
    /// Label of its widget.
    pub label: &'static str,
    /// Smallest valid value.
    pub min: f32,
    /// Largest valid value.
    pub max: f32,
    /// The default.
    pub default: f32,
    /// Unit, as written after a number (`m/s`, `°`, `1/s`); empty when dimensionless.
    pub unit: &'static str,
    /// How the panel's slider shows it.
    pub scale: OceanScale,
    /// The panel section of an `OceanSettings` field handled generically ([`SCALAR_SETTINGS`]);
    /// empty for everything else.
    pub section: &'static str,
    /// A value outside the range that is valid too, what it means (`0`: "from the fetch"), and
    /// the value a widget starts at when the user leaves it.
    pub special: Option<(f32, &'static str, f32)>,
}

impl OceanRange {
    const fn linear(
        field: &'static str,
        label: &'static str,
        (min, max): (f32, f32),
        default: f32,
        unit: &'static str,
    ) -> Self {
        Self {
            field,
            label,
            min,
            max,
            default,
            unit,
            scale: OceanScale::Linear,
            section: "",
            special: None,
        }
    }

    const fn log(
        field: &'static str,
        label: &'static str,
        (min, max): (f32, f32),
        default: f32,
        unit: &'static str,
    ) -> Self {
        Self {
            scale: OceanScale::Logarithmic,
            ..Self::linear(field, label, (min, max), default, unit)
        }
    }

    /// The same range in a section of the panel.
    const fn in_section(self, section: &'static str) -> Self {
        Self { section, ..self }
    }

    /// The same range with a special value outside it; leaving it starts at `manual`.
    const fn with_special(self, value: f32, meaning: &'static str, manual: f32) -> Self {
        Self {
            special: Some((value, meaning, manual)),
            ..self
        }
    }

    /// Whether `value` is the special value.
    pub fn is_special(&self, value: f32) -> bool {
        self.special.is_some_and(|(special, ..)| special == value)
    }

    /// Whether `value` lies in the range or is the special value (NaN does neither).
    pub fn contains(&self, value: f32) -> bool {
        (self.min..=self.max).contains(&value) || self.is_special(value)
    }

    /// `value` clamped into the range (the special value stays); NaN gives the default.
    pub fn clamp(&self, value: f32) -> f32 {
        if value.is_nan() {
            self.default
        } else if self.is_special(value) {
            value
        } else {
            value.clamp(self.min, self.max)
        }
    }

    /// The range as the README's settings table writes it, e.g. `0–60` or `10–10⁷`.
    pub fn readme_range(&self) -> String {
        format!("{}–{}", readme_number(self.min), readme_number(self.max))
    }

    /// The default as the README's settings table writes it.
    pub fn readme_default(&self) -> String {
        readme_number(self.default)
    }
}

/// A number as the README writes it: powers of ten from 10⁴ up as `10ⁿ`, other values as the
/// shortest decimal that reads back as the same `f32`, with a thin space between thousands.
pub fn readme_number(value: f32) -> String {
    const SUPERSCRIPTS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let magnitude = value.abs();
    if magnitude >= 1e4 {
        let exponent = magnitude.log10().round();
        if (10f32.powf(exponent) - magnitude).abs() <= magnitude * 1e-6 {
            let digits: String = (exponent as u32)
                .to_string()
                .chars()
                .map(|d| SUPERSCRIPTS[d.to_digit(10).unwrap_or(0) as usize])
                .collect();
            let sign = if value < 0.0 { "−" } else { "" };
            return format!("{sign}10{digits}");
        }
    }
    let text = format!("{value}");
    let (sign, digits) = match text.strip_prefix('-') {
        Some(rest) => ("−", rest),
        None => ("", text.as_str()),
    };
    let (whole, fraction) = digits.split_once('.').unwrap_or((digits, ""));
    let mut grouped = String::new();
    for (i, c) in whole.chars().enumerate() {
        if i > 0 && (whole.len() - i).is_multiple_of(3) && whole.len() > 4 {
            grouped.push(' ');
        }
        grouped.push(c);
    }
    if fraction.is_empty() {
        format!("{sign}{grouped}")
    } else {
        format!("{sign}{grouped}.{fraction}")
    }
}

// OceanSettings.

/// Panel section of the wind and wave settings.
pub const WAVES: &str = "Wind and waves";
/// Panel section of the simulation settings.
pub const SIMULATION: &str = "Simulation";
/// Panel section of the foam settings.
pub const FOAM: &str = "Foam";

/// `gravity`.
pub const GRAVITY: OceanRange =
    OceanRange::linear("gravity", "gravity g", (0.1, 100.0), 9.81, "m/s²").in_section(WAVES);
/// `depth` when `Finite` (its default is the depth a switch to finite water starts from).
pub const DEPTH: OceanRange = OceanRange::log("depth", "depth", (0.1, 10_000.0), 100.0, "m");
/// `wind_speed`.
pub const WIND_SPEED: OceanRange =
    OceanRange::linear("wind_speed", "wind speed U₁₀", (0.0, 60.0), 10.0, "m/s").in_section(WAVES);
/// `wind_direction` (wrapped into the range, not clamped).
pub const WIND_DIRECTION: OceanRange = OceanRange::linear(
    "wind_direction",
    "wind direction",
    (-180.0, 180.0),
    0.0,
    "°",
);
/// `current_speed`.
pub const CURRENT_SPEED: OceanRange =
    OceanRange::linear("current_speed", "current", (0.0, 5.0), 0.0, "m/s").in_section(WAVES);
/// `current_direction` (wrapped into the range, not clamped).
pub const CURRENT_DIRECTION: OceanRange = OceanRange::linear(
    "current_direction",
    "current direction",
    (-180.0, 180.0),
    0.0,
    "°",
);
/// `fetch`.
pub const FETCH: OceanRange =
    OceanRange::log("fetch", "fetch", (10.0, 1.0e7), 100_000.0, "m").in_section(WAVES);
/// `peak_enhancement`.
pub const PEAK_ENHANCEMENT: OceanRange = OceanRange::linear(
    "peak_enhancement",
    "peak enhancement γ",
    (1.0, 10.0),
    0.0,
    "",
)
.with_special(0.0, "from the fetch (Donelan et al. 1985)", 3.3)
.in_section(WAVES);
/// `swell`.
pub const SWELL: OceanRange =
    OceanRange::linear("swell", "swell ξ", (0.0, 1.0), 0.0, "").in_section(WAVES);
/// `spread_blend`.
pub const SPREAD_BLEND: OceanRange =
    OceanRange::linear("spread_blend", "spread blend", (0.0, 1.0), 1.0, "").in_section(WAVES);
/// `short_wave_fade`.
pub const SHORT_WAVE_FADE: OceanRange = OceanRange::linear(
    "short_wave_fade",
    "short-wave fade l",
    (0.0, 10.0),
    0.0,
    "m",
)
.in_section(WAVES);
/// `choppiness`.
pub const CHOPPINESS: OceanRange =
    OceanRange::linear("choppiness", "choppiness λ", (0.0, 3.0), 1.0, "").in_section(WAVES);
/// `time_scale`.
pub const TIME_SCALE: OceanRange =
    OceanRange::linear("time_scale", "time scale", (-10.0, 10.0), 1.0, "×").in_section(SIMULATION);
/// `loop_period`.
pub const LOOP_PERIOD: OceanRange =
    OceanRange::log("loop_period", "loop period T", (60.0, 1.0e6), 1000.0, "s")
        .in_section(SIMULATION);
/// `samples_per_wavelength`.
pub const SAMPLES_PER_WAVELENGTH: OceanRange = OceanRange::linear(
    "samples_per_wavelength",
    "per shortest wave",
    (2.0, 16.0),
    4.0,
    "texels",
)
.in_section(SIMULATION);
/// `cascades[i].tile_length` (the default is that of `OceanCascade::default`).
pub const TILE_LENGTH: OceanRange =
    OceanRange::log("tile_length", "tile", (1.0, 100_000.0), 250.0, "m");
/// `foam.whitecaps`.
pub const FOAM_WHITECAPS: OceanRange =
    OceanRange::linear("foam.whitecaps", "whitecaps × Monahan", (0.0, 4.0), 1.0, "")
        .in_section(FOAM);
/// `foam.threshold` (with `foam.fixed_threshold`).
pub const FOAM_THRESHOLD: OceanRange = OceanRange::linear(
    "foam.threshold",
    "Jacobian threshold",
    (-1.0, 2.0),
    0.78,
    "",
)
.in_section(FOAM);
/// `foam.growth`.
pub const FOAM_GROWTH: OceanRange =
    OceanRange::log("foam.growth", "growth", (0.0, 100.0), 1.6, "1/(s σ_J)").in_section(FOAM);
/// `foam.decay`.
pub const FOAM_DECAY: OceanRange =
    OceanRange::log("foam.decay", "decay ζ", (0.0, 100.0), 0.1, "1/s").in_section(FOAM);

/// The `f32` fields of `OceanSettings` that validation and the panel handle from this table
/// alone, by their reflected path (`foam.growth`): a new one needs its field, its entry here and
/// its default, nothing else. `depth` (an enum), `wind_direction` and `current_direction`
/// (wrapped, not clamped) and the cascades' tiles are handled by hand.
pub const SCALAR_SETTINGS: [OceanRange; 16] = [
    WIND_SPEED,
    CURRENT_SPEED,
    FETCH,
    PEAK_ENHANCEMENT,
    SWELL,
    SPREAD_BLEND,
    SHORT_WAVE_FADE,
    CHOPPINESS,
    GRAVITY,
    TIME_SCALE,
    LOOP_PERIOD,
    SAMPLES_PER_WAVELENGTH,
    FOAM_WHITECAPS,
    FOAM_THRESHOLD,
    FOAM_GROWTH,
    FOAM_DECAY,
];

/// Every range of `OceanSettings`, in the order of the README's table.
pub const SETTINGS: [OceanRange; 20] = [
    GRAVITY,
    DEPTH,
    WIND_SPEED,
    WIND_DIRECTION,
    CURRENT_SPEED,
    CURRENT_DIRECTION,
    FETCH,
    PEAK_ENHANCEMENT,
    SWELL,
    SPREAD_BLEND,
    SHORT_WAVE_FADE,
    CHOPPINESS,
    TIME_SCALE,
    LOOP_PERIOD,
    SAMPLES_PER_WAVELENGTH,
    TILE_LENGTH,
    FOAM_WHITECAPS,
    FOAM_THRESHOLD,
    FOAM_GROWTH,
    FOAM_DECAY,
];

// OceanMaterial.

/// `water_ior`.
pub const WATER_IOR: OceanRange =
    OceanRange::linear("water_ior", "water IOR", (1.0, 3.0), 1.333, "");
/// `air_ior`.
pub const AIR_IOR: OceanRange = OceanRange::linear("air_ior", "air IOR", (1.0, 3.0), 1.0, "");
/// `roughness`; its minimum is the BRDF's [`crate::material::brdf::MIN_ROUGHNESS`] (a mirror-flat
/// GGX would be a delta function).
pub const ROUGHNESS: OceanRange =
    OceanRange::linear("roughness", "roughness", (0.03, 1.0), 0.04, "");
/// `roughness_filter`.
pub const ROUGHNESS_FILTER: OceanRange =
    OceanRange::linear("roughness_filter", "roughness filter", (0.0, 4.0), 1.0, "×");
/// `shininess`.
pub const SHININESS: OceanRange =
    OceanRange::log("shininess", "shininess", (1.0, 100_000.0), 1000.0, "");
/// `crest_scatter`.
pub const CREST_SCATTER: OceanRange =
    OceanRange::linear("crest_scatter", "k₁ crest", (0.0, 100.0), 0.6, "1/m");
/// `view_scatter`.
pub const VIEW_SCATTER: OceanRange =
    OceanRange::linear("view_scatter", "k₂ view", (0.0, 100.0), 0.05, "");
/// `lambert_scatter`.
pub const LAMBERT_SCATTER: OceanRange =
    OceanRange::linear("lambert_scatter", "k₃ Lambert", (0.0, 100.0), 0.02, "");
/// `bubble_scatter`.
pub const BUBBLE_SCATTER: OceanRange =
    OceanRange::linear("bubble_scatter", "k₄ bubbles", (0.0, 100.0), 0.4, "");
/// `bubble_density`.
pub const BUBBLE_DENSITY: OceanRange =
    OceanRange::linear("bubble_density", "bubble density", (0.0, 1.0), 0.1, "");
/// `ambient_scatter`.
pub const AMBIENT_SCATTER: OceanRange =
    OceanRange::linear("ambient_scatter", "sky ambient", (0.0, 10.0), 0.3, "");
/// `foam_roughness`.
pub const FOAM_ROUGHNESS: OceanRange =
    OceanRange::linear("foam_roughness", "foam roughness", (0.03, 1.0), 0.7, "");
/// `foam_strength`.
pub const FOAM_STRENGTH: OceanRange =
    OceanRange::linear("foam_strength", "foam strength", (0.0, 10.0), 1.0, "×");
/// `environment_intensity`.
pub const ENVIRONMENT_INTENSITY: OceanRange = OceanRange::linear(
    "environment_intensity",
    "environment",
    (0.0, 100.0),
    1.0,
    "×",
);
/// `planet_radius` when not 0 (0 draws a flat sea).
pub const PLANET_RADIUS: OceanRange = OceanRange::log(
    "planet_radius",
    "curved planet",
    (1.0e6, 1.0e8),
    6_360_000.0,
    "m",
)
.with_special(0.0, "a flat sea", 6_360_000.0);
/// `displacement_lod_bias`.
pub const DISPLACEMENT_LOD_BIAS: OceanRange = OceanRange::linear(
    "displacement_lod_bias",
    "displacement mip bias",
    (-4.0, 4.0),
    0.0,
    "",
);
/// Colour channels of the scatter, bubble and foam colours (linear RGB).
pub const ALBEDO_CHANNEL: OceanRange =
    OceanRange::linear("colour channel", "colour channel", (0.0, 1.0), 0.0, "");
/// Colour channels of the fallback sky radiance.
pub const RADIANCE_CHANNEL: OceanRange = OceanRange::linear(
    "radiance channel",
    "radiance channel",
    (0.0, 1.0e9),
    0.0,
    "",
);

/// Every range of `OceanMaterial` ([`crate::material::OceanMaterial::RANGES`]): one per `f32`
/// field, by its reflected path, then the colour channels'.
pub const MATERIAL: [OceanRange; 18] = [
    WATER_IOR,
    AIR_IOR,
    ROUGHNESS,
    ROUGHNESS_FILTER,
    SHININESS,
    CREST_SCATTER,
    VIEW_SCATTER,
    LAMBERT_SCATTER,
    BUBBLE_SCATTER,
    BUBBLE_DENSITY,
    AMBIENT_SCATTER,
    FOAM_ROUGHNESS,
    FOAM_STRENGTH,
    ENVIRONMENT_INTENSITY,
    PLANET_RADIUS,
    DISPLACEMENT_LOD_BIAS,
    ALBEDO_CHANNEL,
    RADIANCE_CHANNEL,
];

// OceanSurface.

/// `base_spacing`.
pub const BASE_SPACING: OceanRange =
    OceanRange::log("base_spacing", "finest cell", (0.01, 100.0), 0.25, "m");
/// `ring_cells` (an even number).
pub const RING_CELLS: OceanRange =
    OceanRange::linear("ring_cells", "ring half-size", (4.0, 128.0), 32.0, "cells");
/// `levels`.
pub const RING_LEVELS: OceanRange = OceanRange::linear("levels", "rings", (1.0, 24.0), 18.0, "");

/// Every range of `OceanSurface` ([`crate::surface::OceanSurface::RANGES`]).
pub const SURFACE: [OceanRange; 3] = [BASE_SPACING, RING_CELLS, RING_LEVELS];

// OceanQualityController.

/// `budget_ms`.
pub const BUDGET_MS: OceanRange = OceanRange::log("budget_ms", "budget", (0.01, 100.0), 0.5, "ms");
/// `patience`.
pub const PATIENCE: OceanRange = OceanRange::linear("patience", "patience", (0.1, 60.0), 1.0, "s");
/// `headroom`.
pub const HEADROOM: OceanRange = OceanRange::linear("headroom", "headroom", (0.1, 0.95), 0.6, "");
/// `settle`.
pub const SETTLE: OceanRange = OceanRange::linear("settle", "settle", (0.0, 60.0), 2.0, "s");

/// Every range of `OceanQualityController`
/// ([`crate::quality::OceanQualityController::RANGES`]).
pub const QUALITY: [OceanRange; 4] = [BUDGET_MS, PATIENCE, HEADROOM, SETTLE];

// OceanWaveQuerySettings.

/// `cpu_share` of the wave queries' background thread.
pub const QUERY_CPU_SHARE: OceanRange =
    OceanRange::log("cpu_share", "CPU share", (0.01, 1.0), 0.045, "");

/// `max_resolution` of the wave queries: texels per side of each cascade's query fields, at
/// most (rounded up to a power of two); 0 evaluates every cascade at its own size.
pub const QUERY_MAX_RESOLUTION: OceanRange =
    OceanRange::log("max_resolution", "query texels", (16.0, 1024.0), 128.0, "").with_special(
        0.0,
        "every cascade at its own size",
        128.0,
    );

/// Every range of `OceanWaveQuerySettings` ([`crate::query::OceanWaveQuerySettings::RANGES`]).
pub const QUERY: [OceanRange; 2] = [QUERY_MAX_RESOLUTION, QUERY_CPU_SHARE];

// OceanBuoyancy.

/// `water_density` of [`crate::buoyancy::OceanBuoyancy`]: sea water 1025 (fresh water 1000).
pub const BUOYANCY_WATER_DENSITY: OceanRange = OceanRange::linear(
    "water_density",
    "water density",
    (500.0, 1500.0),
    1025.0,
    "kg/m³",
);

/// `vertical_drag`: the water's linear drag on a submerged point's vertical motion relative to
/// the water, per second.
pub const BUOYANCY_VERTICAL_DRAG: OceanRange =
    OceanRange::linear("vertical_drag", "vertical drag", (0.0, 20.0), 2.0, "1/s");

/// `horizontal_drag`: the same for horizontal motion.
pub const BUOYANCY_HORIZONTAL_DRAG: OceanRange = OceanRange::linear(
    "horizontal_drag",
    "horizontal drag",
    (0.0, 20.0),
    0.5,
    "1/s",
);

/// `angular_drag`: the water's damping of rotation at full submersion, per second.
pub const BUOYANCY_ANGULAR_DRAG: OceanRange =
    OceanRange::linear("angular_drag", "angular drag", (0.0, 20.0), 1.0, "1/s");

/// `resolution`: cells along the longest side of a collider's bounds when sample points are
/// made from it.
pub const BUOYANCY_RESOLUTION: OceanRange =
    OceanRange::linear("resolution", "cells along", (1.0, 8.0), 3.0, "");

/// Every range of `OceanBuoyancy` ([`crate::buoyancy::OceanBuoyancy::RANGES`]).
pub const BUOYANCY: [OceanRange; 5] = [
    BUOYANCY_WATER_DENSITY,
    BUOYANCY_VERTICAL_DRAG,
    BUOYANCY_HORIZONTAL_DRAG,
    BUOYANCY_ANGULAR_DRAG,
    BUOYANCY_RESOLUTION,
];

// OceanSpray.

/// `min_wind`: the wind below which no spray is thrown.
pub const SPRAY_MIN_WIND: OceanRange =
    OceanRange::linear("min_wind", "from wind", (0.0, 60.0), 7.0, "m/s");
/// `wind_ramp`: the wind above `min_wind` at which the spray reaches its full density.
pub const SPRAY_WIND_RAMP: OceanRange =
    OceanRange::linear("wind_ramp", "full above", (0.1, 30.0), 4.0, "m/s");
/// `density`: particles per square metre of new whitecap.
pub const SPRAY_DENSITY: OceanRange =
    OceanRange::log("density", "density", (0.01, 100.0), 3.0, "1/m²");
/// `radius`: the disc around the camera where spray is made.
pub const SPRAY_RADIUS: OceanRange =
    OceanRange::log("radius", "radius", (10.0, 2000.0), 150.0, "m");
/// `clearance`: the distance around the camera where no spray is launched.
pub const SPRAY_CLEARANCE: OceanRange =
    OceanRange::linear("clearance", "clearance", (0.0, 100.0), 6.0, "m");
/// `samples`: surface points sampled per frame.
pub const SPRAY_SAMPLES: OceanRange =
    OceanRange::log("samples", "samples", (16.0, 4096.0), 256.0, "");
/// `max_particles`: the most particles alive.
pub const SPRAY_MAX_PARTICLES: OceanRange = OceanRange::log(
    "max_particles",
    "most particles",
    (1024.0, 262_144.0),
    65_536.0,
    "",
);
/// `lift`: the largest upward launch speed.
pub const SPRAY_LIFT: OceanRange = OceanRange::linear("lift", "lift", (0.0, 20.0), 4.0, "m/s");
/// `wind_share`: the share of the wind's speed a particle is launched with.
pub const SPRAY_WIND_SHARE: OceanRange =
    OceanRange::linear("wind_share", "wind share", (0.0, 1.0), 0.3, "");
/// `drag`: the air's drag toward the wind's velocity.
pub const SPRAY_DRAG: OceanRange = OceanRange::linear("drag", "drag", (0.0, 20.0), 1.5, "1/s");
/// `lifetime`: the longest flight.
pub const SPRAY_LIFETIME: OceanRange =
    OceanRange::linear("lifetime", "lifetime", (0.1, 10.0), 2.5, "s");
/// `size`: a particle's sprite diameter.
pub const SPRAY_SIZE: OceanRange = OceanRange::log("size", "size", (0.01, 2.0), 0.3, "m");
/// `opacity`: a particle's opacity at the height of its flight.
pub const SPRAY_OPACITY: OceanRange = OceanRange::linear("opacity", "opacity", (0.0, 1.0), 0.7, "");

/// Every range of `OceanSpray` ([`crate::spray::OceanSpray::RANGES`]).
pub const SPRAY: [OceanRange; 13] = [
    SPRAY_MIN_WIND,
    SPRAY_WIND_RAMP,
    SPRAY_DENSITY,
    SPRAY_RADIUS,
    SPRAY_CLEARANCE,
    SPRAY_SAMPLES,
    SPRAY_MAX_PARTICLES,
    SPRAY_LIFT,
    SPRAY_WIND_SHARE,
    SPRAY_DRAG,
    SPRAY_LIFETIME,
    SPRAY_SIZE,
    SPRAY_OPACITY,
];

// OceanStepRepeat.

/// Identical steps one submission records (benchmarks; a game records one).
pub const STEP_REPEAT: OceanRange =
    OceanRange::linear("repeat", "steps per submission", (1.0, 1000.0), 1.0, "");

/// Every range of `OceanStepRepeat`.
pub const STEP: [OceanRange; 1] = [STEP_REPEAT];

// OceanEguiState.

/// `sky_brightness` of the panel: the luminance of a loaded sky image's value 1.
pub const SKY_BRIGHTNESS: OceanRange = OceanRange::log(
    "sky_brightness",
    "brightness",
    (1.0, 1.0e6),
    1000.0,
    "cd/m²",
);

/// Every range of the panel's state (`OceanEguiState::RANGES`, feature `egui`).
pub const PANEL: [OceanRange; 1] = [SKY_BRIGHTNESS];

// OceanDebugTexture.

/// `scale` of the debug texture's colour map.
pub const DEBUG_SCALE: OceanRange = OceanRange::log("scale", "scale", (1.0e-6, 1.0e6), 1.0, "");
/// `offset` of the debug texture's colour map.
pub const DEBUG_OFFSET: OceanRange =
    OceanRange::linear("offset", "offset", (-1.0e6, 1.0e6), 0.0, "");

/// Every range of the debug texture
/// ([`crate::debug_texture::OceanDebugTexture::RANGES`]).
pub const DEBUG_TEXTURE: [OceanRange; 2] = [DEBUG_SCALE, DEBUG_OFFSET];

/// Every range of the table, owner by owner: [`SETTINGS`], [`MATERIAL`], [`SURFACE`],
/// [`QUALITY`], [`QUERY`], [`BUOYANCY`], [`SPRAY`], [`STEP`], [`PANEL`], [`DEBUG_TEXTURE`].
pub fn all() -> impl Iterator<Item = &'static OceanRange> {
    let lists: [&'static [OceanRange]; 10] = [
        &SETTINGS,
        &MATERIAL,
        &SURFACE,
        &QUALITY,
        &QUERY,
        &BUOYANCY,
        &SPRAY,
        &STEP,
        &PANEL,
        &DEBUG_TEXTURE,
    ];
    lists.into_iter().flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_in_the_readme() {
        assert_eq!(readme_number(0.0), "0");
        assert_eq!(readme_number(9.81), "9.81");
        assert_eq!(readme_number(-180.0), "−180");
        assert_eq!(readme_number(1000.0), "1000");
        assert_eq!(readme_number(10_000.0), "10⁴");
        assert_eq!(readme_number(100_000.0), "10⁵");
        assert_eq!(readme_number(1.0e7), "10⁷");
        assert_eq!(readme_number(6_360_000.0), "6 360 000");
        assert_eq!(readme_number(0.01), "0.01");
        assert_eq!(WIND_SPEED.readme_range(), "0–60");
        assert_eq!(FETCH.readme_range(), "10–10⁷");
    }

    #[test]
    fn every_default_lies_in_its_range() {
        for range in all() {
            assert!(range.min < range.max, "{range:?}");
            assert!(range.contains(range.default), "{range:?}");
            assert_eq!(range.clamp(f32::NAN), range.default);
        }
    }

    /// A range added to the table but to no owner's list fails here, and so does an owner whose
    /// `RANGES` is not its list of the table.
    #[test]
    fn the_owners_lists_hold_every_range_of_the_table_once() {
        let declared = include_str!("ranges.rs")
            .lines()
            .take_while(|line| line.trim() != "#[cfg(test)]")
            .filter(|line| {
                line.strip_prefix("pub const ")
                    .and_then(|rest| rest.split_once(':'))
                    .is_some_and(|(_, ty)| ty.trim_start().starts_with("OceanRange"))
            })
            .count();
        let listed: Vec<&OceanRange> = all().collect();
        assert_eq!(listed.len(), declared, "every range in exactly one list");
        for (i, range) in listed.iter().enumerate() {
            assert!(!listed[..i].contains(range), "{range:?} is listed twice");
        }
        #[cfg(feature = "egui")]
        let panel: &[OceanRange] = crate::gui::OceanEguiState::RANGES;
        // Without the feature there is no panel: its list is the table's alone.
        #[cfg(not(feature = "egui"))]
        let panel: &[OceanRange] = &PANEL;
        let owners: [(&str, &[OceanRange], &[OceanRange]); 10] = [
            (
                "OceanSettings",
                crate::settings::OceanSettings::RANGES,
                &SETTINGS,
            ),
            (
                "OceanMaterial",
                crate::material::OceanMaterial::RANGES,
                &MATERIAL,
            ),
            (
                "OceanSurface",
                crate::surface::OceanSurface::RANGES,
                &SURFACE,
            ),
            (
                "OceanQualityController",
                crate::quality::OceanQualityController::RANGES,
                &QUALITY,
            ),
            (
                "OceanWaveQuerySettings",
                crate::query::OceanWaveQuerySettings::RANGES,
                &QUERY,
            ),
            (
                "OceanBuoyancy",
                crate::buoyancy::OceanBuoyancy::RANGES,
                &BUOYANCY,
            ),
            ("OceanSpray", crate::spray::OceanSpray::RANGES, &SPRAY),
            (
                "OceanDebugTexture",
                crate::debug_texture::OceanDebugTexture::RANGES,
                &DEBUG_TEXTURE,
            ),
            (
                "OceanStepRepeat",
                crate::sim::OceanStepRepeat::RANGES,
                &STEP,
            ),
            ("OceanEguiState", panel, &PANEL),
        ];
        for (owner, ranges, table) in owners {
            assert_eq!(ranges, table, "{owner}::RANGES");
        }
    }
}

#[cfg(test)]
pub(crate) mod checks;

#[cfg(test)]
mod documentation;
