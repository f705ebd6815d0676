//! Logs in the recorders' own files (docs/logs.md): PX4 ULog, ROS 1 bags, MCAP, ROS 2
//! sqlite bags, NovAtel ASCII logs and MATLAB level-5 `.mat` files, recognised by their first bytes, each read into the same [`Log`] the
//! text reader gives (t in s, accelerometer in m/s², gyroscope in rad/s), with the
//! magnetometer and temperature the recorder kept beside them as further [`Column`]s.

pub mod db3;
pub mod mat;
pub mod mcap;
pub mod novatel;
pub mod ros1;
pub mod ros_msg;
pub mod topics;
pub mod ulog;

use super::log::{Log, LogFormat};
use super::table::LineNumbers;
use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::io::Read;
use std::path::Path;

/// A binary log format, told by the file's first bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recorded {
    /// PX4 ULog (`.ulg`), magic `ULog\x01\x12\x35`.
    Ulog,
    /// ROS 1 bag (`.bag`), first line `#ROSBAG V2.0`.
    Ros1Bag,
    /// MCAP (`.mcap`, ROS 2's default bag storage), magic `\x89MCAP0\r\n`.
    Mcap,
    /// ROS 2 sqlite bag (`.db3`), an SQLite 3 database.
    Sqlite,
    /// NovAtel ASCII log (`%RAWIMUSXA,…*crc`), a first line [`novatel::looks_like`] takes.
    Novatel,
    /// MATLAB `.mat` (level 5; v7.3, HDF5, is recognised to be refused).
    Mat,
}

impl Recorded {
    /// The format's name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Recorded::Ulog => "PX4 ULog",
            Recorded::Ros1Bag => "ROS 1 bag",
            Recorded::Mcap => "MCAP file",
            Recorded::Sqlite => "ROS 2 sqlite bag",
            Recorded::Novatel => "NovAtel ASCII log",
            Recorded::Mat => "MATLAB .mat file",
        }
    }
}

/// What a binary log held and what was taken from it, for the user.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    /// The format.
    pub format: Recorded,
    /// One sentence: the topic (or topics) read, why, count, rate and duration.
    pub said: String,
    /// The sensors' device ids (PX4's `sensor_accel`, `sensor_gyro`, `sensor_mag`), for the
    /// calibration file's provenance and the PX4 export.
    pub device_ids: DeviceIds,
    /// Columns beside the IMU's, one value per sample of the log: `mx, my, mz` (the
    /// magnetometer), `temp` (the accelerometer's temperature).
    pub columns: Vec<Column>,
}

impl Source {
    /// The column named `name` (`mx`, `my`, `mz`, `temp`), if the file had it.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }
}

/// The device ids a recorder wrote for each sensor (PX4: `device_id` of `sensor_accel`,
/// `sensor_gyro`, `sensor_mag`; the bus, address and driver of the chip).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeviceIds {
    /// The accelerometer's (`CAL_ACCn_ID`).
    pub accel: Option<u32>,
    /// The gyroscope's (`CAL_GYROn_ID`).
    pub gyro: Option<u32>,
    /// The magnetometer's (`CAL_MAGn_ID`).
    pub mag: Option<u32>,
}

impl DeviceIds {
    /// True when no id is known.
    pub fn is_empty(&self) -> bool {
        self.accel.is_none() && self.gyro.is_none() && self.mag.is_none()
    }
}

/// A column a recorder's file holds beside the IMU's, aligned with the log's samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Its name: `mx`, `my`, `mz` or `temp`.
    pub name: &'static str,
    /// Its unit as the format defines it: `T` (sensor_msgs/MagneticField), `G` (PX4's
    /// gauss), `°C`, or `unstated` (a geometry_msgs/Vector3Stamped, which carries none).
    pub unit: &'static str,
    /// Where it came from (topic and field), for messages.
    pub from: String,
    /// One value per sample of the log.
    pub values: Vec<f64>,
}

/// The three magnetometer columns `mx, my, mz` of `values`, in `unit`, from `from`.
pub fn mag_columns(values: &[Vector3<f64>], unit: &'static str, from: &str) -> [Column; 3] {
    ["mx", "my", "mz"].map(|name| {
        let k = usize::from(name == "my") + 2 * usize::from(name == "mz");
        Column {
            name,
            unit,
            from: from.to_string(),
            values: values.iter().map(|v| v[k]).collect(),
        }
    })
}

/// The format of `path` from its first bytes, None for a text log.
pub fn recognise(path: &Path) -> Result<Option<Recorded>> {
    // A NovAtel log's first line, whole, is the longest thing looked at.
    let mut head = [0u8; 4096];
    // The text reader's open: a device or FIFO is refused before a read could block on it.
    let (mut f, _) = super::table::open(path)?;
    let mut n = 0;
    // A short file (or a pipe) may give its first bytes in pieces.
    while n < head.len() {
        match f.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(error) => {
                return Err(Error::Io {
                    path: path.to_path_buf(),
                    error,
                });
            }
        }
    }
    Ok(from_magic(&head[..n]))
}

/// The format whose magic bytes start `head`.
fn from_magic(head: &[u8]) -> Option<Recorded> {
    if head.starts_with(ulog::MAGIC) {
        Some(Recorded::Ulog)
    } else if head.starts_with(b"#ROSBAG V2.0\n") {
        Some(Recorded::Ros1Bag)
    } else if head.starts_with(b"\x89MCAP0\r\n") {
        Some(Recorded::Mcap)
    } else if head.starts_with(b"SQLite format 3\0") {
        Some(Recorded::Sqlite)
    } else if head.starts_with(mat::MAGIC) || head.starts_with(mat::MAGIC_73) {
        Some(Recorded::Mat)
    } else if novatel::looks_like(head) {
        Some(Recorded::Novatel)
    } else {
        None
    }
}

/// Reads the binary log `path` of format `format`, as `how` says (`--topic`, `--instance`).
pub fn read_recorded(path: &Path, format: Recorded, how: &LogFormat) -> Result<(Log, Source)> {
    let file = path.display().to_string();
    if let Some(message) = misplaced_option(format, how) {
        return Err(Error::File { file, message });
    }
    let samples = match format {
        Recorded::Ulog => ulog::read(path, &file, how)?,
        Recorded::Ros1Bag => ros1::read(path, &file, how)?,
        Recorded::Mcap => mcap::read(path, &file, how)?,
        Recorded::Sqlite => db3::read(path, &file, how)?,
        Recorded::Novatel => novatel::read(path, &file, how)?,
        Recorded::Mat => mat::read(path, &file, how)?,
    };
    samples.into_log(file, format, how)
}

/// The file mapped into memory: its pages are the file cache's, read as they are touched.
fn map(path: &Path) -> Result<memmap2::Mmap> {
    let f = std::fs::File::open(path).map_err(|error| Error::Io {
        path: path.to_path_buf(),
        error,
    })?;
    // SAFETY: the map is only read, and only while this reader runs; a file truncated by
    // another process meanwhile would fault, which a recorder's finished bag is not.
    unsafe { memmap2::Mmap::map(&f) }.map_err(|error| Error::Io {
        path: path.to_path_buf(),
        error,
    })
}

/// Why an option `how` gives has no use for `format`, if one has none: each recorder's own
/// option (`--instance`, `--imu-type`, `--variable`, `--topic`) is refused for the others, and
/// the text reader's for all.
fn misplaced_option(format: Recorded, how: &LogFormat) -> Option<String> {
    let name = format.name();
    if let Some(option) = text_only_option(how) {
        return Some(format!("{option} is for text logs; this is a {name}"));
    }
    let topics = !matches!(format, Recorded::Novatel | Recorded::Mat);
    [
        (
            how.instance.is_some(),
            format == Recorded::Ulog,
            "--instance is for PX4 ULog's multi-instance topics",
        ),
        (
            how.imu_type.is_some(),
            format == Recorded::Novatel,
            "--imu-type is for NovAtel ASCII logs",
        ),
        (
            how.variable.is_some(),
            format == Recorded::Mat,
            "--variable is for MATLAB .mat files",
        ),
        (
            !how.topics.is_empty(),
            topics,
            "--topic is for bags, MCAP and ULog files",
        ),
    ]
    .into_iter()
    .find(|&(given, fits, _)| given && !fits)
    .map(|(_, _, what)| format!("{what}; this is a {name}"))
}

/// The text reader's option given, if any, that has no meaning for a binary log.
fn text_only_option(how: &LogFormat) -> Option<&'static str> {
    if how.format.is_some() {
        Some("--format")
    } else if !how.columns.is_empty() {
        Some("--columns")
    } else if how.skip_rows.is_some() {
        Some("--skip-rows")
    } else {
        None
    }
}

/// The samples a binary reader took, before they become a [`Log`].
#[derive(Clone, Debug, Default)]
pub struct Samples {
    /// Times (s).
    pub t: Vec<f64>,
    /// Accelerometer (m/s²).
    pub accel: Vec<Vector3<f64>>,
    /// Gyroscope (rad/s), one per accelerometer sample, when the log has one.
    pub gyro: Option<Vec<Vector3<f64>>>,
    /// The sentence said to the user.
    pub said: String,
    /// The sensors' device ids, when the format has them.
    pub device_ids: DeviceIds,
    /// The magnetometer and temperature columns, one value per accelerometer sample.
    pub columns: Vec<Column>,
    /// What the user should be warned of (lines skipped for a bad CRC).
    pub notes: Vec<String>,
    /// The file line of each sample, for a text format (NovAtel ASCII); a binary format's
    /// samples are numbered by message instead.
    pub lines: Option<LineNumbers>,
}

impl Samples {
    /// The log, its times checked as the text reader checks them (message numbers stand for
    /// lines in its errors).
    fn into_log(self, file: String, format: Recorded, how: &LogFormat) -> Result<(Log, Source)> {
        if self.accel.is_empty() {
            return Err(Error::File {
                file,
                message: format!("{}: no samples", self.said),
            });
        }
        if how.rate.is_some() {
            return Err(Error::File {
                file,
                message: format!(
                    "--rate was given, but a {} stamps every sample with its time",
                    format.name()
                ),
            });
        }
        let lines = match self.lines {
            Some(lines) => lines,
            None => LineNumbers::consecutive(1, self.accel.len()),
        };
        let mut log = super::log::assemble(
            &file,
            Some(self.t),
            self.accel,
            self.gyro,
            lines,
            None,
            true,
        )?;
        log.notes.extend(self.notes);
        let source = Source {
            format,
            said: self.said,
            device_ids: self.device_ids,
            columns: self.columns,
        };
        Ok((log, source))
    }
}

/// Rate (Hz) and duration (s) of `n` samples from `first` to `last` (s), for messages.
pub fn rate_and_span(n: usize, first: f64, last: f64) -> (f64, f64) {
    let span = last - first;
    let rate = if n >= 2 && span > 0.0 {
        (n - 1) as f64 / span
    } else {
        0.0
    };
    (rate, span)
}

/// "N samples, R Hz, S s" for messages.
pub fn counted(n: usize, first: f64, last: f64) -> String {
    let (rate, span) = rate_and_span(n, first, last);
    format!("{n} samples, {rate:.1} Hz, {span:.1} s")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magic_bytes_name_the_format_and_text_is_none() {
        assert_eq!(
            from_magic(b"ULog\x01\x12\x35\x01abcdefgh"),
            Some(Recorded::Ulog)
        );
        assert_eq!(from_magic(b"#ROSBAG V2.0\nxyz"), Some(Recorded::Ros1Bag));
        assert_eq!(from_magic(b"\x89MCAP0\r\n"), Some(Recorded::Mcap));
        assert_eq!(from_magic(b"SQLite format 3\0"), Some(Recorded::Sqlite));
        assert_eq!(from_magic(b"t,ax,ay,az\n0,1,2"), None);
        assert_eq!(
            from_magic(b"%RAWIMUSA,2300,1.000;2300,1.0,0,1,2,3,4,5,6*0123abcd\r\n"),
            Some(Recorded::Novatel)
        );
        assert_eq!(from_magic(b"#t,ax,ay,az\n0,1,2"), None);
        assert_eq!(from_magic(b"ULog"), None);
    }
}
