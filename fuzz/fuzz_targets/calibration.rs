//! The calibration-file reader on arbitrary bytes: an error naming the file, or a calibration
//! that passes the validator and can be inverted.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::as_file(data);
    match accelcal::io::read_calibration(&path) {
        Ok(cal) => {
            accelcal::validate::check_calibration(&cal).expect("read means valid");
            accelcal::model::Inverse::new(&cal.coefficients).expect("a valid calibration inverts");
        }
        Err(e) => common::check_message(&e, &path),
    }
});
