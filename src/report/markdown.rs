//! `report.md`: the paper's tables beside ours, in Markdown, one function per table. Every
//! number the prose quotes is read from the results document (`results.json`), so that the
//! two cannot disagree; the tables print the experiment's values at full precision.

use super::experiment::{Experiment, MethodRuns, Setup};
use super::format::{e3, fixed};
use super::paper;
use super::results::{find, results_json, rms_over_crlb};
use accelcal::coefficients::{NAMES, TABLE3};
use serde_json::Value;
use std::fmt::Write;

/// The number at JSON pointer `path` of the results (NaN when missing, which the report's
/// test catches).
fn num(r: &Value, path: &str) -> f64 {
    r.pointer(path).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// The method the paper's Table 3 reports (MCS-NAFSA): its columns go beside this one only.
pub const PAPER_TABLE3_METHOD: &str = "nafsa";

/// Why the runs of a method stopped, in words, with the counts.
fn stopped_in_words(m: &MethodRuns, r: &Value) -> String {
    let rounds = num(r, "/four_phase_settings/max_rounds");
    let joint_iterations = num(r, "/nafsa_joint_settings/g_max");
    let parts: Vec<String> = m
        .stopped_by
        .iter()
        .map(|(reason, count)| {
            let why = match (m.method.as_str(), reason.as_str()) {
                ("lm", "converged") => "converged".to_string(),
                ("nafsa-joint", "max_iterations") => {
                    format!("at the limit of {joint_iterations} iterations")
                }
                ("nafsa-joint", "stall") => "when the swarm stopped improving".to_string(),
                (_, "max_rounds") => format!("at the limit of {rounds} rounds"),
                (_, "stall") => "when a round of four phases no longer improved σ".to_string(),
                (_, "target") => "when σ fell below the target".to_string(),
                (_, other) => other.replace('_', " "),
            };
            format!("{count} {why}")
        })
        .collect();
    format!("runs ended: {}", parts.join("; "))
}

/// Table 3 for one method: truth, mean, relative error and spread; the paper's published
/// columns beside it when it is the paper's method in a paper setup.
fn table3(out: &mut String, m: &MethodRuns, with_paper: bool, r: &Value) {
    let spread = m.spread();
    let rel = m.relative_error();
    let frame = match m.frame {
        super::experiment::Frame::Table2 => "compared with the Table 2 truth",
        super::experiment::Frame::Gauge12 => "compared in gauge12",
    };
    let _ = writeln!(
        out,
        "\n**{}** ({frame}; {} runs; {})\n",
        m.method,
        m.estimates.len(),
        stopped_in_words(m, r)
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

fn table3_section(out: &mut String, e: &Experiment, r: &Value) {
    out.push_str("## Table 3: identification results\n\n");
    out.push_str(
        "The paper publishes Table 3 for MCS-NAFSA only, so its columns stand beside our NAFSA \
         runs of the paper setups and nowhere else.\n",
    );
    for setup in &e.setups {
        setup_section(out, setup, r);
    }
}

fn setup_section(out: &mut String, setup: &Setup, r: &Value) {
    let _ = writeln!(out, "\n### {}\n\n{}.", setup.title, setup.description);
    for m in &setup.methods {
        let with_paper = setup.key.starts_with("paper") && m.method == PAPER_TABLE3_METHOD;
        table3(out, m, with_paper, r);
    }
}

fn rms_table(out: &mut String, e: &Experiment) {
    out.push_str("\n| coefficient | CRLB (1σ) | NAFSA (four-phase) RMS/CRLB | LM RMS/CRLB | nafsa-joint RMS/CRLB |\n|---|---|---|---|---|\n");
    let cols: Vec<[f64; accelcal::coefficients::COUNT]> = ["nafsa", "lm", "nafsa-joint"]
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

fn rms_section(out: &mut String, e: &Experiment, r: &Value) {
    out.push_str("\n## RMS error against the Cramér–Rao bound (data-derived start, gauge12)\n");
    let _ = writeln!(
        out,
        "\nnafsa-joint settings: {} fish, Visual₀ = {} whitened units (the CRLB at a reference noise of {} g), \
         CF from {} to {}, {} iterations, try number {}.",
        num(r, "/nafsa_joint_settings/fish"),
        num(r, "/nafsa_joint_settings/visual"),
        num(r, "/nafsa_joint_settings/sigma_ref"),
        num(r, "/nafsa_joint_settings/cf/0"),
        num(r, "/nafsa_joint_settings/cf/1"),
        num(r, "/nafsa_joint_settings/g_max"),
        num(r, "/nafsa_joint_settings/try_number"),
    );
    out.push_str(
        "\nEach run's estimate is mapped into gauge12 and compared with the gauge12 truth; all \
         methods see the same noise draws.\n",
    );
    rms_table(out, e);
    let rms = |k: &str| num(r, &format!("/rms_over_crlb/honest_nafsa/{k}"));
    let nafsa = |what: &str, k: &str| num(r, &format!("/table3/honest/nafsa/{what}/{k}"));
    let _ = writeln!(
        out,
        "\n**Why the four-phase NAFSA can sit below the bound.** Its RMS error is {:.3} of the CRLB \
         on K2y and {:.3} on K2z. The Cramér–Rao bound limits unbiased estimators only, and this \
         one is biased: it starts the quadratic terms at 0 and barely leaves that start. Its K2z \
         has a mean of {} over the runs against a truth of {}, and a spread of {}, {:.4} of the \
         bound: it hardly responds to the data. An estimator that ignored the data and always \
         answered 0 would have an RMS error equal to the truth itself, {:.4} of the bound on K2z. \
         Sitting below the bound here is the mark of a search that stays at its start, not of \
         accuracy: the same runs end {:.3} times the bound on K2x and {:.3} times on Eyx, where \
         the truth is far from the start.",
        rms("K2y"),
        rms("K2z"),
        e3(nafsa("mean", "K2z")),
        e3(nafsa("truth", "K2z")),
        e3(nafsa("std", "K2z")),
        num(r, "/honest_nafsa_below_bound/std_over_crlb/K2z"),
        num(r, "/honest_nafsa_below_bound/truth_over_crlb/K2z"),
        rms("K2x"),
        rms("Eyx"),
    );
}

fn verification_tables(out: &mut String, e: &Experiment) {
    out.push_str("\n| method | mean δA x (mg) | mean δA y (mg) | mean δA z (mg) | std δA x (mg) | std δA y (mg) | std δA z (mg) | frame rotation (″) | std x, rotation removed (mg) | std y, rotation removed (mg) | std z, rotation removed (mg) | note |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let row = |out: &mut String,
               name: &str,
               mean: [f64; 3],
               std: [f64; 3],
               rotation: Option<(f64, [f64; 3])>,
               note: &str| {
        let (angle, removed) = rotation.map_or(
            ("–".to_string(), std::array::from_fn(|_| "–".to_string())),
            |(a, s)| (format!("{a:.1}"), s.map(e3)),
        );
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {angle} | {} | {} | {} | {note} |",
            e3(mean[0]),
            e3(mean[1]),
            e3(mean[2]),
            e3(std[0]),
            e3(std[1]),
            e3(std[2]),
            removed[0],
            removed[1],
            removed[2],
        );
    };
    row(
        out,
        "paper: MCS-OAFSA",
        paper::TABLE7_OAFSA_MEAN,
        paper::TABLE7_OAFSA_STD,
        None,
        "Table 7",
    );
    row(
        out,
        "paper: MCS-NAFSA",
        paper::TABLE7_NAFSA_MEAN,
        paper::TABLE7_NAFSA_STD,
        None,
        "Table 7",
    );
    let pp = &e.paper_pair;
    row(
        out,
        "paper's pair, recomputed",
        pp.stats.mean_mg.into(),
        pp.stats.std_mg.into(),
        Some((pp.rotation_arcsec, pp.rotation_removed.std_mg.into())),
        "Table 2 truth calibrated with Table 3, noise-free",
    );
    for v in &e.verified {
        let s = &v.verification;
        row(
            out,
            &format!("ours: {}", v.method),
            s.stats.mean_mg.into(),
            s.stats.std_mg.into(),
            Some((s.rotation_arcsec, s.rotation_removed.std_mg.into())),
            if v.gauge_fixed { "gauge12 frame" } else { "" },
        );
    }
}

fn position_table(out: &mut String, e: &Experiment, method: &str) {
    let Some(v) = e.verified.iter().find(|v| v.method == method) else {
        return;
    };
    let _ = writeln!(
        out,
        "\n<details><summary>Per-position values for {method} (A in m/s², δA in mg, as calibrated)</summary>\n"
    );
    out.push_str("| # | A_x^T | A_y^T | A_z^T | A_x^c | A_y^c | A_z^c | δA_x | δA_y | δA_z |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (j, p) in v.verification.positions.iter().enumerate() {
        let cells: Vec<String> = p.row().iter().map(|x| fixed(*x, 6)).collect();
        let _ = writeln!(out, "| {} | {} |", j + 1, cells.join(" | "));
    }
    out.push_str("\n</details>\n");
}

fn verification_section(out: &mut String, e: &Experiment, r: &Value) {
    out.push_str("\n## Tables 5–7: 24-position verification on fresh data\n");
    out.push_str(
        "\nCalibrations: conventional = turntable least squares (paper15) on run 0's data; OAFSA \
         and NAFSA = the Monte Carlo means of the paper setup with noise; LM = gauge12 on run \
         0's data. Verification data: a fresh 24-position set with the same noise. Every method \
         is shown as calibrated (the paper's procedure) and after removing the rotation between \
         its frame and the known one (Wahba's problem), which a gravity-only calibration cannot \
         determine.\n",
    );
    verification_tables(out, e);
    let _ = writeln!(
        out,
        "\nLM's frame is gauge12's, {:.1}″ from the turntable's: as calibrated its x error has a \
         spread of {} mg, after removing that rotation {} mg, like the other methods. The \
         paper's Table 6 lists errors of a few thousandths of a milligram for its NAFSA estimate, but applying \
         its own Table 3 estimate to noise-free outputs of its own Table 2 truth gives the \
         \"paper's pair\" row, several times larger, so Table 6 cannot have come from the Table \
         3 coefficients alone. On noisy data the noise sets a floor of {} mg per axis, far above \
         every error the paper's Tables 5–7 list.",
        num(r, "/table7/lm/rotation_arcsec"),
        e3(num(r, "/table7/lm/std_mg/0")),
        e3(num(r, "/table7/lm/rotation_removed/std_mg/0")),
        num(r, "/noise_floor_mg"),
    );
    for m in ["conventional", "oafsa", "nafsa", "lm"] {
        position_table(out, e, m);
    }
    let _ = writeln!(
        out,
        "\n![Figure 7](figure7_x_errors.svg)\n![Figure 8](figure8_y_errors.svg)\n![Figure 9](figure9_z_errors.svg)\n\n\
         **Figures 7–9.** The x, y and z errors δA at each of the {} verification positions, per \
         calibration, as calibrated. LM's curve carries its gauge12 frame rotation; the others \
         overlap within the noise.",
        num(r, "/positions"),
    );
}

fn figures_section(out: &mut String, e: &Experiment, r: &Value) {
    let runs = num(r, "/runs");
    let noise = num(r, "/noise_g");
    let setup = format!(
        "in each of the {runs} Monte Carlo runs of the paper setup with noise (every category \
         started at the Table 2 truth, fresh {noise} g noise per run), one panel per \
         coefficient, plotted as values like the paper's figures; the dashed line is the truth"
    );
    out.push_str("\n## Figures 1–5\n");
    for (n, file, what, note) in [
        (
            1,
            "figure1_scale.svg",
            "The scale factors Kx, Ky, Kz identified by MCS-NAFSA",
            "",
        ),
        (2, "figure2_bias.svg", "The biases A0x, A0y, A0z", ""),
        (
            3,
            "figure3_misalignment.svg",
            "The six misalignments",
            " Three combinations of them are rotations the data cannot see, so each panel \
             shows how far the search wanders from its start along them.",
        ),
        (
            4,
            "figure4_quadratic.svg",
            "The quadratic coefficients K2x, K2y, K2z",
            " They are not identifiable from 24 positions at this noise (see below), which is why \
             K2x and K2y scatter far beyond their own size.",
        ),
    ] {
        let _ = writeln!(
            out,
            "\n![Figure {n}]({file})\n\n**Figure {n}.** {what} {setup}.{note}"
        );
    }
    let t = |m: &str, what: &str| num(r, &format!("/figure5/{m}/{what}"));
    let reinit: Vec<String> = e
        .figure5
        .iter()
        .find(|t| t.method == "oafsa")
        .map_or(Vec::new(), |t| {
            t.reinit.iter().map(|i| i.to_string()).collect()
        });
    let _ = writeln!(
        out,
        "\n![Figure 5](figure5_indicator.svg)\n\n**Figure 5.** The indicator σ in the scale-factor \
         phase of run 0 (paper setup with noise, started at the truth), one panel per swarm, run \
         for Table 1's {} iterations with the stall rule off so that every curve reaches them: \
         the best σ found so far (solid, it can only fall) and the swarm's mean σ at each \
         iteration (dashed, the swarm's behaviour). The black dashed line marks where the \
         default rule ({} iterations without improvement) stops the phase. SAFSA's best \
         improves for the last time before that rule fires at iteration {} ({} g²), and the \
         rule stops it at iteration {}; run on, it reaches {} g² by iteration {}. OAFSA \
         re-initializes its swarm at iteration {}, where its mean jumps back up. At the last \
         iteration the swarm's mean σ is {:.1} times its best for SAFSA, {:.1} times for OAFSA \
         and {:.1} times for NAFSA. The paper's Figure 5 shows SAFSA settling at {} in units \
         it does not state.",
        num(r, "/four_phase_settings/g_max"),
        num(r, "/four_phase_settings/patience"),
        t("safsa", "levels_off_at"),
        e3(t("safsa", "level_sigma")),
        t("safsa", "stops_at"),
        e3(t("safsa", "best_sigma_last")),
        num(r, "/four_phase_settings/g_max"),
        if reinit.is_empty() {
            "none".to_string()
        } else {
            reinit.join(", ")
        },
        t("safsa", "mean_over_best_last"),
        t("oafsa", "mean_over_best_last"),
        t("nafsa", "mean_over_best_last"),
        num(r, "/paper/figure5_safsa_plateau"),
    );
}

fn identifiability(out: &mut String, r: &Value) {
    out.push_str("\n## Identifiability: what gravity alone can tell\n\n");
    let _ = writeln!(
        out,
        "* The gravity-norm cost sees only |Â|, so rotating the calibrated frame changes \
         nothing: three combinations of the six misalignments are unobservable (about x: Eyx \
         with −Ezx; about y: Exy with −Ezy; about z: Exz with −Eyz). With all fifteen coefficients free the \
         scaled Jacobian's singular-value ratio is {}: only the tiny quadratic terms break the \
         symmetry, and the CRLB of the misalignments in paper15 is {}–{} rad, against values \
         of about 1e-4 rad.",
        e3(num(r, "/crlb/paper15_singular_value_ratio")),
        e3(num(r, "/identifiability/paper15_misalignment_crlb_rad/0")),
        e3(num(r, "/identifiability/paper15_misalignment_crlb_rad/1")),
    );
    let _ = writeln!(
        out,
        "* accelcal therefore fixes the gauge (gauge12: Eyz = Ezy = Ezx = 0). Table 2's truth \
         lies {:.1}″ from that frame.",
        num(r, "/gauge_rotation_arcsec")
    );
    let _ = writeln!(
        out,
        "* The quadratic terms are observable in principle, but at {} g noise their 1σ bound is \
         {:.0}–{:.0} times their size (gauge12; paper15: {:.0}–{:.0} times). No method can \
         identify K2 from these {} positions: the paper's small relative errors on K2 reflect a \
         search that starts at the truth and barely moves, not information in the data.",
        num(r, "/noise_g"),
        num(r, "/identifiability/k2_crlb_over_value_gauge12/0"),
        num(r, "/identifiability/k2_crlb_over_value_gauge12/1"),
        num(r, "/identifiability/k2_crlb_over_value_paper15/0"),
        num(r, "/identifiability/k2_crlb_over_value_paper15/1"),
        num(r, "/positions"),
    );
    let worst = r
        .pointer("/rms_over_crlb/honest_nafsa")
        .and_then(Value::as_object)
        .map_or(f64::NAN, |m| {
            m.values()
                .filter_map(Value::as_f64)
                .fold(f64::NEG_INFINITY, f64::max)
        });
    let _ = writeln!(
        out,
        "* What this means for the paper's claims: its small errors come from starting every \
         category at the truth. From a data-derived start the paper-faithful NAFSA ends up to \
         {worst:.3} times the CRLB, while Levenberg–Marquardt reaches the bound with {:.2} \
         evaluations per run on average ({}–{}), and the joint whitened swarm comes close to it \
         with {:.0} per run.",
        num(r, "/cost/honest~1lm/evaluations_per_run"),
        num(r, "/cost/honest~1lm/evaluations_min"),
        num(r, "/cost/honest~1lm/evaluations_max"),
        num(r, "/cost/honest~1nafsa-joint/evaluations_per_run"),
    );
}

fn navigation_section(out: &mut String, e: &Experiment, r: &Value) {
    out.push_str("\n## Table 8: 24-hour static navigation\n\n");
    let th = |k: &str| num(r, &format!("/navigation_theory/{k}"));
    let _ = writeln!(
        out,
        "Settings: {} h at {} Hz, at {:.2}° N {:.2}° E, level with heading {}° (body x north, y \
         east, z down); gyro bias {}, {} and {} °/h on the body x, y and z axes, that is {} °/h north, {} °/h east \
         and {} °/h down, and angle random walk {} °/√h (seed {}); navigation starts from the \
         true attitude. The true accelerometer is Table 2's model; the navigator applies each \
         calibration's inverse.\n",
        th("hours"),
        th("rate_hz"),
        th("latitude_deg"),
        th("longitude_deg"),
        fixed(th("heading_deg"), 1),
        fixed(th("gyro_bias_body_deg_h/0"), 4),
        fixed(th("gyro_bias_body_deg_h/1"), 4),
        fixed(th("gyro_bias_body_deg_h/2"), 4),
        fixed(th("gyro_bias_ned_deg_h/0"), 4),
        fixed(th("gyro_bias_ned_deg_h/1"), 4),
        fixed(th("gyro_bias_ned_deg_h/2"), 4),
        fixed(th("gyro_arw_deg_sqrt_h"), 4),
        num(r, "/seed"),
    );
    out.push_str("| calibration | paper: 24-h error (nmi) | ours: 24-h error (nmi) | ours: max (nmi) | at (h) | ours, gauge12 frame not rotated back by Q (nmi) |\n|---|---|---|---|---|---|\n");
    for n in &e.navigated {
        let paper = paper::TABLE8
            .iter()
            .find(|(m, _)| *m == n.method)
            .map_or("–".to_string(), |(_, v)| format!("{v:.4}"));
        let _ = writeln!(
            out,
            "| {} | {} | {:.4} | {:.4} | {:.2} | {} |",
            n.method,
            paper,
            n.final_error_nmi,
            n.max_error.0,
            n.max_error.1 / 3600.0,
            n.uncorrected_final_nmi
                .map_or("–".to_string(), |v| format!("{v:.4}"))
        );
    }
    let t8 = |m: &str, k: &str| num(r, &format!("/table8/{m}/{k}"));
    let _ = writeln!(
        out,
        "\n**What the 24-hour endpoint shows, from the error equations.** At rest the gyro drift \
         dominates the position error. Its component along Earth's polar axis, ε_N cos L − ε_D \
         sin L, grows the error secularly (a·cos L·ε·t, {:.2} nmi in {} h for {} °/h): here, at \
         {:.2}° N, the north and down drifts nearly cancel about that axis, leaving {} °/h and a \
         secular part of only {:.3} nmi. The component perpendicular to the polar axis, {:.4} \
         °/h, drives the Earth-rate oscillation, whose period is the sidereal day ({:.2} h): it \
         makes the peak of {:.4} nmi at {:.2} h in Figure 10 and has nearly returned to zero \
         after {} h, where the error is {:.4} nmi. The 24-hour endpoint therefore samples that \
         oscillation near its zero: it shows neither its size nor the secular growth that \
         another heading, latitude or split of the drift would give, so by itself it is a poor \
         measure of either the gyros or the accelerometers. The accelerometer errors enter \
         through the {:.1}-minute Schuler oscillation, of amplitude 2R∇/g for a residual bias ∇. \
         The lower panel of Figure 10 draws what each calibration adds to the error of perfect \
         accelerometers: at most {:.1} m over the day, so the paper's Table 8 spread of {:.4} \
         nmi between calibrations cannot come from the accelerometer calibration; it reflects \
         different gyro or alignment conditions. A gauge-fixed calibration (LM, gauge12) lives \
         in a frame rotated by Q from the body; left uncorrected, that rotation acts as a tilt \
         and heading error and ends at {:.4} nmi (dashed in Figure 10). On a real system Q is \
         the accelerometer-to-gyro misalignment that a gyro calibration or the initial \
         alignment absorbs.",
        th("polar_secular_per_0_01_deg_h_nmi"),
        th("hours"),
        0.01,
        th("latitude_deg"),
        e3(th("polar_drift_deg_h")),
        th("polar_secular_nmi"),
        th("perpendicular_drift_deg_h"),
        th("earth_rate_period_h"),
        t8("perfect", "max_error_nmi"),
        t8("perfect", "max_error_time_h"),
        th("hours"),
        t8("perfect", "final_error_nmi"),
        th("schuler_period_min"),
        num(r, "/table8_largest_difference_from_perfect_m"),
        num(r, "/paper/table8_spread_nmi"),
        t8("lm", "uncorrected_final_error_nmi"),
    );
    out.push_str(
        "\n![Figure 10](figure10_navigation.svg)\n\n**Figure 10.** Top: the position error of the \
         static test with each calibration, with perfect accelerometers (black, dashed) and with \
         LM's calibration left in its gauge12 frame (dashed); the calibrated curves lie on top of \
         the perfect one. Bottom: the distance between each calibration's error and that of \
         perfect accelerometers, in metres, which is what the accelerometer calibration \
         controls.\n",
    );
}

fn cost_table(out: &mut String, e: &Experiment) {
    out.push_str(
        "\n| setup / method | evaluations per run: mean | min | max | wall time of all runs (s) |\n|---|---|---|---|---|\n",
    );
    for s in &e.setups {
        for m in &s.methods {
            let _ = writeln!(
                out,
                "| {} / {} | {:.2} | {} | {} | {:.2} |",
                s.title,
                m.method,
                m.evaluations_per_run(),
                m.evaluations.iter().min().unwrap_or(&0),
                m.evaluations.iter().max().unwrap_or(&0),
                m.seconds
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
    let r = results_json(e);
    let mut out = String::new();
    out.push_str("# accelcal reproduction of Gao, Guan & Wang (2015), MCS-NAFSA\n\n");
    let _ = writeln!(
        out,
        "Seed {}, {} Monte Carlo runs per setup and method, the {}-position schedule, white \
         noise of {} g per axis on each position mean, g = {} m/s². Every number below is \
         computed by this run (`results.json` holds them all); the paper's values are printed \
         beside ours where the paper publishes them. Units: K in pulse/g, K2 in pulse/g², A0 in \
         g, E in rad.\n",
        num(&r, "/seed"),
        num(&r, "/runs"),
        num(&r, "/positions"),
        num(&r, "/noise_g"),
        num(&r, "/g_local"),
    );
    let _ = writeln!(
        out,
        "Three setups: the **paper setup** starts every category at the Table 2 presets, which \
         are the truth, once on noise-free and once on noisy data; the **data-derived start** \
         begins where the data alone point, as a user without a turntable must. The four-phase \
         swarms use Table 1's settings ({} fish, {} iterations per phase, at most {} rounds of \
         four phases).\n",
        num(&r, "/four_phase_settings/fish"),
        num(&r, "/four_phase_settings/g_max"),
        num(&r, "/four_phase_settings/max_rounds"),
    );
    table3_section(&mut out, e, &r);
    rms_section(&mut out, e, &r);
    identifiability(&mut out, &r);
    figures_section(&mut out, e, &r);
    verification_section(&mut out, e, &r);
    navigation_section(&mut out, e, &r);
    out.push_str("\n## Cost\n");
    cost_table(&mut out, e);
    out
}
