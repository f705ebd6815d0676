//! `accelcal calibrate LOG --sections part`: imucal's labelled Ferraris session through the
//! command line, against imucal's published scale factors.

mod common;
use common::{accelcal, json, stderr};

const SESSION: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/ferraris/annotated_session.csv"
);

fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "calibrate",
        SESSION,
        "--columns",
        "part,-,ax,ay,az,wx,wy,wz",
        "--rate",
        "204.8",
        "--sections",
        "part",
        "--unit",
        "count",
        "--g",
        "9.81",
    ];
    v.extend_from_slice(extra);
    v
}

#[test]
fn labelled_sections_calibrate_with_the_turntable_method() {
    let dir = tempfile::tempdir().unwrap();
    let o = accelcal(
        dir.path(),
        &args(&[
            "--method",
            "turntable",
            "--model",
            "linear12",
            "--out",
            "c.json",
            "--json",
        ]),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cal = json(&o);
    assert_eq!(cal["fit"]["positions"], 6);
    // imucal's snapshot: K_a = diag(208.546, 208.001, 214.785) counts/(m/s²) with R_a's
    // diagonal (0.99991, 0.99969, 0.99971); ours is K_i = g·K_a,ii·R_a,ii (README mapping).
    let want = [
        9.81 * 208.54567263762615 * 0.9999125214309234,
        9.81 * 208.0011341167055 * 0.9996887358297629,
        9.81 * 214.78455364603022 * 0.9997140749549175,
    ];
    for (name, w) in ["Kx", "Ky", "Kz"].iter().zip(want) {
        let k = cal["coefficients"][name].as_f64().unwrap();
        assert!((k / w - 1.0).abs() < 1e-9, "{name}: {k} vs {w}");
    }
}

#[test]
fn six_sections_cannot_carry_a_gravity_norm_fit() {
    let dir = tempfile::tempdir().unwrap();
    let o = accelcal(dir.path(), &args(&["--out", "c.json"]));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot determine"), "{}", stderr(&o));
    let o = accelcal(
        dir.path(),
        &args(&["--sections", "samples", "--out", "c.json"]),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
