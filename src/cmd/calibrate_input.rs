//! What `accelcal calibrate` reads: a raw log, a positions file, or several one-pose files,
//! decided in the open (`--input`, or from what the file holds, printed) and never changed by
//! display options such as `--verbose` or `--plot`.

use accelcal::io::log::{GYRO_NAMES, LogFormat, TIME_NAMES, name_columns};
use accelcal::io::table::find_in;
use accelcal::io::{ReadOptions, Table};
use accelcal::{Position, Positions};
use std::path::{Path, PathBuf};

/// What the input files are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InputKind {
    /// A raw log: a time series of readings, in which static intervals are detected.
    Log,
    /// A positions file: one row per static position (mean raw output).
    Positions,
    /// Several files, each the readings of one static pose: one position each.
    Poses,
}

impl InputKind {
    fn words(self) -> &'static str {
        match self {
            InputKind::Log => "a raw log",
            InputKind::Positions => "a positions file",
            InputKind::Poses => "one static pose per file",
        }
    }
}

/// A positions file holds one row per pose: beyond this many rows a CSV without a time or gyro
/// column is a raw log whose time column is missing, and fitting it as positions would be
/// silently wrong.
pub const POSITIONS_MAX_ROWS: usize = 500;

/// The kind of `inputs`, with the reason, printed on stderr. `log` are the reading options;
/// `log_only` is true when an option that only logs have was given (--rate, --init-static,
/// --sections, --format text).
pub fn decide(
    inputs: &[PathBuf],
    asked: Option<InputKind>,
    log: &LogFormat,
    log_only: Option<&str>,
) -> anyhow::Result<InputKind> {
    let (kind, why) = match (asked, inputs) {
        (Some(InputKind::Poses), _) => (InputKind::Poses, "--input poses".to_string()),
        (_, [_, _, ..]) => {
            return crate::output::usage(
                "several input files: give --input poses if each holds one static pose",
            );
        }
        (Some(kind), _) => (kind, format!("--input {}", kind_name(kind))),
        (None, [path]) => guess(path, log, log_only)?,
        (None, []) => return crate::output::usage("no input file"),
    };
    let shown = match inputs {
        [one] => one.display().to_string(),
        many => format!("{} files", many.len()),
    };
    eprintln!("accelcal: reading {shown} as {} ({why})", kind.words());
    Ok(kind)
}

fn kind_name(kind: InputKind) -> &'static str {
    match kind {
        InputKind::Log => "log",
        InputKind::Positions => "positions",
        InputKind::Poses => "poses",
    }
}

/// The kind of one file from what it holds.
fn guess(
    path: &Path,
    log: &LogFormat,
    log_only: Option<&str>,
) -> anyhow::Result<(InputKind, String)> {
    if let Some(option) = log_only {
        return Ok((InputKind::Log, format!("{option} was given")));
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
        return crate::output::usage(format!(
            "{}: {} rows without a time or gyroscope column look like a raw log, not a \
             positions file (one row per pose, at most {POSITIONS_MAX_ROWS}): give the sampling \
             rate with --rate HZ to read it as a log, or --input positions if every row really \
             is one static pose",
            head.file,
            table.len()
        ));
    }
    Ok((
        InputKind::Positions,
        format!("{} rows with a header and no time column", table.len()),
    ))
}

/// One position per file of `inputs`, each a static pose: the mean and standard error of its
/// samples. A pose whose samples are not still is an error naming the file; without times
/// (no time column and no --rate) stillness cannot be judged, which is said.
pub fn poses(inputs: &[PathBuf], how: &LogFormat) -> anyhow::Result<Positions> {
    use accelcal::detect::stillness::{StillnessOptions, check_log_static};
    let mut items = Vec::with_capacity(inputs.len());
    let mut unchecked = Vec::new();
    for path in inputs {
        let (log, preamble) = accelcal::io::log::read_log_noted(path, how)?;
        if let Some(note) = preamble.note(&log.file) {
            crate::output::warn(&note);
        }
        log.notes.iter().for_each(|n| crate::output::warn(n));
        if log.len() < 2 {
            return Err(accelcal::Error::File {
                file: log.file.clone(),
                message: "a pose needs at least two samples".into(),
            }
            .into());
        }
        if log.t.is_some() {
            check_log_static(&log, &StillnessOptions::default()).map_err(|e| {
                accelcal::Error::Data(format!("{e} — each file must hold one static pose"))
            })?;
        } else {
            unchecked.push(log.file.clone());
        }
        let (n, se) = accelcal::detect::mean_and_se(&log.accel);
        items.push(Position {
            n,
            se: Some(se),
            known: None,
        });
    }
    if !unchecked.is_empty() {
        crate::output::warn(&format!(
            "stillness not checked for {} (no time column: give --rate HZ to check it)",
            unchecked.join(", ")
        ));
    }
    Ok(Positions { items })
}

/// Reads a positions file with the reading options and `--columns`.
pub fn positions(path: &Path, log: &LogFormat) -> anyhow::Result<Positions> {
    Ok(accelcal::io::read_positions_with(
        path,
        &ReadOptions {
            format: log.format,
            skip_rows: log.skip_rows,
        },
        &log.columns,
    )?)
}
