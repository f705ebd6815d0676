//! PX4 (`calibration::Accelerometer::Correct`): a = R·((raw − off) ⊙ scale), R the sensor's
//! rotation to the body frame, parameters `CAL_ACC0_XOFF…ZOFF` (m/s²) and
//! `CAL_ACC0_XSCALE…ZSCALE`; parameter file in QGroundControl's tab-separated
//! `Vehicle-Id Component-Id Name Value Type` format (type 9: 32-bit float).

use super::Export;
use super::autopilot::{header, per_axis};
use crate::calibration::Calibration;
use crate::error::Result;

/// The PX4 parameter file (QGroundControl format) of `cal`, for accelerometer instance 0.
pub fn to_px4(cal: &Calibration) -> Result<Export> {
    let p = per_axis(cal, "PX4", "CAL_ACC0_ID")?;
    let mut out = String::from("# Onboard parameters for Vehicle 1\n#\n");
    header(
        cal,
        &mut out,
        "a = R * ((raw - CAL_ACC0_?OFF) .* CAL_ACC0_?SCALE), raw and offsets in m/s^2, in the \
         sensor frame.",
    );
    out.push_str("# Set CAL_ACC0_ID to the device id of the sensor this calibration is for.\n#\n");
    out.push_str("# Vehicle-Id Component-Id Name Value Type\n");
    p.write(&mut out, |axis, kind, v| {
        let name = if kind == "offset" { "OFF" } else { "SCALE" };
        format!("1\t1\tCAL_ACC0_{axis}{name}\t{v}\t9")
    });
    Ok(Export {
        text: out,
        warnings: p.warnings,
    })
}
