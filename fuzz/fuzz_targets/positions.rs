//! The positions-file reader on arbitrary bytes: an error or positions, never a panic; every
//! position it returns is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::as_file(data);
    match accelcal::io::read_positions(&path) {
        Ok(p) => {
            assert!(!p.items.is_empty());
            for q in &p.items {
                assert!(q.n.iter().all(|v| v.is_finite()));
                if let Some(s) = q.se {
                    assert!(s.iter().all(|v| v.is_finite() && *v > 0.0));
                }
            }
        }
        Err(e) => common::check_message(&e, &path),
    }
});
