//! Shared helpers of the integration tests: the independent reference values.
#![allow(dead_code)]

use std::collections::HashMap;

/// A section of `data/paper/reference_values.toml` as name → values.
pub fn reference(section: &str, names_key: &str, values_key: &str) -> HashMap<String, f64> {
    let doc = toml_doc("reference_values.toml");
    let sec = &doc[section];
    let names = sec[names_key].as_array().unwrap();
    let values = sec[values_key].as_array().unwrap();
    names
        .iter()
        .zip(values)
        .map(|(n, v)| (n.as_str().unwrap().to_string(), as_f64(v)))
        .collect()
}

/// A parsed TOML file of `data/paper/`.
pub fn toml_doc(file: &str) -> toml::Table {
    let path = format!("{}/../../data/paper/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .parse()
        .unwrap()
}

/// A TOML number as f64.
pub fn as_f64(v: &toml::Value) -> f64 {
    v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap()
}
