//! The noise file reader of `navigate --noise` on arbitrary bytes: an error naming the file,
//! or a finite value ≥ 0 on a line of the file; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match accelcal::io::noise_yaml::noise_value("f.yaml", text, "gyroscope_noise_density") {
        Ok(v) => {
            assert!(v.value.is_finite() && v.value >= 0.0);
            assert!(v.line >= 1 && v.line <= text.lines().count());
        }
        Err(e) => assert!(e.to_string().starts_with("f.yaml"), "{e}"),
    }
});
