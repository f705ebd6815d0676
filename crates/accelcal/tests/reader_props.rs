//! Random files fed to the readers: they return a value or an error, never panic.

use accelcal::io::positions_file::positions_from_table;
use accelcal::io::{Format, Table};
use proptest::prelude::*;

fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        "-?[0-9]{0,4}(\\.[0-9]{0,3})?(e-?[0-9])?",
        "[a-zA-Z ,\"#]{0,6}",
        Just(String::new()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
    ]
}

proptest! {
    #[test]
    fn positions_reader_never_panics(
        header in prop::sample::subsequence(vec!["ax", "ay", "az", "sx", "sy", "sz", "ux", "uy", "uz", "t"], 0..10),
        rows in prop::collection::vec(prop::collection::vec(cell(), 0..12), 0..8),
        format in prop_oneof![Just(Format::Auto), Just(Format::Csv), Just(Format::Text)],
    ) {
        let mut text = header.join(",");
        text.push('\n');
        for r in &rows {
            text.push_str(&r.join(","));
            text.push('\n');
        }
        if let Ok(table) = Table::parse("random.csv", &text, format) {
            if let Ok(p) = positions_from_table(&table) {
                for item in &p.items {
                    prop_assert!(item.n.iter().all(|v| v.is_finite()));
                }
            }
            for c in table.columns.clone() {
                let _ = table.numeric(&c);
            }
        }
    }
}
