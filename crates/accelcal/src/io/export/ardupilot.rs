//! ArduPilot (`AP_InertialSensor_Backend::_rotate_and_correct_accel`): raw rotated by the
//! sensor orientation, then a = (raw − off) ⊙ scale, then the board rotation, parameters
//! `INS_ACCOFFS_X…Z` (m/s²) and `INS_ACCSCAL_X…Z`; parameter file as `NAME,VALUE` lines.

use super::Export;
use super::autopilot::{header, per_axis};
use crate::calibration::Calibration;
use crate::error::Result;

/// The ArduPilot parameter file (`NAME,VALUE` lines) of `cal`, for the first IMU.
pub fn to_ardupilot(cal: &Calibration) -> Result<Export> {
    let p = per_axis(cal, "ArduPilot", "INS_ACC_ID")?;
    let mut out = String::new();
    header(
        cal,
        &mut out,
        "a = (raw - INS_ACCOFFS_?) .* INS_ACCSCAL_?, raw (after the sensor orientation) and \
         offsets in m/s^2.",
    );
    out.push_str("# INS_ACC_ID must be the device id of the sensor this calibration is for.\n");
    p.write(&mut out, |axis, kind, v| {
        let name = if kind == "offset" { "OFFS" } else { "SCAL" };
        format!("INS_ACC{name}_{axis},{v}")
    });
    Ok(Export {
        text: out,
        warnings: p.warnings,
    })
}
