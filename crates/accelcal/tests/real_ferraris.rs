//! imucal's Ferraris session 1 (data/ferraris/annotated_session.csv): the six labelled
//! static sections calibrated with the turntable method (linear12, nominal ±g orientations)
//! against imucal's published result.
//!
//! Mapping: imucal's a = R_a⁻¹·K_a⁻¹·(raw − b_a), a in m/s², g = 9.81, K_a diagonal, R_a with
//! unit-norm rows. So raw = g·K_a·R_a·A + b_a with A in g, and ours raw = diag(K)·E·A + K⊙A0:
//! K_i = g·K_a,ii·R_a,ii, E_ij = R_a,ij / R_a,ii, A0_i = b_a,i / K_i. imucal's K_a,ii is the
//! norm of row i of diag(K)·E/g, i.e. K_i/g·|E row i| (differs from ours by < 0.03 % here).

mod common;

use accelcal::Error;
use accelcal::coefficients::{COUNT, Coefficients, Model};
use accelcal::positions::Positions;
use accelcal::sections::positions_from_sections;
use accelcal::solve::lm;
use accelcal::strategy::direct::{Units, calibrate_turntable};
use nalgebra::{Matrix3, Vector3};

const G: f64 = 9.81;

fn reference() -> (Matrix3<f64>, Matrix3<f64>, Vector3<f64>) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/ferraris/ref_annotated_session_cal.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let m = |key: &str| Matrix3::from_fn(|r, c| v[key][r][c].as_f64().unwrap());
    let b = Vector3::from_fn(|r, _| v["b_a"][r].as_f64().unwrap());
    (m("K_a"), m("R_a"), b)
}

/// The six sections as positions with their nominal orientations, in file order of SECTIONS.
fn sections() -> Positions {
    let (log, labels) = common::ferraris_session();
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    let mut positions = positions_from_sections(&log, &labels, 700).unwrap();
    // In SECTIONS order: x_p, x_a, y_p, y_a, z_p, z_a (the file starts with x_a).
    positions.items.sort_by_key(|p| {
        let k = p.known.unwrap();
        let axis = k.iamax();
        2 * axis + usize::from(k[axis] < 0.0)
    });
    let order: Vec<_> = positions.items.iter().map(|p| p.known.unwrap()).collect();
    assert_eq!(
        order,
        [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z()
        ]
    );
    positions
}

#[test]
fn six_position_turntable_fit_matches_imucal() {
    let (k_a, r_a, b_a) = reference();
    let positions = sections();
    let units = Units {
        output_unit: "count".into(),
        g_local: G,
    };
    let cal = calibrate_turntable(&positions, Model::Linear12, &units)
        .unwrap()
        .calibration;
    let c = cal.coefficients;
    let e = c.e_matrix();
    for i in 0..3 {
        let theirs = G * k_a[(i, i)] * r_a[(i, i)];
        // Six nominal positions make the least-squares scale exactly Ferraris' (N(i_p) −
        // N(i_a))/2 from the same section means: only rounding separates them; the issue's
        // tolerance is 0.05 %.
        let rel = c.0[i] / theirs - 1.0;
        let rel_norm = c.0[i] / (G * k_a[(i, i)]) - 1.0;
        println!(
            "K{i}: ours {:.6} counts/g, imucal g·K_a·R_a {theirs:.6} ({:+.2e}); vs g·K_a {:+.3} %",
            c.0[i],
            rel,
            100.0 * rel_norm
        );
        assert!(rel.abs() < 5e-4 && rel_norm.abs() < 5e-4);
        for j in 0..3 {
            if i != j {
                let want = r_a[(i, j)] / r_a[(i, i)];
                assert!(
                    (e[(i, j)] - want).abs() < 1e-9,
                    "E{i}{j} {} vs {want}",
                    e[(i, j)]
                );
            }
        }
    }
    // imucal's bias: each axis from its own two sections, (N_i(i_p) + N_i(i_a))/2.
    let n: Vec<Vector3<f64>> = positions.readings();
    let ours_imucal_way = Vector3::new(
        (n[0].x + n[1].x) / 2.0,
        (n[2].y + n[3].y) / 2.0,
        (n[4].z + n[5].z) / 2.0,
    );
    let least_squares = c.k().component_mul(&c.a0());
    println!(
        "bias imucal's way {ours_imucal_way:?}, imucal {b_a:?}, six-position LS {least_squares:?}"
    );
    assert!((ours_imucal_way - b_a).amax() < 1.0, "within 1 count");
    // The least-squares bias is the mean of an axis over all six sections: it also uses the
    // four sections where that axis is nominally level, whose readings carry the hand
    // placement's tilt (and the cross-axis terms). Measured: a few counts away.
    let spread = (least_squares - b_a).amax();
    println!("six-position LS bias differs from imucal's by up to {spread:.2} counts");
    assert!(spread < 20.0);
}

#[test]
fn gravity_norm_fit_of_six_positions_is_refused() {
    let mut positions = sections();
    for p in &mut positions.items {
        p.known = None;
    }
    let err = lm::fit(&positions, Model::Gauge9, &Coefficients([0.0; COUNT])).unwrap_err();
    // Six residuals cannot fix nine unknowns: the rank error names what they cannot determine.
    let Error::RankDeficient { names, .. } = &err else {
        panic!("expected the rank error, got {err}");
    };
    assert!(!names.is_empty() && names.len() <= 9, "{names:?}");
    assert!(err.to_string().contains("cannot determine"), "{err}");
    assert!(err.is_bad_input());
    // The 6×9 Jacobian itself has rank 6 < 9.
    let start =
        accelcal::solve::data_start(&positions.readings(), &Coefficients([0.0; COUNT])).unwrap();
    let j =
        accelcal::residual::jacobian(&start, &positions.readings(), Model::Gauge9.free()).unwrap();
    assert_eq!((j.nrows(), j.ncols()), (6, 9));
    assert!(j.rank(1e-12 * j.amax()) <= 6);
}
