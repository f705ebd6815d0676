//! The calibration file (SPEC §9): versioned JSON with all 15 named coefficients.

use crate::calibration::{Calibration, FitSummary};
use crate::coefficients::{COUNT, Coefficients, Model, NAMES, index_of};
use crate::error::{Error, Result};
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::path::Path;

/// The `format` field's value.
pub const FORMAT: &str = "accelcal-calibration";
/// The version this code writes and reads.
pub const VERSION: u64 = 1;

fn named<T: Into<Value> + Copy>(values: &[T; COUNT]) -> Value {
    let mut m = Map::new();
    for (k, v) in values.iter().enumerate() {
        m.insert(NAMES[k].to_string(), (*v).into());
    }
    Value::Object(m)
}

fn names(indices: &[usize]) -> Value {
    Value::Array(indices.iter().map(|&k| Value::from(NAMES[k])).collect())
}

/// The calibration as the JSON value of SPEC §9 (keys in the order written there).
pub fn to_json(c: &Calibration) -> Value {
    let std: [Option<f64>; COUNT] = c.std;
    json!({
        "format": FORMAT,
        "version": VERSION,
        "model": c.model.name(),
        "g_local": c.g_local,
        "output_unit": c.output_unit,
        "coefficients": named(&c.coefficients.0),
        "std": named(&std.map(|s| s.filter(|v| v.is_finite()))),
        "fixed": names(&c.fixed),
        "not_identifiable": names(&c.not_identifiable),
        "fit": {
            "method": c.fit.method,
            "positions": c.fit.positions,
            "sigma": c.fit.sigma,
            "residual_rms_g": c.fit.residual_rms_g,
            "evaluations": c.fit.evaluations,
            "seed": c.fit.seed,
            "runs": c.fit.runs,
            "stopped_by": c.fit.stopped_by,
        }
    })
}

/// Reads a calibration file; every missing or malformed field is an error naming it.
pub fn read_calibration(path: &Path) -> Result<Calibration> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| Error::Io {
        path: path.to_path_buf(),
        error,
    })?;
    parse_calibration(&file, &text)
}

/// Parses the text of calibration file `file`.
pub fn parse_calibration(file: &str, text: &str) -> Result<Calibration> {
    let bad = |message: String| Error::File {
        file: file.to_string(),
        message,
    };
    let v: Value = serde_json::from_str(text).map_err(|e| Error::Input {
        file: file.to_string(),
        line: e.line(),
        column: e.column().to_string(),
        message: format!("not valid JSON: {e}"),
    })?;
    let field = |name: &str| {
        v.get(name)
            .ok_or_else(|| bad(format!("missing field '{name}'")))
    };
    if field("format")?.as_str() != Some(FORMAT) {
        return Err(bad(format!("field 'format' is not \"{FORMAT}\"")));
    }
    if field("version")?.as_u64() != Some(VERSION) {
        return Err(bad(format!(
            "field 'version' is {} but this accelcal reads version {VERSION}",
            field("version")?
        )));
    }
    let model: Model = field("model")?
        .as_str()
        .ok_or_else(|| bad("field 'model' is not a string".into()))?
        .parse()
        .map_err(|e: String| bad(format!("field 'model': {e}")))?;
    let number = |v: &Value, name: &str| {
        v.as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(format!("field '{name}' is not a finite number")))
    };
    let g_local = number(field("g_local")?, "g_local")?;
    if g_local <= 0.0 {
        return Err(bad("field 'g_local' must be positive".into()));
    }
    let output_unit = field("output_unit")?
        .as_str()
        .ok_or_else(|| bad("field 'output_unit' is not a string".into()))?
        .to_string();
    let coefs = field("coefficients")?;
    let mut values = [0.0; COUNT];
    for (k, name) in NAMES.iter().enumerate() {
        let v = coefs
            .get(name)
            .ok_or_else(|| bad(format!("missing coefficient 'coefficients.{name}'")))?;
        values[k] = number(v, &format!("coefficients.{name}"))?;
    }
    let mut std = [None; COUNT];
    if let Some(s) = v.get("std") {
        for (k, name) in NAMES.iter().enumerate() {
            std[k] = s.get(name).and_then(Value::as_f64);
        }
    }
    let list = |name: &str| -> Result<Vec<usize>> {
        match v.get(name) {
            None => Ok(Vec::new()),
            Some(Value::Array(items)) => items
                .iter()
                .map(|i| {
                    i.as_str()
                        .and_then(index_of)
                        .ok_or_else(|| bad(format!("field '{name}': unknown coefficient {i}")))
                })
                .collect(),
            Some(_) => Err(bad(format!("field '{name}' is not a list"))),
        }
    };
    let fit = v.get("fit").cloned().unwrap_or(Value::Null);
    let stopped_by: BTreeMap<String, usize> = fit
        .get("stopped_by")
        .and_then(|s| serde_json::from_value(s.clone()).ok())
        .unwrap_or_default();
    Ok(Calibration {
        model,
        g_local,
        output_unit,
        coefficients: Coefficients(values),
        std,
        fixed: list("fixed")?,
        not_identifiable: list("not_identifiable")?,
        fit: FitSummary {
            method: fit["method"].as_str().unwrap_or("unknown").to_string(),
            positions: fit["positions"].as_u64().unwrap_or(0) as usize,
            sigma: fit["sigma"].as_f64().unwrap_or(f64::NAN),
            residual_rms_g: fit["residual_rms_g"].as_f64().unwrap_or(f64::NAN),
            evaluations: fit["evaluations"].as_u64().unwrap_or(0),
            seed: fit["seed"].as_u64(),
            runs: fit["runs"].as_u64().unwrap_or(1) as usize,
            stopped_by,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::TABLE2;

    fn sample() -> Calibration {
        let mut std = [Some(1e-5); COUNT];
        std[8] = None;
        Calibration {
            model: Model::Gauge12,
            g_local: 9.80655,
            output_unit: "pulse".into(),
            coefficients: TABLE2,
            std,
            fixed: vec![8, 10, 11],
            not_identifiable: vec![12],
            fit: FitSummary {
                method: "lm".into(),
                positions: 24,
                sigma: 1e-5,
                residual_rms_g: 4e-6,
                evaluations: 12,
                seed: None,
                runs: 1,
                stopped_by: BTreeMap::from([("converged".to_string(), 1)]),
            },
        }
    }

    #[test]
    fn writes_every_field_of_spec_9_and_reads_it_back() {
        let c = sample();
        let v = to_json(&c);
        for key in [
            "format",
            "version",
            "model",
            "g_local",
            "output_unit",
            "coefficients",
            "std",
            "fixed",
            "not_identifiable",
            "fit",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert_eq!(v["coefficients"].as_object().unwrap().len(), 15);
        assert_eq!(v["std"]["Eyz"], Value::Null);
        assert_eq!(v["fixed"], json!(["Eyz", "Ezy", "Ezx"]));
        assert_eq!(v["fit"]["stopped_by"], json!({"converged": 1}));
        let back = parse_calibration("c.json", &serde_json::to_string(&v).unwrap()).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn malformed_files_name_the_field() {
        let mut v = to_json(&sample());
        v["coefficients"].as_object_mut().unwrap().remove("K2y");
        let e = parse_calibration("c.json", &v.to_string())
            .unwrap_err()
            .to_string();
        assert_eq!(e, "c.json: missing coefficient 'coefficients.K2y'");
        let e = parse_calibration("c.json", "{\"format\": 3")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.json:1:"), "{e}");
        let mut v = to_json(&sample());
        v["version"] = json!(2);
        assert!(
            parse_calibration("c.json", &v.to_string())
                .unwrap_err()
                .to_string()
                .contains("version")
        );
    }
}
