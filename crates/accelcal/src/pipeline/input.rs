//! What a calibration reads: a raw log, a positions file, or several one-pose files, decided in
//! the open (asked for, or from what the file holds, with the reason) and never changed by
//! display options.

use super::Messages;
use crate::Positions;
use crate::error::{Error, Result};
use crate::io::log::{GYRO_NAMES, Log, LogFormat, TIME_NAMES, name_columns, read_sensor_log};
use crate::io::table::find_in;
use crate::io::{ReadOptions, Table};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// What the input files are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A raw log: a time series of readings, in which static intervals are detected.
    Log,
    /// A positions file: one row per static position (mean raw output).
    Positions,
    /// Several files, each the readings of one static pose: one position each.
    Poses,
}

impl InputKind {
    /// The kind in words ("a raw log", …).
    pub fn words(self) -> &'static str {
        match self {
            InputKind::Log => "a raw log",
            InputKind::Positions => "a positions file",
            InputKind::Poses => "one static pose per file",
        }
    }

    /// The kind's name as `--input` takes it (log, positions, poses).
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Log => "log",
            InputKind::Positions => "positions",
            InputKind::Poses => "poses",
        }
    }
}

impl std::str::FromStr for InputKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        [InputKind::Log, InputKind::Positions, InputKind::Poses]
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| Error::Data(format!("unknown input kind '{s}' (log, positions, poses)")))
    }
}

/// A positions file holds one row per pose: beyond this many rows a CSV without a time or gyro
/// column is a raw log whose time column is missing, and fitting it as positions would be
/// silently wrong.
pub const POSITIONS_MAX_ROWS: usize = 500;

/// The kind of `inputs` and the reason. `asked` is the kind the user gave; `log_only` names an
/// option given that only logs have (so the input is a log).
pub fn decide(
    inputs: &[PathBuf],
    asked: Option<InputKind>,
    log: &LogFormat,
    log_only: Option<&str>,
) -> Result<(InputKind, String)> {
    match (asked, inputs) {
        (Some(InputKind::Poses), _) => Ok((InputKind::Poses, "--input poses".to_string())),
        (_, [_, _, ..]) => Err(Error::Data(
            "several input files: give --input poses if each holds one static pose".into(),
        )),
        (Some(kind), _) => Ok((kind, format!("--input {}", kind.name()))),
        (None, [path]) => guess(path, log, log_only),
        (None, []) => Err(Error::Data("no input file".into())),
    }
}

/// The kind of one file from what it holds.
fn guess(path: &Path, log: &LogFormat, log_only: Option<&str>) -> Result<(InputKind, String)> {
    if let Some(option) = log_only {
        return Ok((InputKind::Log, format!("{option} was given")));
    }
    if let Some(format) = crate::io::read::recognise(path)? {
        return Ok((InputKind::Log, format!("it is a {}", format.name())));
    }
    let head = Table::read_head(path, &log.read_options())?;
    if !head.has_header {
        return Ok((InputKind::Log, "it has no header".into()));
    }
    let mut columns = head.columns.clone();
    name_columns(&head.file, &mut columns, true, log)?;
    if let Some(t) = find_in(&head.file, &columns, TIME_NAMES)? {
        return Ok((
            InputKind::Log,
            format!("it has a time column '{}'", columns[t]),
        ));
    }
    if find_in(&head.file, &columns, GYRO_NAMES[0])?.is_some() {
        return Ok((InputKind::Log, "it has gyroscope columns".into()));
    }
    let mut table = Table::read_with(path, &log.read_options())?;
    table.columns = columns;
    if table.len() > POSITIONS_MAX_ROWS {
        return Err(Error::Data(format!(
            "{}: {} rows without a time or gyroscope column look like a raw log, not a \
             positions file (one row per pose, at most {POSITIONS_MAX_ROWS}): give the sampling \
             rate with --rate HZ to read it as a log, or --input positions if every row really \
             is one static pose",
            head.file,
            table.len()
        )));
    }
    Ok((
        InputKind::Positions,
        format!("{} rows with a header and no time column", table.len()),
    ))
}

/// One position per file of `inputs`, each a static pose ([`crate::io::poses`]), with known
/// orientations from `orientations` or the file names; its notes said.
pub(super) fn poses(
    inputs: &[PathBuf],
    how: &LogFormat,
    orientations: &[String],
    say: &mut Messages,
) -> Result<Positions> {
    let poses = crate::io::poses::read_poses(inputs, how, orientations)?;
    for note in poses.notes {
        say.warn(note);
    }
    Ok(poses.positions)
}

/// Reads a positions file with the reading options and their column names, with the
/// magnetometer's shots when it has them.
pub(super) fn positions(
    path: &Path,
    log: &LogFormat,
) -> Result<(Positions, Option<crate::io::MagShots>)> {
    crate::io::read_shots_with(
        path,
        &ReadOptions {
            format: log.format,
            skip_rows: log.skip_rows,
        },
        &log.columns,
    )
}

/// Adds the gyroscope of a second file `path` to `log` (`read`: its log, read with the same
/// layout options by [`read_beside_while`]):
/// its gyroscope columns when its header names them (`t,wx,wy,wz`, or any alias), else its
/// first three value columns (imu_tk's headerless `t wx wy wz`, read as ax, ay, az by their
/// position); the two must have the same timestamps.
pub(super) fn with_gyro_log(mut log: Log, path: &Path, read: Result<Log>) -> Result<Log> {
    let other = checked_beside(&log, path, read?, "gyroscope")?;
    log.gyro = Some(beside(other.accel, other.gyro, path)?);
    Ok(log)
}

/// Adds the magnetometer of a second file `path` to `log` (`read` as for [`with_gyro_log`]):
/// its `mx, my, mz` columns, or else
/// its first three value columns; the two must have the same timestamps.
pub(super) fn with_mag_log(mut log: Log, path: &Path, read: Result<Log>) -> Result<Log> {
    let other = checked_beside(&log, path, read?, "magnetometer")?;
    log.mag = Some(beside(other.accel, other.mag, path)?);
    Ok(log)
}

/// The named columns of a second file, or else its first three value columns (read as the
/// accelerometer's).
fn beside(
    first: Vec<Vector3<f64>>,
    named: Option<Vec<Vector3<f64>>>,
    path: &Path,
) -> Result<Vec<Vector3<f64>>> {
    match named {
        Some(v) => Ok(v),
        None if !first.is_empty() => Ok(first),
        None => Err(Error::File {
            file: path.display().to_string(),
            message: "no columns to read: name them with --columns".into(),
        }),
    }
}

/// The logs of the second files `paths` (`--gyro-log`, `--mag-log`), each read on a thread of
/// its own while `main` (which reads the first log) runs: the files are independent, so on a
/// machine of several cores the reading takes the time of the longest file instead of the sum
/// (issue 20's timing). What each read gives is looked at only where it was looked at before,
/// after the first log, so the errors come in the same order.
pub(super) fn read_beside_while<R>(
    paths: [Option<&Path>; 2],
    how: &LogFormat,
    main: impl FnOnce() -> R,
) -> (R, [Option<Result<Log>>; 2]) {
    std::thread::scope(|s| {
        let reads = paths
            .map(|path| path.map(|p| s.spawn(move || read_sensor_log(p, how).map(|(log, _)| log))));
        let first = main();
        let logs = reads
            .map(|read| read.map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))));
        (first, logs)
    })
}

/// The log `other` of `path`, checked to have the timestamps of `log` (it holds the `what`).
fn checked_beside(log: &Log, path: &Path, other: Log, what: &str) -> Result<Log> {
    let file = path.display().to_string();
    if other.len() != log.len() {
        return Err(Error::File {
            file,
            message: format!(
                "{} samples, but the log {} has {}: the {what} file needs the same timestamps",
                other.len(),
                log.file,
                log.len()
            ),
        });
    }
    if let (Some(t), Some(u)) = (&log.t, &other.t) {
        let tol = 1e-6 * crate::io::log::median_step(t);
        if let Some(j) = (0..t.len()).find(|&j| (t[j] - u[j]).abs() > tol) {
            return Err(Error::Input {
                file,
                line: other.lines.get(j),
                column: "t".into(),
                message: format!(
                    "time {} differs from the log's {} on line {}",
                    u[j],
                    t[j],
                    log.lines.get(j)
                ),
            });
        }
    }
    Ok(other)
}

/// A recorder's file (ROS bag, MCAP, ULog, NovAtel ASCII, MATLAB .mat) read as a log, with the
/// magnetometer it holds beside the IMU as `calibrate` takes it (tesla as µT), and what was
/// read, in words; None for a text log. `apply` reads its input so.
pub fn read_recorded_log(path: &Path, how: &LogFormat) -> Result<Option<(Log, String)>> {
    if crate::io::read::recognise(path)?.is_none() {
        return Ok(None);
    }
    let (mut log, preamble) = crate::io::log::read_log_noted(path, how)?;
    let Some(source) = preamble.source else {
        return Ok(None);
    };
    let mut said = source.said.clone();
    if let Some((unit, why)) = recorded_mag(&mut log, &source, &super::MagSettings::default())? {
        said += &format!("; the magnetometer beside it, in {unit} ({why})");
    }
    Ok(Some((log, said)))
}

/// Puts the magnetometer that a recorder's file holds beside the IMU (`source`'s `mx, my, mz`:
/// PX4's gauss, sensor_msgs/MagneticField's tesla) in `log`, unless the log already has one or
/// a separate magnetometer file is given. Returns the unit the readings are then in ("gauss",
/// or "uT" for tesla, scaled by 10⁶ so that the numbers are of a usable size), which the
/// user's `--mag-unit` may repeat but not contradict, and where it came from; None when
/// nothing was taken.
pub(super) fn recorded_mag(
    log: &mut Log,
    source: &crate::io::read::Source,
    settings: &super::MagSettings,
) -> Result<Option<(String, &'static str)>> {
    if log.mag.is_some() || settings.log.is_some() || !settings.enabled {
        return Ok(None);
    }
    let [Some(x), Some(y), Some(z)] = ["mx", "my", "mz"].map(|n| source.column(n)) else {
        return Ok(None);
    };
    let (unit, scale, why) = match x.unit {
        "T" => ("uT", 1e6, "the file's tesla"),
        "G" => ("gauss", 1.0, "the file's"),
        // A Vector3Stamped states no unit: the user's --mag-unit (or its default) says it.
        _ => (
            settings.unit.as_str(),
            1.0,
            "the file states none: --mag-unit names it",
        ),
    };
    let default = super::MagSettings::default().unit;
    let same = crate::io::export::mag::gauss_per_unit(&settings.unit)
        .zip(crate::io::export::mag::gauss_per_unit(unit))
        .is_some_and(|(a, b)| a == b);
    if settings.unit != default && settings.unit != unit && !same {
        return Err(Error::File {
            file: log.file.clone(),
            message: format!(
                "--mag-unit {} contradicts the file, whose magnetometer ({}) is in {}: leave \
                 --mag-unit out",
                settings.unit, x.from, x.unit
            ),
        });
    }
    let unit = unit.to_string();
    log.mag = Some(
        (0..x.values.len())
            .map(|k| Vector3::new(x.values[k], y.values[k], z.values[k]) * scale)
            .collect(),
    );
    Ok(Some((unit, why)))
}
