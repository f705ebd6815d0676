//! The one validator of calibrations, used by every command that reads a calibration file
//! (and by `calibrate` before it writes one): every coefficient finite and plausible for an
//! accelerometer, the misalignment matrix far from singular, local gravity that of the Earth's
//! surface. Also the strict JSON reading that refuses duplicate keys, which serde_json alone
//! would resolve silently by keeping the last.

use crate::calibration::Calibration;
use crate::coefficients::{A0, COUNT, Coefficients, E, E_CELLS, K, K2, NAMES};
use crate::error::{Error, Result};
use crate::gyro::GyroModel;
use crate::io::table::shown_number as num;
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use std::fmt;

/// Local gravity on the Earth's surface, m/s²: 9.76 on the highest summits to 9.83 at the
/// poles, with a margin.
pub const G_LOCAL_RANGE: std::ops::RangeInclusive<f64> = 9.7..=9.9;

/// Smallest and largest |scale factor| (output unit per g) accepted: from volts per g of an
/// analogue part to counts per g of a 32-bit converter.
pub const SCALE_RANGE: std::ops::RangeInclusive<f64> = 1e-6..=1e9;

/// Largest ratio between the three scale factors: the axes of one sensor share a unit.
pub const MAX_SCALE_RATIO: f64 = 10.0;

/// Largest |bias|, g: beyond the full scale of any accelerometer.
pub const MAX_BIAS_G: f64 = 10.0;

/// Largest |misalignment|, rad (about 29°; real parts are below 1°).
pub const MAX_MISALIGNMENT_RAD: f64 = 0.5;

/// Smallest singular value the misalignment matrix E may have: below it two calibrated axes
/// are nearly parallel and the inverse amplifies noise more than twofold.
pub const MIN_E_SINGULAR_VALUE: f64 = 0.5;

/// Largest |K2_i / K_i|, 1/g: the quadratic term at 1 g at most a tenth of the linear one.
pub const MAX_QUADRATIC_RATIO: f64 = 0.1;

/// Longest unit name accepted.
pub const MAX_UNIT_CHARS: usize = 32;

/// Checks the name of a sensor's unit (`count`, `m/s^2`, `m/s²`, `deg/s`, `µg`, a count's
/// size like `0.0175deg/s`): letters, digits, `/`, `^` and `.` only, at most [`MAX_UNIT_CHARS`]. A unit is pasted into exports (a C
/// header, a YAML file), so it must not be able to carry code, a comment or a new key. The
/// message completes "--unit …" or "field 'output_unit' …".
pub fn check_unit(unit: &str) -> std::result::Result<(), String> {
    let count = unit.chars().count();
    if count == 0 || count > MAX_UNIT_CHARS {
        return Err(format!(
            "must name a unit in 1 to {MAX_UNIT_CHARS} characters (e.g. count, m/s^2, deg/s), \
             not {count} characters"
        ));
    }
    match unit
        .chars()
        .find(|&c| !(c.is_alphanumeric() || "/^.".contains(c)))
    {
        None => Ok(()),
        Some(c) => Err(format!(
            "'{}' has the character '{}': a unit is letters, digits, '/', '^' and '.' (e.g. \
             count, m/s^2, deg/s, µg, 0.0175deg/s)",
            crate::io::table::shown(unit),
            c.escape_debug()
        )),
    }
}

/// Checks a local gravity in m/s²; the message completes "--g …" or "field 'g_local' …".
pub fn check_g_local(g: f64) -> std::result::Result<(), String> {
    if G_LOCAL_RANGE.contains(&g) {
        Ok(())
    } else {
        Err(format!(
            "must be the local gravity in m/s², between {} and {} on the Earth's surface, \
             not {g}",
            G_LOCAL_RANGE.start(),
            G_LOCAL_RANGE.end()
        ))
    }
}

/// Checks 15 coefficients; on failure returns the field (`coefficients.NAME`) and why.
pub fn check_coefficients(c: &Coefficients) -> std::result::Result<(), (String, String)> {
    let field = |k: usize| format!("coefficients.{}", NAMES[k]);
    for k in 0..COUNT {
        if !c.0[k].is_finite() {
            return Err((field(k), format!("is {}, not a finite number", num(c.0[k]))));
        }
    }
    for k in K..A0 {
        let s = c.0[k].abs();
        if !SCALE_RANGE.contains(&s) {
            return Err((
                field(k),
                format!(
                    "is {}: a scale factor's size must lie between {:e} and {:e} output units \
                     per g",
                    num(c.0[k]),
                    SCALE_RANGE.start(),
                    SCALE_RANGE.end()
                ),
            ));
        }
    }
    let ks = c.k().abs();
    if ks.max() > MAX_SCALE_RATIO * ks.min() {
        let k = K + ks.imax();
        return Err((
            field(k),
            format!(
                "is {}, more than {MAX_SCALE_RATIO}× another axis's scale factor (the axes of \
                 one sensor share a unit)",
                num(c.0[k])
            ),
        ));
    }
    for k in A0..E {
        if c.0[k].abs() > MAX_BIAS_G {
            return Err((
                field(k),
                format!(
                    "is {} g: a bias beyond ±{MAX_BIAS_G} g is no accelerometer's",
                    num(c.0[k])
                ),
            ));
        }
    }
    for k in E..K2 {
        if c.0[k].abs() > MAX_MISALIGNMENT_RAD {
            return Err((
                field(k),
                format!(
                    "is {} rad: a misalignment beyond ±{MAX_MISALIGNMENT_RAD} rad (29°) is a \
                     mounting error, not a sensor coefficient",
                    num(c.0[k])
                ),
            ));
        }
    }
    let smallest = c.e_matrix().singular_values().min();
    if smallest < MIN_E_SINGULAR_VALUE {
        let names: Vec<&str> = E_CELLS
            .iter()
            .enumerate()
            .map(|(j, _)| NAMES[E + j])
            .collect();
        return Err((
            "coefficients".into(),
            format!(
                "the misalignment matrix E ({}) is nearly singular (smallest singular value \
                 {smallest:.3} < {MIN_E_SINGULAR_VALUE}): two calibrated axes would be nearly \
                 parallel",
                names.join(", ")
            ),
        ));
    }
    for i in 0..3 {
        let (k, q) = (c.0[K + i], c.0[K2 + i]);
        if q.abs() > MAX_QUADRATIC_RATIO * k.abs() {
            return Err((
                field(K2 + i),
                format!(
                    "is {q}: a quadratic term larger than {MAX_QUADRATIC_RATIO} × the scale \
                     factor ({k}) per g is not a small nonlinearity"
                ),
            ));
        }
    }
    Ok(())
}

/// Largest |gyroscope bias|, rad/s (573°/s): beyond the full scale of most gyroscopes.
pub const MAX_GYRO_BIAS_RAD_S: f64 = 10.0;

/// Checks a gyroscope's coefficients with the accelerometer's bounds (scale factors in
/// [`SCALE_RANGE`] raw units per rad/s and within [`MAX_SCALE_RATIO`] of each other,
/// misalignments within [`MAX_MISALIGNMENT_RAD`] and E far from singular) and a bias of at
/// most [`MAX_GYRO_BIAS_RAD_S`]; on failure returns the field (`gyroscope.NAME`) and why.
pub fn check_gyroscope(g: &GyroModel) -> std::result::Result<(), (String, String)> {
    let axes = ["x", "y", "z"];
    for i in 0..3 {
        let k = g.scale[i];
        if !SCALE_RANGE.contains(&k.abs()) {
            return Err((
                format!("gyroscope.scale[{i}]"),
                format!(
                    "is {}: the scale factor of axis {} must lie between {:e} and {:e} raw \
                     units per rad/s",
                    num(k),
                    axes[i],
                    SCALE_RANGE.start(),
                    SCALE_RANGE.end()
                ),
            ));
        }
    }
    let ks = g.scale.abs();
    if ks.max() > MAX_SCALE_RATIO * ks.min() {
        let i = ks.imax();
        return Err((
            format!("gyroscope.scale[{i}]"),
            format!(
                "is {}, more than {MAX_SCALE_RATIO}× another axis's scale factor (the axes of \
                 one sensor share a unit)",
                num(g.scale[i])
            ),
        ));
    }
    for i in 0..3 {
        let rate = g.bias[i] / g.scale[i];
        if rate.abs() > MAX_GYRO_BIAS_RAD_S {
            return Err((
                format!("gyroscope.bias[{i}]"),
                format!(
                    "is {} raw units, {} rad/s: a bias beyond ±{MAX_GYRO_BIAS_RAD_S} rad/s is \
                     no gyroscope's",
                    num(g.bias[i]),
                    num(rate)
                ),
            ));
        }
    }
    for r in 0..3 {
        for c in (0..3).filter(|&c| c != r) {
            let e = g.misalignment[(r, c)];
            if e.abs() > MAX_MISALIGNMENT_RAD {
                return Err((
                    format!("gyroscope.misalignment[{r}][{c}]"),
                    format!(
                        "is {} rad: a misalignment beyond ±{MAX_MISALIGNMENT_RAD} rad (29°) is a \
                         mounting error, not a sensor coefficient",
                        num(e)
                    ),
                ));
            }
        }
    }
    if g.misalignment.singular_values().min() < MIN_E_SINGULAR_VALUE {
        return Err((
            "gyroscope.misalignment".into(),
            format!(
                "is nearly singular (smallest singular value below {MIN_E_SINGULAR_VALUE}): two \
                 calibrated axes would be nearly parallel"
            ),
        ));
    }
    Ok(())
}

/// Checks a calibration; on failure returns the field and why.
pub fn check_calibration(cal: &Calibration) -> std::result::Result<(), (String, String)> {
    check_g_local(cal.g_local).map_err(|why| ("g_local".to_string(), why))?;
    check_coefficients(&cal.coefficients)?;
    for (k, s) in cal.std.iter().enumerate() {
        if let Some(s) = s
            && !(*s >= 0.0)
        {
            return Err((
                format!("std.{}", NAMES[k]),
                format!("is {s}: a standard deviation is a number ≥ 0"),
            ));
        }
    }
    Ok(())
}

/// Checks the calibration read from `file`: an error names the file and the field.
pub fn validate_calibration(file: &str, cal: &Calibration) -> Result<()> {
    check_calibration(cal).map_err(|(field, why)| Error::File {
        file: file.to_string(),
        message: format!("field '{field}' {why}"),
    })
}

/// Parses JSON text like `serde_json::from_str::<Value>`, but a key given twice in one object
/// is an error (naming the key's path) instead of silently keeping the last value.
pub fn parse_json_unique_keys(text: &str) -> serde_json::Result<Value> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = UniqueKeys {
        path: String::new(),
    }
    .deserialize(&mut de)?;
    de.end()?;
    Ok(value)
}

/// A JSON value whose objects are checked for duplicate keys; `path` names where it is.
struct UniqueKeys {
    path: String,
}

impl<'de> DeserializeSeed<'de> for UniqueKeys {
    type Value = Value;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> std::result::Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for UniqueKeys {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<Er>(self, v: bool) -> std::result::Result<Value, Er> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<Er>(self, v: i64) -> std::result::Result<Value, Er> {
        Ok(Value::from(v))
    }
    fn visit_u64<Er>(self, v: u64) -> std::result::Result<Value, Er> {
        Ok(Value::from(v))
    }
    fn visit_f64<Er>(self, v: f64) -> std::result::Result<Value, Er> {
        Ok(Value::from(v))
    }
    fn visit_str<Er>(self, v: &str) -> std::result::Result<Value, Er> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<Er>(self, v: String) -> std::result::Result<Value, Er> {
        Ok(Value::String(v))
    }
    fn visit_unit<Er>(self) -> std::result::Result<Value, Er> {
        Ok(Value::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(v) = seq.next_element_seed(UniqueKeys {
            path: format!("{}[{}]", self.path, items.len()),
        })? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut object = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.path.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.path)
            };
            if object.contains_key(&key) {
                return Err(de::Error::custom(format!(
                    "the key '{path}' is given twice (which one is meant?)"
                )));
            }
            let value = map.next_value_seed(UniqueKeys { path })?;
            object.insert(key, value);
        }
        Ok(Value::Object(object))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::TABLE2;
    use nalgebra::Vector3;

    #[test]
    fn the_paper_truth_passes_and_each_bound_names_its_field() {
        assert_eq!(check_coefficients(&TABLE2), Ok(()));
        let field = |k: usize, v: f64| {
            let mut c = TABLE2;
            c.0[k] = v;
            check_coefficients(&c).unwrap_err().0
        };
        assert_eq!(field(0, 0.0), "coefficients.Kx");
        assert_eq!(field(1, 1e-300), "coefficients.Ky");
        assert_eq!(field(2, 9.8e300), "coefficients.Kz");
        assert_eq!(field(2, f64::NAN), "coefficients.Kz");
        assert_eq!(
            field(0, 8000.0),
            "coefficients.Kx",
            "ratio to the other axes"
        );
        assert_eq!(field(4, 11.0), "coefficients.A0y");
        assert_eq!(field(9, -0.6), "coefficients.Eyx");
        assert_eq!(field(14, 100.0), "coefficients.K2z");
        // Each misalignment within bounds, E singular all the same.
        let mut c = TABLE2;
        for (j, v) in [0.5, -0.5, 0.5, 0.5, -0.5, 0.5].into_iter().enumerate() {
            c.0[E + j] = v;
        }
        assert!(c.e_matrix().determinant().abs() < 1e-12);
        assert_eq!(check_coefficients(&c).unwrap_err().0, "coefficients");
    }

    #[test]
    fn units_are_letters_digits_slash_and_caret() {
        for ok in [
            "count",
            "m/s^2",
            "m/s²",
            "deg/s",
            "µg",
            "LSB",
            "rad/s",
            "g",
            "0.0175deg/s",
        ] {
            assert_eq!(check_unit(ok), Ok(()), "{ok}");
        }
        for bad in [
            "LSB */ extern int x; /*",
            "g\nbias: 1",
            "a b",
            "",
            "m/s\u{1b}[2J",
        ] {
            let e = check_unit(bad).unwrap_err();
            assert!(!e.chars().any(char::is_control), "{e:?}");
        }
        assert!(check_unit(&"x".repeat(33)).is_err());
    }

    #[test]
    fn gyroscope_coefficients_have_bounds_and_messages_short_numbers() {
        let good = GyroModel::ideal(7506.0);
        assert_eq!(check_gyroscope(&good), Ok(()));
        let field = |f: &dyn Fn(&mut GyroModel)| {
            let mut g = good;
            f(&mut g);
            check_gyroscope(&g).unwrap_err()
        };
        let (name, why) = field(&|g| g.scale[0] = 1e-300);
        assert_eq!(name, "gyroscope.scale[0]");
        assert!(why.starts_with("is 1e-300:"), "{why}");
        assert_eq!(
            field(&|g| g.scale[2] = 7506.0 * 20.0).0,
            "gyroscope.scale[2]"
        );
        // 11 rad/s of bias on y, 9 on x (inside).
        assert_eq!(
            field(&|g| g.bias = Vector3::new(9.0, 11.0, 0.0) * 7506.0).0,
            "gyroscope.bias[1]"
        );
        assert_eq!(
            field(&|g| g.misalignment[(1, 2)] = 0.6).0,
            "gyroscope.misalignment[1][2]"
        );
        let (_, why) = field(&|g| g.bias[0] = 1e300);
        assert!(why.len() < 120, "{why}");
    }

    #[test]
    fn gravity_must_be_the_earths() {
        assert!(check_g_local(9.80655).is_ok());
        for g in [0.0, 1.0, 1e308, f64::NAN, -9.8] {
            assert!(
                check_g_local(g)
                    .unwrap_err()
                    .contains("between 9.7 and 9.9"),
                "{g}"
            );
        }
    }

    #[test]
    fn duplicate_keys_are_errors_with_their_place() {
        let v = parse_json_unique_keys(r#"{"a": [1, {"b": 2}], "c": null}"#).unwrap();
        assert_eq!(v, serde_json::json!({"a": [1, {"b": 2}], "c": null}));
        let e = parse_json_unique_keys("{\"a\": 1,\n \"k\": {\"x\": 1, \"x\": 2}}").unwrap_err();
        assert!(e.to_string().contains("'k.x' is given twice"), "{e}");
        assert_eq!(e.line(), 2);
        let e = parse_json_unique_keys(r#"{"a": 1, "a": 1}"#).unwrap_err();
        assert!(e.to_string().contains("'a'"), "{e}");
        assert!(parse_json_unique_keys(r#"{"a": 1} x"#).is_err());
    }
}
