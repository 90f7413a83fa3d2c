//! The README's settings table and the doc comments of every field say what the table of
//! ranges says.
//!
//! Takes the README and the sources of the owners of ranges; produces a test failure naming the
//! row or field whose range, unit or default differs from the table. The owners' lists are the
//! table's ([`SETTINGS`], [`MATERIAL`], …: the owners' `RANGES`, checked in `super::tests`).

use super::*;
use crate::settings::OceanSettings;

/// A number as the README or a doc comment writes it: `−180`, `10 000`, `10⁷`, `0.01`.
fn parse_number(text: &str) -> Option<f32> {
    const SUPERSCRIPTS: &str = "⁰¹²³⁴⁵⁶⁷⁸⁹";
    let text: String = text
        .trim()
        .trim_end_matches(['.', ',', ')'])
        .replace(['\u{2009}', ' ', '_'], "")
        .replace('−', "-");
    if let Some(power) = text.strip_prefix("10").filter(|p| !p.is_empty())
        && power.chars().all(|c| SUPERSCRIPTS.contains(c))
    {
        let exponent: String = power
            .chars()
            .map(|c| {
                let digit = SUPERSCRIPTS.chars().position(|s| s == c).unwrap_or(0);
                char::from(b'0' + digit as u8)
            })
            .collect();
        return Some(10f32.powi(exponent.parse().ok()?));
    }
    text.parse().ok()
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-6)
}

/// The README key of a range's row.
fn readme_key(range: &OceanRange) -> &'static str {
    if *range == TILE_LENGTH {
        "cascades[i].tile_length"
    } else {
        range.field
    }
}

#[test]
fn the_readme_settings_table_follows_the_ranges() {
    // The README's table is that of `OceanSettings`.
    let readme = include_str!("../../../README.md");
    for range in OceanSettings::RANGES {
        let key = format!("| `{}` |", readme_key(range));
        let row = readme
            .lines()
            .find(|line| line.starts_with(&key))
            .unwrap_or_else(|| panic!("README has no settings row {key}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let (unit, values, default) = (cells[2], cells[3], cells[4]);
        let expected_unit = if range.unit.is_empty() {
            "–"
        } else {
            range.unit
        };
        assert_eq!(unit, expected_unit, "{key} unit");
        assert!(
            values.contains(&range.readme_range()),
            "{key}: range {values:?}, the table says {}",
            range.readme_range()
        );
        if *range == DEPTH {
            assert_eq!(default, "`Deep`");
        } else {
            assert_eq!(default, range.readme_default(), "{key} default");
        }
    }
}

/// The doc comment of `pub <field>:` in `source`.
fn field_doc(source: &str, field: &str) -> String {
    let lines: Vec<&str> = source.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.trim_start().starts_with(&format!("pub {field}:")))
        .unwrap_or_else(|| panic!("no field {field}"));
    let mut doc = Vec::new();
    for line in lines[..at].iter().rev() {
        match line.trim_start().strip_prefix("///") {
            Some(text) => doc.push(text.trim()),
            None => break,
        }
    }
    doc.reverse();
    doc.join(" ")
}

/// Checks "in [min, max]" and "Default d" in a field's doc comment.
fn check_doc(source: &str, field: &str, range: &OceanRange, check_default: bool) {
    let doc = field_doc(source, field);
    let bracket = doc
        .find("in [")
        .map(|i| &doc[i + 4..])
        .and_then(|rest| rest.split_once(']'))
        .map_or_else(
            || panic!("{field}: no \"in [min, max]\" in {doc:?}"),
            |(inside, _)| inside,
        );
    let (min, max) = bracket
        .split_once(", ")
        .and_then(|(a, b)| Some((parse_number(a)?, parse_number(b)?)))
        .unwrap_or_else(|| panic!("{field}: cannot read [{bracket}]"));
    assert!(
        close(min, range.min) && close(max, range.max),
        "{field}: the doc says [{min}, {max}], the table [{}, {}]",
        range.min,
        range.max
    );
    if check_default {
        let default = doc
            .split("Default ")
            .nth(1)
            .map(|rest| {
                let end = rest
                    .find(|c: char| !(c.is_ascii_digit() || " .,−-⁰¹²³⁴⁵⁶⁷⁸⁹".contains(c)))
                    .unwrap_or(rest.len());
                &rest[..end]
            })
            .and_then(parse_number)
            .unwrap_or_else(|| panic!("{field}: no \"Default <number>\" in {doc:?}"));
        assert!(
            close(default, range.default),
            "{field}: the doc says default {default}, the table {}",
            range.default
        );
    }
}

#[test]
fn doc_comments_follow_the_ranges() {
    let settings = include_str!("../mod.rs");
    for range in OceanSettings::RANGES
        .iter()
        .filter(|r| ![DEPTH, WIND_DIRECTION, CURRENT_DIRECTION].contains(r))
    {
        let field = range.field.rsplit('.').next().unwrap_or(range.field);
        check_doc(settings, field, range, true);
    }
    let owners = [
        (include_str!("../../material/mod.rs"), &MATERIAL[..]),
        (include_str!("../../surface/mod.rs"), &SURFACE),
        (include_str!("../../quality.rs"), &QUALITY),
        (include_str!("../../buoyancy/mod.rs"), &BUOYANCY),
        (include_str!("../../spray/mod.rs"), &SPRAY),
        (include_str!("../../gui/mod.rs"), &PANEL),
    ];
    for (source, ranges) in owners {
        // The colour channels are no field: the colours' docs give them.
        for range in ranges
            .iter()
            .filter(|r| ![ALBEDO_CHANNEL, RADIANCE_CHANNEL].contains(r))
        {
            check_doc(source, range.field, range, true);
        }
    }
}

#[test]
fn numbers_parse_as_written() {
    assert_eq!(parse_number("10⁷"), Some(1e7));
    assert_eq!(parse_number("10 000 000"), Some(1e7));
    assert_eq!(parse_number("−180"), Some(-180.0));
    assert_eq!(parse_number("0.6."), Some(0.6));
    assert_eq!(parse_number("10"), Some(10.0));
}
