//! The time-series tables as JSON: the schema and the message of a [`Table`] both come from
//! its field list. Messages are written by hand rather than through serde so that numbers
//! keep [`SIG_DIGITS`] significant digits and a message costs no allocation.

use std::fmt::Write as _;

use serde_json::{Value as Json, json};

use crate::record::channels::{FieldKind, Table, Tick, Value};

/// Significant digits kept in time-series values: sub-millimetre at 40 km, and far smaller
/// files than full 17-digit doubles.
const SIG_DIGITS: i32 = 7;

/// JSON Schema of a time-series table.
pub fn table_schema(table: &Table) -> Json {
    let mut props = serde_json::Map::new();
    for f in table.fields {
        let ty = if f.kind == FieldKind::Number {
            json!(["number", "null"])
        } else {
            json!(f.kind.json_type())
        };
        props.insert(
            f.name.to_owned(),
            json!({"type": ty, "description": f.description}),
        );
    }
    let required: Vec<&str> = table.fields.iter().map(|f| f.name).collect();
    json!({
        "title": table.schema,
        "description": table.description,
        "type": "object",
        "properties": props,
        "required": required,
    })
}

/// Rounds `x` to `digits` significant digits (non-finite and zero unchanged).
pub(super) fn round_sig(x: f64, digits: i32) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let p = digits - 1 - x.abs().log10().floor() as i32;
    if !(-300..=300).contains(&p) {
        x
    } else if p >= 0 {
        let f = 10f64.powi(p);
        (x * f).round() / f
    } else {
        let f = 10f64.powi(-p);
        (x / f).round() * f
    }
}

/// Appends `x` with [`SIG_DIGITS`] significant digits (`null` when not finite).
fn push_number(out: &mut String, x: f64) {
    if x.is_finite() {
        let r = round_sig(x, SIG_DIGITS);
        // `{}` never uses an exponent: 1e-20 would take 24 characters.
        if r != 0.0 && !(1e-4..1e15).contains(&r.abs()) {
            let _ = write!(out, "{r:e}");
        } else {
            let _ = write!(out, "{r}");
        }
    } else {
        out.push_str("null");
    }
}

/// Appends `s` as a JSON string.
fn push_str(out: &mut String, s: &str) {
    out.push('"');
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

/// Writes the message of `table` at `tick` into `out` (cleared first).
pub(super) fn write_table_message(out: &mut String, table: &Table, tick: &Tick<'_, '_>) {
    out.clear();
    out.push('{');
    for (i, f) in table.fields.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_str(out, f.name);
        out.push(':');
        match f.shown(tick) {
            Value::Num(x) => push_number(out, x),
            Value::Int(n) => {
                let _ = write!(out, "{n}");
            }
            Value::Bool(b) => out.push_str(if b { "true" } else { "false" }),
            Value::Str(s) => push_str(out, s),
        }
    }
    out.push('}');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_seven_significant_digits() {
        // Hand values: 7 significant digits of each.
        assert_eq!(round_sig(40_000.123_456, 7), 40_000.12);
        assert_eq!(round_sig(-0.005_123_456_7, 7), -0.005_123_457);
        assert_eq!(round_sig(123_456_789.0, 7), 123_456_800.0);
        assert_eq!(round_sig(0.0, 7), 0.0);
        assert!(round_sig(f64::NAN, 7).is_nan());
        let mut s = String::new();
        push_number(&mut s, 1.0 / 3.0);
        assert_eq!(s, "0.3333333");
        // Tiny and huge values use an exponent; every form is valid JSON for the same value.
        for (x, text) in [
            (1.234_567_891e-20, "1.234568e-20"),
            (-2.5e17, "-2.5e17"),
            (0.0, "0"),
            (1e-4, "0.0001"),
        ] {
            s.clear();
            push_number(&mut s, x);
            assert_eq!(s, text);
            let back: f64 = serde_json::from_str(&s).unwrap();
            assert_eq!(back, round_sig(x, 7));
        }
    }

    #[test]
    fn json_strings_are_escaped() {
        let mut s = String::new();
        push_str(&mut s, "a\"b\\c\n");
        let back: String = serde_json::from_str(&s).unwrap();
        assert_eq!(back, "a\"b\\c\n");
    }
}
