//! Export of a calibration for the inertial calibration of x-io Technologies' Fusion library.
//!
//! Fusion's documented model is calibrated = misalignment · ((uncalibrated − offset) ⊙
//! sensitivity), with the accelerometer's calibrated output in g. accelcal's linear inverse
//! Â = (diag(K)·E)⁻¹·(N − b) = E⁻¹·((N − b) ⊙ (1/K)) is exactly that with misalignment = E⁻¹,
//! sensitivity = 1/K (g per raw unit) and offset = b = K⊙A0 (raw units); only K2 has no place
//! in it and is dropped with a warning.
//!
//! The export is a C header of three brace initialisers in Fusion's order (the matrix row by
//! row), which initialise Fusion's `FusionMatrix` and `FusionVector` as well as plain float
//! arrays.

use super::{Export, k2_warning};
use crate::calibration::Calibration;
use crate::error::Result;
use std::fmt::Write;

/// A float literal with the 9 significant digits that identify a 32-bit float.
fn lit(v: f64) -> String {
    format!("{:.8e}f", v as f32)
}

/// The Fusion calibration header of `cal`.
pub fn to_fusion(cal: &Calibration) -> Result<Export> {
    let c = &cal.coefficients;
    let (e_inv, m_inv) = super::inverses(cal)?;
    let sensitivity = c.k().map(|k| 1.0 / k);
    let offset = c.k().component_mul(&c.a0());
    let warnings = k2_warning(cal, "Fusion", |n| m_inv * (n - offset))
        .into_iter()
        .collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "/* Accelerometer calibration for x-io Fusion, exported by accelcal ({} fit of the {} \
         model on {} positions).\n\
         \x20*   calibrated = misalignment * ((uncalibrated - offset) .* sensitivity)\n\
         \x20* uncalibrated and offset in {unit}, sensitivity in g per {unit}, calibrated in g.\n\
         \x20* Use:\n\
         \x20*   const FusionMatrix accelerometerMisalignment = ACCELCAL_FUSION_ACCELEROMETER_MISALIGNMENT;\n\
         \x20*   const FusionVector accelerometerSensitivity = ACCELCAL_FUSION_ACCELEROMETER_SENSITIVITY;\n\
         \x20*   const FusionVector accelerometerOffset = ACCELCAL_FUSION_ACCELEROMETER_OFFSET;\n\
         \x20*   accelerometer = FusionCalibrationInertial(accelerometer, accelerometerMisalignment,\n\
         \x20*                                             accelerometerSensitivity, accelerometerOffset);\n\
         \x20*/",
        cal.fit.method,
        cal.model,
        cal.fit.positions,
        unit = cal.output_unit
    );
    out.push_str("#ifndef ACCELCAL_FUSION_H\n#define ACCELCAL_FUSION_H\n");
    let m: Vec<String> = (0..3)
        .flat_map(|r| (0..3).map(move |c| (r, c)))
        .map(|(r, c)| lit(e_inv[(r, c)]))
        .collect();
    let _ = writeln!(
        out,
        "#define ACCELCAL_FUSION_ACCELEROMETER_MISALIGNMENT {{{}}}",
        m.join(", ")
    );
    let vector =
        |v: &nalgebra::Vector3<f64>| format!("{{{}, {}, {}}}", lit(v.x), lit(v.y), lit(v.z));
    let _ = writeln!(
        out,
        "#define ACCELCAL_FUSION_ACCELEROMETER_SENSITIVITY {}",
        vector(&sensitivity)
    );
    let _ = writeln!(
        out,
        "#define ACCELCAL_FUSION_ACCELEROMETER_OFFSET {}",
        vector(&offset)
    );
    out.push_str("#endif /* ACCELCAL_FUSION_H */\n");
    Ok(Export {
        text: out,
        warnings,
    })
}
