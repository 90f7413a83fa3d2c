//! Checks every owner of ranges runs in its own tests: every `f32` field has its range in the
//! owner's list of the table, and every range of the list is validated.
//!
//! Takes a reflected value of the owner's type and its list; produces a test failure naming the
//! field that breaks the rule.

use bevy::reflect::{GetPath, PartialReflect, Reflect, ReflectRef};

use super::OceanRange;
use crate::settings::OceanWarning;

/// The path of every `f32` in `value`: through structs (`foam.growth`), tuple structs and
/// enum variants (`depth.0`), and the first element of lists and arrays (`cascades[]`).
pub(crate) fn f32_paths(value: &dyn PartialReflect) -> Vec<String> {
    fn visit(value: &dyn PartialReflect, path: String, out: &mut Vec<String>) {
        if value.try_downcast_ref::<f32>().is_some() {
            out.push(path);
            return;
        }
        let join = |name: &str| {
            if path.is_empty() {
                name.to_string()
            } else {
                format!("{path}.{name}")
            }
        };
        match value.reflect_ref() {
            ReflectRef::Struct(s) => {
                for i in 0..s.field_len() {
                    if let (Some(name), Some(field)) = (s.name_at(i), s.field_at(i)) {
                        visit(field, join(name), out);
                    }
                }
            }
            ReflectRef::TupleStruct(s) => {
                for i in 0..s.field_len() {
                    if let Some(field) = s.field(i) {
                        visit(field, join(&i.to_string()), out);
                    }
                }
            }
            ReflectRef::Enum(e) => {
                for i in 0..e.field_len() {
                    let name = e.name_at(i).map_or_else(|| i.to_string(), str::to_string);
                    if let Some(field) = e.field_at(i) {
                        visit(field, join(&name), out);
                    }
                }
            }
            ReflectRef::List(list) => {
                if let Some(first) = list.get(0) {
                    visit(first, format!("{path}[]"), out);
                }
            }
            ReflectRef::Array(array) => {
                if let Some(first) = array.get(0) {
                    visit(first, format!("{path}[]"), out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    visit(value, String::new(), &mut out);
    out
}

/// Fails for an `f32` of `value` (of the type `owner`) that has no range in `ranges`:
/// found under its own path, under another in `aliases` (path, range), or left unranged
/// on purpose in `unranged` (a path or the path of a struct holding it, and why).
pub(crate) fn assert_every_f32_is_ranged(
    owner: &str,
    value: &dyn PartialReflect,
    ranges: &[OceanRange],
    aliases: &[(&str, &OceanRange)],
    unranged: &[(&str, &str)],
) {
    let paths = f32_paths(value);
    assert!(!paths.is_empty(), "{owner} has no f32 field");
    for path in &paths {
        let path = path.as_str();
        let exempt = unranged.iter().any(|&(prefix, _)| {
            path == prefix
                || path
                    .strip_prefix(prefix)
                    .is_some_and(|rest| rest.starts_with(['.', '[']))
        });
        let range = ranges.iter().find(|r| r.field == path).or_else(|| {
            aliases
                .iter()
                .find(|&&(alias, _)| alias == path)
                .map(|&(_, range)| range)
        });
        assert!(
            exempt || range.is_some(),
            "{owner}.{path} is an f32 without a range in its list of the table"
        );
    }
    for &(prefix, why) in unranged {
        assert!(
            paths.iter().any(|p| p.starts_with(prefix)),
            "{owner}.{prefix} is named unranged ({why}) but holds no f32"
        );
    }
}

/// For every range of `ranges` but those in `skip`: it names an `f32` or `u32` field of
/// `T`'s default whose value is the range's default, and `validate` clamps a value above
/// the range with one warning of `owner` naming the field.
pub(crate) fn assert_every_range_is_validated<T: Reflect + Default>(
    owner: &str,
    ranges: &[OceanRange],
    skip: &[OceanRange],
    validate: impl Fn(&mut T) -> Vec<OceanWarning>,
) {
    for range in ranges.iter().filter(|r| !skip.contains(r)) {
        let mut value = T::default();
        let field = range.field;
        if let Ok(v) = value.path_mut::<f32>(field) {
            assert_eq!(*v, range.default, "{owner}.{field} default");
            // Well above the range, whatever its magnitude (f32 has 24 bits).
            *v = range.max + range.max.abs().max(1.0);
        } else if let Ok(v) = value.path_mut::<u32>(field) {
            assert_eq!(*v as f32, range.default, "{owner}.{field} default");
            *v = range.max as u32 + 1;
        } else {
            panic!("{owner} has no f32 or u32 field {field}");
        }
        let warnings = validate(&mut value);
        assert_eq!(warnings.len(), 1, "{owner}.{field}: {warnings:?}");
        assert_eq!(
            (warnings[0].owner, warnings[0].field.as_str()),
            (owner, field)
        );
        assert!(
            warnings[0]
                .to_string()
                .starts_with(&format!("{owner}.{field}: ")),
            "{}",
            warnings[0]
        );
    }
}
