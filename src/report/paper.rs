//! The paper's published figures that the report prints beside ours, transcribed from
//! `data/paper/tables.toml` (a test checks every value against that file).

/// Table 3: relative error of the MCS-NAFSA identification (canonical order).
pub const TABLE3_RELATIVE_ERROR: [f64; 15] = [
    1.752417e-7,
    7.010765e-7,
    1.567704e-7,
    9.701071e-4,
    3.218591e-4,
    2.598354e-4,
    0.00371563,
    0.00395802,
    0.01176594,
    0.02258758,
    0.02560261,
    0.01317823,
    0.02624434,
    0.03458382,
    0.01967593,
];

/// Table 3: standard deviation over the 100 MCS runs (canonical order).
pub const TABLE3_STD: [f64; 15] = [
    0.06787, 0.07613, 0.05935, 0.001124, 0.000995, 0.001011, 3.091e-5, 3.058e-5, 3.127e-5,
    2.892e-5, 3.093e-5, 2.869e-5, 9.393e-5, 9.393e-5, 9.393e-5,
];

/// Table 7: 24-position verification error statistics (mg, x y z).
pub const TABLE7_OAFSA_MEAN: [f64; 3] = [-6.845e-4, 0.001688, -0.001436];
/// Table 7, OAFSA standard deviation (mg).
pub const TABLE7_OAFSA_STD: [f64; 3] = [0.005094, 0.003731, 0.002411];
/// Table 7, NAFSA mean (mg).
pub const TABLE7_NAFSA_MEAN: [f64; 3] = [-1.528e-4, 4.459e-4, -5.8875e-4];
/// Table 7, NAFSA standard deviation (mg).
pub const TABLE7_NAFSA_STD: [f64; 3] = [0.001764, 0.001888, 0.001625];

/// Table 8: 24-hour static position error (nmi): conventional, OAFSA, NAFSA.
pub const TABLE8: [(&str, f64); 3] = [
    ("conventional", 4.4895),
    ("oafsa", 4.4988),
    ("nafsa", 4.2550),
];

/// §6.2: the level at which SAFSA's indicator settles in Figure 5.
pub const FIGURE5_SAFSA_PLATEAU: f64 = 0.002584;

#[cfg(test)]
mod tests {
    use super::*;
    use accelcal::coefficients::{TABLE2, TABLE3};

    fn floats(v: &toml::Value) -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect()
    }

    #[test]
    fn transcriptions_match_tables_toml() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/paper/tables.toml"
        ))
        .unwrap();
        let t: toml::Table = text.parse().unwrap();
        assert_eq!(floats(&t["table2"]["values"]), TABLE2.0.to_vec());
        assert_eq!(floats(&t["table3"]["identified"]), TABLE3.0.to_vec());
        assert_eq!(
            floats(&t["table3"]["relative_error"]),
            TABLE3_RELATIVE_ERROR.to_vec()
        );
        assert_eq!(
            floats(&t["table3"]["standard_deviation"]),
            TABLE3_STD.to_vec()
        );
        assert_eq!(
            floats(&t["table7"]["oafsa_mean"]),
            TABLE7_OAFSA_MEAN.to_vec()
        );
        assert_eq!(floats(&t["table7"]["oafsa_std"]), TABLE7_OAFSA_STD.to_vec());
        assert_eq!(
            floats(&t["table7"]["nafsa_mean"]),
            TABLE7_NAFSA_MEAN.to_vec()
        );
        assert_eq!(floats(&t["table7"]["nafsa_std"]), TABLE7_NAFSA_STD.to_vec());
        for (name, v) in TABLE8 {
            assert_eq!(t["table8"][name].as_float().unwrap(), v);
        }
        assert_eq!(
            t["figure5"]["safsa_plateau"].as_float().unwrap(),
            FIGURE5_SAFSA_PLATEAU
        );
    }
}
