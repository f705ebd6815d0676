//! The live stream's line parser and clock (`accelcal record`) on arbitrary bytes, split into
//! lines as record splits them: never a panic; every reading is finite, the clock's times of
//! one stream strictly increase, and a message has no control character.
#![no_main]

use accelcal::live::{Clock, Line, LineParser, Timed};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The first byte picks --columns (none, or a named layout), as a user could give.
    let (columns, rest): (Vec<String>, &[u8]) = match data.split_first() {
        Some((b, rest)) if b % 3 == 1 => (
            ["t", "ax", "ay", "az", "gyroX", "gyroY", "gyroZ"].map(String::from).to_vec(),
            rest,
        ),
        Some((b, rest)) if b % 3 == 2 => (["-", "acc_x", "acc_y", "acc_z"].map(String::from).to_vec(), rest),
        _ => (Vec::new(), data),
    };
    let mut parser = LineParser::new(&columns);
    let _ = parser.check_columns();
    let mut clock: Clock<()> = Clock::default();
    let mut last: Option<f64> = None;
    let mut check = |timed: Vec<((), Timed)>| {
        for (_, t) in timed {
            match t {
                Timed::At(t, note) => {
                    assert!(t.is_finite());
                    assert!(last.is_none_or(|l| t > l), "{last:?} then {t}");
                    last = Some(t);
                    assert!(note.is_none_or(|n| !n.chars().any(char::is_control)));
                }
                Timed::Rejected(m) => assert!(!m.chars().any(char::is_control), "{m:?}"),
            }
        }
    };
    for line in rest.split(|&b| b == b'\n' || b == b'\r') {
        let text = String::from_utf8_lossy(line);
        match parser.parse(&text) {
            Line::Sample(s) => {
                assert!(s.accel.iter().all(|v| v.is_finite()));
                assert!(s.gyro.is_none_or(|g| g.iter().all(|v| v.is_finite())));
                assert_eq!(s.cells.len(), if s.gyro.is_some() { 6 } else { 3 });
                if let Some(t) = s.t {
                    check(clock.push(t, ()));
                }
            }
            Line::Bad(m) | Line::Refused(m) => {
                assert!(!m.chars().any(char::is_control), "{m:?}")
            }
            Line::Ignored => {}
        }
    }
    check(clock.finish().into_iter().collect());
});
