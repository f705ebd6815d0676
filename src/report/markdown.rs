//! `report.md`: the paper's tables beside ours, in Markdown, one function per table.

use super::experiment::{Experiment, Frame, MethodRuns};
use super::paper;
use super::results::{find, rms_over_crlb};
use accelcal::coefficients::{COUNT, NAMES, TABLE2, TABLE3};
use std::fmt::Write;

fn e3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "–".into()
    }
}

/// Table 3 for one method: preset, mean, relative error and spread; the paper's columns
/// beside when the setup is the paper's.
fn table3(out: &mut String, m: &MethodRuns, with_paper: bool) {
    let spread = m.spread();
    let rel = m.relative_error();
    let _ = writeln!(
        out,
        "\n**{}** (compared in the {} frame; {} runs; stopped by {:?})\n",
        m.method,
        m.frame.name(),
        m.estimates.len(),
        m.stopped_by
    );
    if with_paper {
        out.push_str("| coefficient | preset (truth) | paper: identified | paper: rel. error | paper: std | ours: mean | ours: rel. error | ours: std |\n|---|---|---|---|---|---|---|---|\n");
    } else {
        out.push_str("| coefficient | truth | mean | rel. error | std over runs | RMS error |\n|---|---|---|---|---|---|\n");
    }
    let rms = m.rms_error();
    for &k in &m.compared {
        if with_paper {
            let _ = writeln!(
                out,
                "| {} | {:.9e} | {:.9e} | {} | {} | {:.9e} | {} | {} |",
                NAMES[k],
                m.truth.0[k],
                TABLE3.0[k],
                e3(paper::TABLE3_RELATIVE_ERROR[k]),
                e3(paper::TABLE3_STD[k]),
                spread.mean.0[k],
                e3(rel[k]),
                e3(spread.std[k])
            );
        } else {
            let _ = writeln!(
                out,
                "| {} | {:.9e} | {:.9e} | {} | {} | {} |",
                NAMES[k],
                m.truth.0[k],
                spread.mean.0[k],
                e3(rel[k]),
                e3(spread.std[k]),
                e3(rms[k])
            );
        }
    }
}

fn rms_table(out: &mut String, e: &Experiment) {
    out.push_str("\n| coefficient | CRLB (1σ) | NAFSA (four-phase) RMS/CRLB | LM RMS/CRLB | nafsa-joint RMS/CRLB |\n|---|---|---|---|---|\n");
    let cols: Vec<[f64; COUNT]> = ["nafsa", "lm", "nafsa-joint"]
        .iter()
        .map(|m| rms_over_crlb(e, find(e, "honest", m)))
        .collect();
    for &k in accelcal::Model::Gauge12.free() {
        let _ = writeln!(
            out,
            "| {} | {} | {:.3} | {:.3} | {:.3} |",
            NAMES[k],
            e3(e.crlb_gauge12[k].unwrap_or(f64::NAN)),
            cols[0][k],
            cols[1][k],
            cols[2][k]
        );
    }
}

fn verification_tables(out: &mut String, e: &Experiment) {
    out.push_str("\n| method | mean δA x | mean δA y | mean δA z | std δA x | std δA y | std δA z | note |\n|---|---|---|---|---|---|---|---|\n");
    let row = |out: &mut String, name: &str, mean: [f64; 3], std: [f64; 3], note: &str| {
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {note} |",
            e3(mean[0]),
            e3(mean[1]),
            e3(mean[2]),
            e3(std[0]),
            e3(std[1]),
            e3(std[2])
        );
    };
    row(
        out,
        "paper: MCS-OAFSA",
        paper::TABLE7_OAFSA_MEAN,
        paper::TABLE7_OAFSA_STD,
        "Table 7",
    );
    row(
        out,
        "paper: MCS-NAFSA",
        paper::TABLE7_NAFSA_MEAN,
        paper::TABLE7_NAFSA_STD,
        "Table 7",
    );
    let pp = &e.paper_pair.stats;
    row(
        out,
        "paper's pair, recomputed",
        pp.mean_mg.into(),
        pp.std_mg.into(),
        "Table 2 truth calibrated with Table 3, noise-free",
    );
    for v in &e.verified {
        let s = &v.verification.stats;
        let note = if v.verification.aligned {
            format!(
                "aligned: frame rotation {:.1}″ removed (Wahba)",
                v.verification.rotation_arcsec
            )
        } else {
            String::new()
        };
        row(
            out,
            &format!("ours: {}", v.method),
            s.mean_mg.into(),
            s.std_mg.into(),
            &note,
        );
    }
}

fn position_table(out: &mut String, e: &Experiment, method: &str) {
    let Some(v) = e.verified.iter().find(|v| v.method == method) else {
        return;
    };
    let _ = writeln!(
        out,
        "\n<details><summary>Per-position values for {method} (m/s², mg)</summary>\n"
    );
    out.push_str("| # | A_x^T | A_y^T | A_z^T | A_x^c | A_y^c | A_z^c | δA_x | δA_y | δA_z |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (j, p) in v.verification.positions.iter().enumerate() {
        let cells: Vec<String> = p.row().iter().map(|x| format!("{x:.6}")).collect();
        let _ = writeln!(out, "| {} | {} |", j + 1, cells.join(" | "));
    }
    out.push_str("\n</details>\n");
}

fn cost_table(out: &mut String, e: &Experiment) {
    out.push_str(
        "\n| setup / method | evaluations per run | wall time of all runs (s) |\n|---|---|---|\n",
    );
    for s in &e.setups {
        for m in &s.methods {
            let per_run = m.evaluations_per_run();
            let _ = writeln!(
                out,
                "| {} / {} | {:.0} | {:.2} |",
                s.key, m.method, per_run, m.seconds
            );
        }
    }
    out.push_str(
        "\nWall times vary from run to run and machine to machine; they are also in `timing.json` \
         (not in `results.json`, which is byte-identical for the same seed).\n",
    );
}

/// The whole report.
pub fn report(e: &Experiment) -> String {
    let mut out = String::new();
    let s = &e.settings;
    let _ = writeln!(
        out,
        "# accelcal reproduction of Gao, Guan & Wang (2015), MCS-NAFSA\n"
    );
    let _ = writeln!(
        out,
        "Seed {}, {} Monte Carlo runs per setup and method, 24-position schedule, noise {} g per axis on each position mean, g = {} m/s². \
         Every number below is computed by this run (`results.json` holds them all); the paper's values are printed beside ours. \
         Coefficient units: K and K2 in pulse/g and pulse/g², A0 in g, E in rad (SPEC §1; the paper's unit labels are wrong).\n",
        s.seed,
        s.runs,
        s.noise_g,
        super::experiment::G_LOCAL
    );
    out.push_str("## Table 3: identification results\n");
    for setup in &e.setups {
        let _ = writeln!(out, "\n### {}\n\n{}.", setup.key, setup.description);
        for m in &setup.methods {
            table3(
                &mut out,
                m,
                setup.key.starts_with("paper") && m.frame == Frame::Table2,
            );
        }
    }
    out.push_str("\n## RMS error against the Cramér–Rao bound (honest setup, gauge12)\n");
    let j = accelcal::strategy::joint::JointConfig::default();
    let _ = writeln!(
        out,
        "\nnafsa-joint settings: {} fish, Visual₀ = {} whitened units (CRLB at σ_ref = {} g), CF ∈ [{}, {}], {} iterations, try_number {}.",
        j.fish, j.visual, j.sigma_ref, j.cf.0, j.cf.1, j.g_max, j.try_number
    );
    out.push_str("\nEach run's estimate is mapped into gauge12 and compared with the gauge12 truth; all methods see the same noise draws.\n");
    rms_table(&mut out, e);
    identifiability(&mut out, e);
    out.push_str("\n## Figures 1–5\n\n![Figure 1](figure1_scale.svg)\n![Figure 2](figure2_bias.svg)\n![Figure 3](figure3_misalignment.svg)\n![Figure 4](figure4_quadratic.svg)\n![Figure 5](figure5_indicator.svg)\n");
    let _ = writeln!(
        out,
        "\nFigure 5's SAFSA levels off at {:.3e} g² after {} iterations (the paper: {} in its own, unstated units).",
        e.figure5
            .iter()
            .find(|t| t.method == "safsa")
            .and_then(|t| t.rows.last())
            .map_or(f64::NAN, |r| r.1),
        e.figure5
            .iter()
            .find(|t| t.method == "safsa")
            .map_or(0, |t| t.rows.len().saturating_sub(1)),
        paper::FIGURE5_SAFSA_PLATEAU
    );
    out.push_str("\n## Tables 5–7: 24-position verification on fresh data\n");
    out.push_str("\nCalibrations: conventional = turntable least squares (paper15) on run 0's data; OAFSA and NAFSA = MCS means of the paper setup with noise; LM = gauge12 on run 0's data, verified after removing its frame rotation. Verification data: a fresh 24-position set with the same noise.\n");
    verification_tables(&mut out, e);
    out.push_str("\nThe paper's Table 6 lists errors of about ±0.002 mg for its NAFSA estimate; applying its own Table 3 estimate to noise-free outputs of its own Table 2 truth gives the \"paper's pair\" row, whose errors are several times larger than Table 6 claims, so Table 6 cannot have come from the Table 3 coefficients without other changes. On noisy data the 1e-5 g noise alone sets a floor of 0.01 mg per axis, far above every error in Tables 5–7.\n");
    for m in ["conventional", "oafsa", "nafsa", "lm"] {
        position_table(&mut out, e, m);
    }
    out.push_str("\n![Figure 7](figure7_x_errors.svg)\n![Figure 8](figure8_y_errors.svg)\n![Figure 9](figure9_z_errors.svg)\n");
    navigation_table(&mut out, e);
    out.push_str("\n## Cost\n");
    cost_table(&mut out, e);
    out
}

fn identifiability(out: &mut String, e: &Experiment) {
    out.push_str("\n## Identifiability: what gravity alone can tell\n\n");
    let k2 = |k: usize| e.crlb_paper15[k].unwrap_or(f64::NAN) / TABLE2.0[k].abs();
    let _ = writeln!(
        out,
        "* The gravity-norm cost sees only |Â|, so rotating the calibrated frame changes nothing: three combinations of the six \
         misalignments are unobservable (about x: Eyx with −Ezx; about y: Exy with −Ezy; about z: Exz with −Eyz). With all 15 free \
         the scaled Jacobian's singular-value ratio is {:.1e}: only the tiny quadratic terms break the symmetry, and the CRLB of the \
         misalignments in paper15 is {}–{} rad, against values of 1e-4 rad.",
        e.paper15_ratio,
        e3((6..12)
            .filter_map(|k| e.crlb_paper15[k])
            .fold(f64::INFINITY, f64::min)),
        e3((6..12)
            .filter_map(|k| e.crlb_paper15[k])
            .fold(0.0, f64::max)),
    );
    let _ = writeln!(
        out,
        "* accelcal therefore fixes the gauge (gauge12: Eyz = Ezy = Ezx = 0). Table 2's truth lies {:.1}″ from that frame.",
        e.gauge_rotation_arcsec
    );
    let g = |k: usize| e.crlb_gauge12[k].unwrap_or(f64::NAN) / TABLE2.0[k].abs();
    let _ = writeln!(
        out,
        "* The quadratic terms are observable in principle, but at 1e-5 g noise their 1σ bound is {:.0}–{:.0}× their size \
         (gauge12; paper15: {:.0}–{:.0}×). No method can identify K2 from these 24 positions: the paper's 2–3 % relative errors on \
         K2 reflect a search that starts at the truth and barely moves, not information in the data.",
        (12..15).map(g).fold(f64::INFINITY, f64::min),
        (12..15).map(g).fold(0.0, f64::max),
        (12..15).map(k2).fold(f64::INFINITY, f64::min),
        (12..15).map(k2).fold(0.0, f64::max),
    );
    let honest = find(e, "honest", "nafsa");
    let worst = rms_over_crlb(e, honest)
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let _ = writeln!(
        out,
        "* What this means for the paper's claims: its small errors come from starting every category at the truth. From a \
         data-derived start the paper-faithful NAFSA ends up to {worst:.1}× the CRLB, while Levenberg–Marquardt reaches the bound \
         in {} evaluations and the joint whitened swarm comes close to it.",
        find(e, "honest", "lm")
            .evaluations
            .first()
            .copied()
            .unwrap_or(0)
    );
}

fn navigation_table(out: &mut String, e: &Experiment) {
    out.push_str("\n## Table 8: 24-hour static navigation\n\n");
    let _ = writeln!(
        out,
        "Settings: {}. The true accelerometer is Table 2's model; the navigator applies each calibration's inverse.\n",
        e.navigation_settings
    );
    out.push_str("| calibration | paper: 24-h error (nmi) | ours: 24-h error (nmi) | ours: max (nmi) at (h) | gauge12 without rotating back by Q (nmi) |\n|---|---|---|---|---|\n");
    for n in &e.navigated {
        let paper = paper::TABLE8
            .iter()
            .find(|(m, _)| *m == n.method)
            .map_or("–".to_string(), |(_, v)| format!("{v:.4}"));
        let _ = writeln!(
            out,
            "| {} | {} | {:.4} | {:.4} at {:.2} | {} |",
            n.method,
            paper,
            n.final_error_nmi,
            n.max_error.0,
            n.max_error.1 / 3600.0,
            n.uncorrected_final_nmi
                .map_or("–".to_string(), |v| format!("{v:.4}"))
        );
    }
    let perfect = e
        .navigated
        .iter()
        .find(|n| n.method == "perfect")
        .map_or(f64::NAN, |n| n.final_error_nmi);
    let spread = e
        .navigated
        .iter()
        .filter(|n| n.method != "perfect")
        .map(|n| (n.final_error_nmi - perfect).abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        out,
        "\nWhat drives a static 24-hour error: at rest, the gyro drift dominates. A drift ε about the polar axis grows the error \
         secularly (R·cos L·ε·t, about 10 nmi per day for 0.01 °/h at this latitude), an east drift swings it through the 24-hour \
         Earth-rate oscillation, and the accelerometer errors enter only through the 84-minute Schuler oscillation, whose amplitude is \
         2R∇/g (128 m for 1e-5 g). Every calibration here differs from ideal accelerometers by at most {spread:.4} nmi after 24 h, so \
         the 0.2–0.3 nmi differences of the paper's Table 8 cannot come from the accelerometer calibration; they reflect different \
         gyro or alignment conditions. A gauge-fixed calibration (LM, gauge12) lives in a frame rotated by Q from the body; left \
         uncorrected, that rotation acts as a tilt and heading error and costs the last column. On a real system Q is the \
         accelerometer-to-gyro misalignment that a gyro calibration or the initial alignment absorbs.\n\n![Figure 10](figure10_navigation.svg)"
    );
}
