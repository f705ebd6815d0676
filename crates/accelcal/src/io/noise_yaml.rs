//! Reading one noise value from a Kalibr imu.yaml (as `accelcal noise --out` writes it, or as
//! Kalibr's users keep them): `key: value  # comment` lines, flat or under one IMU's name
//! (`imu0:` with its keys indented below).
//!
//! What a YAML reader would resolve silently is refused here: a key given twice (YAML readers
//! keep the last, this reader would have kept the first), and a key found under several IMUs.
//! The IMU read is named, so that a multi-IMU file is never read without saying which IMU.

use crate::error::{Error, Result};
use crate::io::table::shown;

/// A value read from the file: the number, its line and where it sits (`imu0` for a nested
/// file, None at the top level).
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseValue {
    /// The value.
    pub value: f64,
    /// Its line (from 1).
    pub line: usize,
    /// The IMU's key it sits under, for a nested file.
    pub imu: Option<String>,
}

/// A `key: value` entry: its indentation, key, value text and line.
struct Entry<'a> {
    indent: usize,
    key: &'a str,
    value: &'a str,
    line: usize,
}

/// The entries of `text`, comments and blank lines left out.
fn entries<'a>(file: &str, text: &'a str) -> Result<Vec<Entry<'a>>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let body = match raw.find(" #") {
            Some(k) => &raw[..k],
            None if raw.trim_start().starts_with('#') => "",
            None => raw,
        };
        if body.trim().is_empty() || body.trim() == "---" {
            continue;
        }
        let indent = body.len() - body.trim_start().len();
        if body[..indent].contains('\t') {
            return Err(Error::Yaml {
                file: file.to_string(),
                line: i + 1,
                message: "YAML does not allow tabs for indentation".into(),
            });
        }
        let Some((key, value)) = body.trim().split_once(':') else {
            continue;
        };
        out.push(Entry {
            indent,
            key: key.trim().trim_matches(['"', '\'']),
            value: value.trim(),
            line: i + 1,
        });
    }
    Ok(out)
}

/// The number under `key` in the imu.yaml `text` (the content of `file`), at the top level or
/// under one IMU. A missing key, a key given twice in one mapping, a key under several IMUs,
/// and a value that is not a finite number ≥ 0 are errors naming the file (and line).
pub fn noise_value(file: &str, text: &str, key: &str) -> Result<NoiseValue> {
    let entries = entries(file, text)?;
    // The path of each entry: the keys of the entries less indented above it.
    let mut parents: Vec<(usize, &str)> = Vec::new();
    let mut seen: Vec<(Vec<&str>, usize)> = Vec::new();
    let mut found: Vec<(Option<String>, &Entry)> = Vec::new();
    for e in &entries {
        while parents
            .last()
            .is_some_and(|(indent, _)| *indent >= e.indent)
        {
            parents.pop();
        }
        let mut path: Vec<&str> = parents.iter().map(|p| p.1).collect();
        path.push(e.key);
        if let Some((_, first)) = seen.iter().find(|(p, _)| *p == path) {
            return Err(Error::Yaml {
                file: file.to_string(),
                line: e.line,
                message: format!(
                    "the key '{}' is given twice (lines {first} and {}): which one is meant?",
                    shown(&path.join(".")),
                    e.line
                ),
            });
        }
        seen.push((path, e.line));
        if e.key == key {
            let imu = (!parents.is_empty())
                .then(|| parents.iter().map(|p| p.1).collect::<Vec<_>>().join("."));
            found.push((imu, e));
        }
        if e.value.is_empty() {
            parents.push((e.indent, e.key));
        }
    }
    let (imu, e) = match found.len() {
        0 => {
            return Err(Error::File {
                file: file.to_string(),
                message: format!(
                    "no {key}: give a Kalibr imu.yaml, as `accelcal noise --out` writes it"
                ),
            });
        }
        1 => found.pop().expect("one"),
        _ => {
            let places: Vec<String> = found
                .iter()
                .map(|(imu, e)| {
                    format!(
                        "{} (line {})",
                        shown(imu.as_deref().unwrap_or("top level")),
                        e.line
                    )
                })
                .collect();
            return Err(Error::File {
                file: file.to_string(),
                message: format!(
                    "{key} is given for {} IMUs: {}; give a file with the one IMU to use",
                    found.len(),
                    places.join(", ")
                ),
            });
        }
    };
    match e.value.trim_matches(['"', '\'']).parse::<f64>() {
        Ok(value) if value.is_finite() && value >= 0.0 => Ok(NoiseValue {
            value,
            line: e.line,
            imu,
        }),
        _ => Err(Error::Yaml {
            file: file.to_string(),
            line: e.line,
            message: format!(
                "key '{key}': '{}' is not a noise value (a finite number ≥ 0)",
                shown(e.value)
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEY: &str = "gyroscope_noise_density";

    #[test]
    fn flat_and_nested_files_name_where_the_value_is() {
        let v = noise_value("f", "# c\ngyroscope_noise_density: 1.5e-4  # N\n", KEY).unwrap();
        assert_eq!((v.value, v.line, v.imu), (1.5e-4, 2, None));
        let v = noise_value(
            "f",
            "\u{feff}imu0:\n  rostopic: /imu\n  gyroscope_noise_density: 2.0e-3\n",
            KEY,
        )
        .unwrap();
        assert_eq!(
            (v.value, v.line, v.imu.as_deref()),
            (2.0e-3, 3, Some("imu0"))
        );
    }

    #[test]
    fn duplicates_and_several_imus_are_refused() {
        let e = noise_value("f", &format!("{KEY}: 1.0e-4\n{KEY}: 5.0e-3\n"), KEY).unwrap_err();
        assert!(e.to_string().contains("given twice (lines 1 and 2)"), "{e}");
        let two = format!("imu0:\n  {KEY}: 1.0e-4\nimu1:\n  {KEY}: 9.0e-3\n");
        let e = noise_value("f", &two, KEY).unwrap_err().to_string();
        assert!(
            e.contains("2 IMUs") && e.contains("imu0 (line 2), imu1 (line 4)"),
            "{e}"
        );
        // The same key in two different IMUs is no duplicate of one mapping.
        let e = noise_value("f", &format!("imu0:\n  {KEY}: 1\n  {KEY}: 2\n"), KEY).unwrap_err();
        assert!(
            e.to_string()
                .contains("'imu0.gyroscope_noise_density' is given twice"),
            "{e}"
        );
    }

    #[test]
    fn bad_values_name_the_line() {
        for v in ["-1", "nan", "x", "1e400", ""] {
            let e = noise_value("f", &format!("a: 1\n{KEY}: {v}\n"), KEY);
            match e {
                Err(Error::Yaml { line, .. }) => assert_eq!(line, 2, "{v}"),
                other => panic!("{v}: {other:?}"),
            }
        }
    }
}
