//! Raw logs (SPEC §6.3, §9): a time series of raw accelerometer readings, optionally with a
//! gyroscope, read from CSV with a header or from whitespace-separated text without one.
//!
//! Column names are `t` (s), `ax, ay, az` (raw sensor units) and optionally `wx, wy, wz` (any
//! angular-rate unit: only its variance is used). `--columns` names the columns in order
//! (`-` skips one); without it a headerless file is read by its width: 3 = `ax ay az`,
//! 4 = imu_tk's `t ax ay az`, 6 = `ax ay az wx wy wz`, 7 = `t ax ay az wx wy wz`.

use super::table::{Format, Table};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::path::Path;

/// How to read a log: the layout, the column names and the sampling rate when the log has no
/// time column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogFormat {
    /// The layout of the file (CSV with a header, whitespace text without one, or a guess).
    pub format: Option<Format>,
    /// Names for the columns in order; `-` skips one. Empty: the header's names, or the
    /// defaults for the width of a headerless file.
    pub columns: Vec<String>,
    /// Sampling rate (Hz) when there is no time column.
    pub rate: Option<f64>,
}

/// A raw log: sample times and raw readings.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    /// The file, as named by the user (or a description for generated logs).
    pub file: String,
    /// Sample times (s), strictly increasing; None when the log has neither a time column nor
    /// a given rate.
    pub t: Option<Vec<f64>>,
    /// True when the times come from a `t` column (false when they come from `--rate`).
    pub timed: bool,
    /// Raw accelerometer readings N (sensor units).
    pub accel: Vec<Vector3<f64>>,
    /// Raw gyroscope readings (any unit), when the log has `wx, wy, wz`.
    pub gyro: Option<Vec<Vector3<f64>>>,
    /// The line in the file of each sample, for messages.
    pub lines: Vec<usize>,
}

impl Log {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.accel.len()
    }

    /// True when the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.accel.is_empty()
    }

    /// The sample times (s), or an error telling the user how to give them.
    pub fn times(&self) -> Result<&[f64]> {
        self.t.as_deref().ok_or_else(|| Error::File {
            file: self.file.clone(),
            message: "the log has no time column 't': name one with --columns or give the \
                      sampling rate with --rate HZ"
                .into(),
        })
    }
}

/// Default names of a headerless file's columns, by its width.
pub fn default_columns(width: usize) -> Option<&'static [&'static str]> {
    match width {
        3 => Some(&["ax", "ay", "az"]),
        4 => Some(&["t", "ax", "ay", "az"]),
        6 => Some(&["ax", "ay", "az", "wx", "wy", "wz"]),
        7 => Some(&["t", "ax", "ay", "az", "wx", "wy", "wz"]),
        _ => None,
    }
}

/// Reads the log `path`.
pub fn read_log(path: &Path, how: &LogFormat) -> Result<Log> {
    let mut table = Table::read(path, how.format.unwrap_or(Format::Auto))?;
    log_from_table(&mut table, how)
}

/// Names the columns of `table` as `how` says and extracts the log. The table keeps the new
/// names, so that callers can read further columns (e.g. section labels) by them.
pub fn log_from_table(table: &mut Table, how: &LogFormat) -> Result<Log> {
    let headerless = table.columns.iter().all(|c| c.parse::<usize>().is_ok());
    if !how.columns.is_empty() {
        table.rename(&how.columns)?;
    } else if headerless {
        let names = default_columns(table.columns.len()).ok_or_else(|| Error::File {
            file: table.file.clone(),
            message: format!(
                "{} columns without a header: name them with --columns (e.g. t,ax,ay,az)",
                table.columns.len()
            ),
        })?;
        table.rename(&names.iter().map(|s| s.to_string()).collect::<Vec<_>>())?;
    }
    if table.is_empty() {
        return Err(Error::File {
            file: table.file.clone(),
            message: "the log has no samples".into(),
        });
    }
    let accel = table
        .vectors(["ax", "ay", "az"])?
        .ok_or_else(|| Error::File {
            file: table.file.clone(),
            message: "a log needs the accelerometer columns ax, ay, az (name them with --columns)"
                .into(),
        })?;
    let gyro = table.vectors(["wx", "wy", "wz"])?;
    let lines: Vec<usize> = (0..table.len()).map(|r| table.line(r)).collect();
    let (t, timed) = match (table.has("t"), how.rate) {
        (true, Some(_)) => {
            return Err(Error::File {
                file: table.file.clone(),
                message: "the log has a time column 't' and --rate was given: use one of them"
                    .into(),
            });
        }
        (true, None) => {
            let t = table.numeric("t")?;
            check_times(table, &t)?;
            (Some(t), true)
        }
        (false, Some(rate)) => {
            if !(rate > 0.0) || !rate.is_finite() {
                return Err(Error::Data(format!(
                    "--rate must be a positive number of Hz, not {rate}"
                )));
            }
            (
                Some((0..accel.len()).map(|j| j as f64 / rate).collect()),
                false,
            )
        }
        (false, None) => (None, false),
    };
    Ok(Log {
        file: table.file.clone(),
        t,
        timed,
        accel,
        gyro,
        lines,
    })
}

/// Times must increase strictly (a repeated or backward stamp is a broken log, not a gap), and
/// their median step must look like seconds.
fn check_times(table: &Table, t: &[f64]) -> Result<()> {
    for j in 1..t.len() {
        if t[j] <= t[j - 1] {
            return Err(Error::Input {
                file: table.file.clone(),
                line: table.line(j),
                column: "t".into(),
                message: format!(
                    "time {} does not increase (previous sample: {})",
                    t[j],
                    t[j - 1]
                ),
            });
        }
    }
    if t.len() >= 2 {
        let dt = median_step(t);
        // 10 µs to 10 s per sample covers every IMU log recorded in seconds; outside it the
        // column is almost surely in ms, µs or ns, and using it as seconds would be silently
        // wrong by 1000×.
        if !(1e-5..=10.0).contains(&dt) {
            return Err(Error::File {
                file: table.file.clone(),
                message: format!(
                    "the median time step of column 't' is {dt} — the times must be in \
                     seconds"
                ),
            });
        }
    }
    Ok(())
}

/// Median of the time steps of `t` (s); needs at least two samples.
pub fn median_step(t: &[f64]) -> f64 {
    let mut dt: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = dt.len() / 2;
    *dt.select_nth_unstable_by(mid, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, how: &LogFormat) -> Result<Log> {
        let mut t = Table::parse("l.txt", text, how.format.unwrap_or(Format::Auto))?;
        log_from_table(&mut t, how)
    }

    #[test]
    fn headerless_widths_get_the_documented_names() {
        let four = parse("0.00 1 2 3\n0.01 4 5 6\n", &LogFormat::default()).unwrap();
        assert_eq!(four.t, Some(vec![0.0, 0.01]));
        assert!(four.timed && four.gyro.is_none());
        assert_eq!(four.accel[1], Vector3::new(4.0, 5.0, 6.0));
        let six = LogFormat {
            rate: Some(100.0),
            ..LogFormat::default()
        };
        let six = parse("1 2 3 4 5 6\n7 8 9 10 11 12\n", &six).unwrap();
        assert_eq!(six.gyro.unwrap()[1], Vector3::new(10.0, 11.0, 12.0));
        assert_eq!(six.t, Some(vec![0.0, 0.01]));
        let five = parse("1 2 3 4 5\n", &LogFormat::default()).unwrap_err();
        assert!(five.to_string().contains("--columns"), "{five}");
    }

    #[test]
    fn columns_rename_and_skip() {
        let how = LogFormat {
            columns: vec![
                "-".into(),
                "t".into(),
                "ax".into(),
                "ay".into(),
                "az".into(),
            ],
            ..LogFormat::default()
        };
        let log = parse("9 0.5 1 2 3\n9 0.6 4 5 6\n", &how).unwrap();
        assert_eq!(log.t, Some(vec![0.5, 0.6]));
        assert_eq!(log.lines, vec![1, 2]);
    }

    #[test]
    fn bad_times_are_errors_naming_the_line() {
        let e = parse("0.0 1 2 3\n0.01 1 2 3\n0.01 1 2 3\n", &LogFormat::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("l.txt:3: column 't'"), "{e}");
        let e = parse("0 1 2 3\n10000 1 2 3\n", &LogFormat::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("seconds"), "{e}");
        let how = LogFormat {
            rate: Some(100.0),
            ..LogFormat::default()
        };
        assert!(parse("0 1 2 3\n", &how).is_err());
        let no_time = parse("1 2 3\n", &LogFormat::default()).unwrap();
        assert!(no_time.times().unwrap_err().to_string().contains("--rate"));
    }

    #[test]
    fn nan_cells_are_errors_naming_file_line_and_column() {
        let e = parse("t,ax,ay,az\n0,1,2,3\n0.01,1,NaN,3\n", &LogFormat::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("l.txt:3: column 'ay'"), "{e}");
    }
}
