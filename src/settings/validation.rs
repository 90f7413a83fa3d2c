//! Validation shared by every settings type: [`OceanWarning`], the one result of every
//! `validate()` ([`super::OceanSettings`], [`crate::material::OceanMaterial`],
//! [`crate::surface::OceanSurface`], [`crate::quality::OceanQualityController`],
//! [`crate::query::OceanWaveQuerySettings`], the debug texture), and the `Checker` that clamps a
//! value into its range of the table ([`super::ranges`]) and writes the warning.
//!
//! Takes a value and its [`OceanRange`]; produces the value clamped into the range (NaN becomes
//! the default) and one warning naming the type and the field. Nothing a user can type panics.

use super::OceanRange;

/// A setting that was out of range and was clamped (or reset), naming its type and field.
#[derive(Clone, Debug, PartialEq)]
pub struct OceanWarning {
    /// The settings type, e.g. `OceanSettings` or `OceanMaterial`.
    pub owner: &'static str,
    /// Path of the field in its type, e.g. `wind_speed` or `cascades[2].tile_length`.
    pub field: String,
    /// What was wrong and what was done.
    pub message: String,
}

impl std::fmt::Display for OceanWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}: {}", self.owner, self.field, self.message)
    }
}

/// Collects one warning per clamped field of one settings type.
pub(crate) struct Checker {
    owner: &'static str,
    warnings: Vec<OceanWarning>,
}

impl Checker {
    /// A checker of the type named `owner` (e.g. `OceanMaterial`).
    pub(crate) fn new(owner: &'static str) -> Self {
        Self {
            owner,
            warnings: Vec::new(),
        }
    }

    /// Records a warning about `field`.
    pub(crate) fn warn(&mut self, field: impl Into<String>, message: String) {
        self.warnings.push(OceanWarning {
            owner: self.owner,
            field: field.into(),
            message,
        });
    }

    /// Clamps `value` into `range` (NaN: its default), warning under the range's field name
    /// when it changes.
    pub(crate) fn clamp(&mut self, range: &OceanRange, value: &mut f32) {
        self.clamp_named(range.field, range, value);
    }

    /// [`Self::clamp`] under another field name (e.g. `cascades[2].tile_length`).
    pub(crate) fn clamp_named(&mut self, field: &str, range: &OceanRange, value: &mut f32) {
        if value.is_nan() {
            self.warn(
                field,
                format!("NaN is not a value; using the default {}", range.default),
            );
            *value = range.default;
        } else if !range.contains(*value) {
            let clamped = range.clamp(*value);
            self.warn(
                field,
                format!(
                    "{value} is outside [{}, {}]; clamped to {clamped}",
                    range.min, range.max
                ),
            );
            *value = clamped;
        }
    }

    /// The warnings, in the order they were found.
    pub(crate) fn finish(self) -> Vec<OceanWarning> {
        self.warnings
    }
}
