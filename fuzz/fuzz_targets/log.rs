//! The raw-log reader on arbitrary bytes, guessing the layout or told CSV or text by the first
//! byte, with and without a sampling rate and --skip-rows: an error or a log, never a panic.
#![no_main]

use accelcal::io::Format;
use accelcal::io::log::{LogFormat, read_log};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let Some((&how, rest)) = data.split_first() else {
        return;
    };
    let format = match how % 4 {
        0 => None,
        1 => Some(Format::Auto),
        2 => Some(Format::Csv),
        _ => Some(Format::Text),
    };
    let rate = (how & 4 != 0).then_some(100.0);
    // Bit 3: --skip-rows, of 0 to 15 lines (the high bits).
    let skip_rows = (how & 8 != 0).then_some(usize::from(how >> 4));
    let path = common::as_file(rest);
    let how = LogFormat {
        format,
        columns: Vec::new(),
        rate,
        skip_rows,
        ..LogFormat::default()
    };
    match read_log(&path, &how) {
        Ok(log) => {
            assert!(log.accel.iter().all(|a| a.iter().all(|v| v.is_finite())));
            let _ = log.times();
        }
        Err(e) => common::check_message(&e, &path),
    }
});
