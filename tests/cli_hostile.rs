//! Issue 22's reproductions outside `record`: no command turns a user's files or text against
//! them. Every input (the gyroscope's log too) is protected from every output (the derived
//! `NAME-gyro.svg` too); streams that never end are refused instead of read until memory runs
//! out; units cannot carry code; `apply` writes under the input's own names; the noise file
//! of `navigate` is read without silent choices; outputs get the umask's mode.

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{IMU0, accelcal, stderr, stdout};

/// Asserts a usage or input error (exit 2) whose message contains every one of `words`.
fn refused(o: &Output, words: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        !e.contains("panicked") && !e.contains("stack backtrace"),
        "{e}"
    );
    for w in words {
        assert!(e.contains(w), "'{w}' not in: {e}");
    }
}

/// Issue 22 (r04, r05): the --gyro-log file is an input, so --out or --plot onto it is
/// refused even with --force; the gyroscope's plot NAME-gyro.svg is checked with the other
/// outputs before any work, and is never the input.
#[test]
fn the_gyroscope_log_and_the_gyroscope_plot_follow_the_output_rule() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::split_imu0(d);
    let gyr = fs::read(d.join("gyr.txt")).unwrap();
    let base: Vec<&str> = "calibrate acc.txt --gyro-log gyr.txt --unit m/s^2"
        .split(' ')
        .collect();
    for extra in [
        &["--out", "gyr.txt"][..],
        &["--out", "gyr.txt", "--force"],
        &["--out", "c.json", "--plot", "gyr.txt", "--force"],
    ] {
        let o = accelcal(d, &[&base[..], extra].concat());
        refused(&o, &["gyr.txt: is also the input gyr.txt"]);
        assert!(!stderr(&o).contains("use --force"), "{}", stderr(&o));
        assert_eq!(fs::read(d.join("gyr.txt")).unwrap(), gyr);
    }
    fs::copy(IMU0, d.join("q-gyro.svg")).unwrap();
    let imu = ["--rate", "100", "--unit", "m/s^2", "--g", "9.81"];
    let o = accelcal(
        d,
        &[
            &[
                "calibrate",
                "q-gyro.svg",
                "--out",
                "q.json",
                "--plot",
                "q.svg",
                "--force",
            ][..],
            &imu,
        ]
        .concat(),
    );
    refused(&o, &["q-gyro.svg: is also the input"]);
    assert_eq!(
        fs::read(d.join("q-gyro.svg")).unwrap(),
        fs::read(IMU0).unwrap()
    );
    fs::write(d.join("r-gyro.svg"), "old").unwrap();
    let o = accelcal(
        d,
        &[
            &["calibrate", IMU0, "--out", "r.json", "--plot", "r.svg"][..],
            &imu,
        ]
        .concat(),
    );
    refused(&o, &["r-gyro.svg: already exists"]);
    assert!(!d.join("r.json").exists() && !d.join("r.svg").exists());
    let o = accelcal(
        d,
        &[
            &["calibrate", IMU0, "--out", "ok.json", "--plot", "ok.svg"][..],
            &imu,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        fs::read_to_string(d.join("ok-gyro.svg"))
            .unwrap()
            .starts_with("<svg")
    );
}

/// The CSV rows of `text` (a header, then rows of numbers).
fn rows(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Issue 22 (r13): `apply` calibrates in place under the input's own column names, the time
/// first; a calibration without a gyroscope passes the gyroscope's columns through raw and
/// says so.
#[test]
fn apply_calibrates_in_place_under_the_inputs_names() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let imu = ["--rate", "100", "--unit", "m/s^2", "--g", "9.81"];
    for (out, extra) in [("cal.json", &[][..]), ("acc.json", &["--no-gyro"][..])] {
        let o = accelcal(
            d,
            &[&["calibrate", IMU0, "--out", out][..], &imu, extra].concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let mut mine = String::from("acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z,time\n");
    let raw = fs::read_to_string(IMU0).unwrap();
    for (i, l) in raw.lines().enumerate() {
        mine += &format!(
            "{},{:.2}\n",
            l.split_whitespace().collect::<Vec<_>>().join(","),
            i as f64 / 100.0
        );
    }
    fs::write(d.join("mine.csv"), &mine).unwrap();
    let o = accelcal(d, &["apply", "cal.json", "mine.csv", "--out", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, got) = rows(&stdout(&o));
    assert_eq!(
        header,
        [
            "time", "acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"
        ]
    );
    // The same readings under the default names give the same numbers.
    let o = accelcal(
        d,
        &["apply", "cal.json", IMU0, "--rate", "100", "--out", "-"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, want) = rows(&stdout(&o));
    assert_eq!(header, ["t", "ax", "ay", "az", "wx", "wy", "wz"]);
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want).take(500) {
        assert_eq!(&g[1..], &w[1..]);
    }
    // imu0 starts at rest: |calibrated a| is the g it was calibrated with.
    let norm = (got[0][1].powi(2) + got[0][2].powi(2) + got[0][3].powi(2)).sqrt();
    assert!((norm - 9.81).abs() < 0.05, "|a| = {norm}");
    let o = accelcal(d, &["apply", "acc.json", "mine.csv", "--out", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the columns gyro_x, gyro_y, gyro_z pass through raw"),
        "{}",
        stderr(&o)
    );
    let (_, acc_only) = rows(&stdout(&o));
    let first_raw: Vec<f64> = raw
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(&acc_only[0][4..], &first_raw[3..]);
}

/// Issue 22 (r14): navigate --noise refuses a key given twice and a key under two IMUs, reads
/// a file with a byte-order mark, and names the IMU of a nested file.
#[test]
fn the_noise_file_is_read_without_silent_choices() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let key = "gyroscope_noise_density";
    let nav = |file: &str| accelcal(d, &["navigate", "--noise", file, "--hours", "0.1"]);
    fs::write(
        d.join("dup.yaml"),
        format!("{key}: 1.0e-4\n{key}: 5.0e-3\n"),
    )
    .unwrap();
    refused(
        &nav("dup.yaml"),
        &["dup.yaml:2", "given twice (lines 1 and 2)"],
    );
    fs::write(
        d.join("two.yaml"),
        format!("imu0:\n  {key}: 1.0e-4\nimu1:\n  {key}: 9.0e-3\n"),
    )
    .unwrap();
    refused(
        &nav("two.yaml"),
        &["2 IMUs", "imu0 (line 2), imu1 (line 4)"],
    );
    fs::write(d.join("bom.yaml"), format!("\u{feff}{key}: 1.0e-4\n")).unwrap();
    let o = nav("bom.yaml");
    assert!(o.status.success(), "{}", stderr(&o));
    fs::write(d.join("one.yaml"), format!("imu0:\n  {key}: 2.0e-4\n")).unwrap();
    let o = nav("one.yaml");
    assert!(o.status.success(), "{}", stderr(&o));
    // 2e-4 rad/s/√Hz is 2e-4 · 180/π · 60 °/√h.
    let arw = 2.0e-4 * 180.0 / std::f64::consts::PI * 60.0;
    let e = stderr(&o);
    assert!(
        e.contains("IMU 'imu0'") && e.contains(&format!("{arw:.6} °/√h")),
        "{e}"
    );
}

/// Issue 22 (r17): calibrate and noise refuse a character device (a copy of /dev/zero, a
/// serial port) and a FIFO with a pointer to `record`, instead of reading without end.
#[test]
fn streams_that_cannot_end_are_refused_with_a_pointer_to_record() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ok = Command::new("mkfifo")
        .arg(d.join("fifo"))
        .status()
        .unwrap()
        .success();
    assert!(ok);
    let mut inputs = vec!["fifo"];
    if common::device(&d.join("zero"), 5) {
        inputs.push("zero");
    }
    for input in inputs {
        let o = accelcal(d, &["calibrate", input, "--out", "c.json"]);
        refused(&o, &[input, "accelcal record"]);
        let o = accelcal(d, &["noise", input, "--unit", "g", "--out", "n.yaml"]);
        refused(&o, &[input, "accelcal record"]);
    }
}

/// A copy of `cal.json` (calibrated from imu0) with `edit` applied, written as `name`.
fn edited(d: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) {
    let mut v: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("cal.json")).unwrap()).unwrap();
    edit(&mut v);
    fs::write(d.join(name), serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// Issue 22 (r11's input side, r18): a unit is letters, digits, '/' and '^' when a
/// calibration is made and when one is read; gyroscope coefficients have bounds like the
/// accelerometer's, and messages print such numbers in exponent notation.
#[test]
fn units_and_gyroscope_coefficients_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let imu = ["--rate", "100", "--g", "9.81", "--out", "cal.json"];
    let o = accelcal(
        d,
        &[
            &["calibrate", IMU0, "--unit", "LSB */ extern int x; /*"][..],
            &imu,
        ]
        .concat(),
    );
    refused(&o, &["--unit", "a unit is letters, digits"]);
    let o = accelcal(
        d,
        &[&["calibrate", IMU0, "--unit", "m/s^2"][..], &imu].concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    edited(d, "unit.json", |v| v["output_unit"] = "g\nbias: 1".into());
    refused(
        &accelcal(d, &["export", "unit.json", "--to", "kalibr"]),
        &["field 'output_unit'"],
    );
    edited(d, "tiny.json", |v| {
        v["gyroscope"]["scale"][0] = 1e-300.into()
    });
    let o = accelcal(
        d,
        &["apply", "tiny.json", IMU0, "--rate", "100", "--out", "-"],
    );
    refused(&o, &["field 'gyroscope.scale[0]' is 1e-300"]);
    assert!(stdout(&o).is_empty());
    edited(d, "bias.json", |v| v["gyroscope"]["bias"][1] = 1e300.into());
    let o = accelcal(d, &["export", "bias.json", "--to", "c", "--out", "t.h"]);
    refused(&o, &["field 'gyroscope.bias[1]' is 1e300"]);
    assert!(stderr(&o).len() < 400, "{}", stderr(&o));
    edited(d, "acc.json", |v| v["coefficients"]["Kx"] = 1e-300.into());
    let o = accelcal(
        d,
        &["apply", "acc.json", IMU0, "--rate", "100", "--out", "-"],
    );
    refused(&o, &["coefficients.Kx", "is 1e-300"]);
}

/// Issue 22 (r19, last case): a file whose lines end in a carriage return alone is refused
/// with the fix, instead of being read as one line.
#[test]
fn carriage_return_line_ends_in_a_file_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = fs::read_to_string(IMU0).unwrap().replace('\n', "\r");
    fs::write(d.join("cr.txt"), text).unwrap();
    let o = accelcal(
        d,
        &["calibrate", "cr.txt", "--rate", "100", "--out", "c.json"],
    );
    refused(&o, &["carriage returns", "tr '\\r' '\\n'"]);
}

/// Issue 22: outputs are created with the user's umask (0666 less it), and a file replaced
/// with --force keeps its own mode.
#[test]
fn outputs_follow_the_umask_and_a_replaced_file_keeps_its_mode() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |umask: &str, args: &str| {
        let o = Command::new("sh")
            .current_dir(d)
            .arg("-c")
            .arg(format!(
                "umask {umask}; exec '{}' calibrate '{IMU0}' --rate 100 --unit m/s^2 --g 9.81 {args}",
                env!("CARGO_BIN_EXE_accelcal")
            ))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let mode = |f: &str| fs::metadata(d.join(f)).unwrap().permissions().mode() & 0o777;
    run("027", "--out a.json --plot a.svg");
    assert_eq!(
        (mode("a.json"), mode("a.svg"), mode("a-gyro.svg")),
        (0o640, 0o640, 0o640)
    );
    fs::set_permissions(d.join("a.json"), fs::Permissions::from_mode(0o604)).unwrap();
    run("077", "--out a.json --force");
    assert_eq!(mode("a.json"), 0o604);
    run("077", "--out b.json");
    assert_eq!(mode("b.json"), 0o600);
}
