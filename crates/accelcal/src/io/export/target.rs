//! The export targets by name.

use super::Export;
use super::{ardupilot, c, fusion, imutk, kalibr, px4};
use crate::calibration::Calibration;
use crate::error::{Error, Result};

/// The export targets by name, in the order the command lists them.
pub const TARGETS: [&str; 6] = ["imutk", "kalibr", "c", "px4", "ardupilot", "fusion"];

/// The accelerometer export of `cal` for target `name` (one of [`TARGETS`]).
pub fn to_target(name: &str, cal: &Calibration) -> Result<Export> {
    match name {
        "imutk" => imutk::to_imutk(cal),
        "kalibr" => kalibr::to_kalibr(cal),
        "c" => c::to_c_header(cal),
        "px4" => px4::to_px4(cal),
        "ardupilot" => ardupilot::to_ardupilot(cal),
        "fusion" => fusion::to_fusion(cal),
        other => Err(Error::Data(format!(
            "unknown export target '{other}' (one of {})",
            TARGETS.join(", ")
        ))),
    }
}
