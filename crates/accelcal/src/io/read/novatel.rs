//! NovAtel ASCII logs of a SPAN receiver's IMU (OEM7 manual, "ASCII", "RAWIMUSX"): lines
//! `%RAWIMUSXA,week,seconds;info,type,week,seconds,status,z,-y,x accel,z,-y,x gyro*CRC`
//! (`%` short header, `#` long header of ten fields), and `RAWIMUSA` / `RAWIMUA` / `RAWIMUXA`
//! likewise without (or with) the IMU's info and type. Each line's CRC-32 (over every byte
//! between the sync character and the `*`) is checked: a line that fails it is skipped,
//! counted and said, and a file where more than one line in a hundred fails is refused. Other
//! logs in the file (BESTPOSA, INSPVAXA, …) are skipped and counted.
//!
//! The values are the IMU's counts: velocity and angle increments over one IMU sample for
//! most IMUs (divided by the sample step, the median step of the lines' times, for m/s² and
//! rad/s), rates for the Epson ones. The scale per count is the IMU type's, from the table
//! of the RAWIMUSX log in NovAtel's OEM7 documentation as NovAtel's own ROS driver
//! (novatel_oem7_driver, `oem7_imu.cpp`) carries it: [`IMU_TYPES`]. A RAWIMUSXA line names
//! its IMU type; for RAWIMUSA and RAWIMUA lines the user names it (`--imu-type`).
//! Times: the IMU's GPS week and seconds, as seconds of the first line's week.

use super::{Samples, counted};
use crate::error::{Error, Result};
use crate::io::log::{LogFormat, median_step};
use nalgebra::Vector3;
use std::path::Path;

/// The international foot (m): HG1700/HG1900 accelerometers count in ft/s.
const FOOT: f64 = 0.3048;
/// Standard gravity (m/s²), for the Epson accelerometers that count in mg.
const ONE_G: f64 = 9.80665;

/// What one count of an IMU type is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Count {
    /// An increment over one IMU sample: the gyroscope's in rad, the accelerometer's in m/s.
    Increment {
        /// rad per count.
        gyro: f64,
        /// m/s per count.
        accel: f64,
    },
    /// A rate: the gyroscope's in rad/s, the accelerometer's in m/s².
    Rate {
        /// rad/s per count.
        gyro: f64,
        /// m/s² per count.
        accel: f64,
    },
}

/// An IMU a SPAN receiver reads, as the RAWIMUSX log's `IMU Type` field numbers it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuType {
    /// The number in the log.
    pub code: u32,
    /// NovAtel's name.
    pub name: &'static str,
    /// What one count is.
    pub count: Count,
}

const fn increment(code: u32, name: &'static str, gyro: f64, accel: f64) -> ImuType {
    ImuType {
        code,
        name,
        count: Count::Increment { gyro, accel },
    }
}

const fn rate(code: u32, name: &'static str, gyro: f64, accel: f64) -> ImuType {
    ImuType {
        code,
        name,
        count: Count::Rate { gyro, accel },
    }
}

/// 2^-n.
const fn p2(n: i32) -> f64 {
    let mut x = 1.0;
    let mut k = 0;
    while k < n {
        x *= 0.5;
        k += 1;
    }
    x
}

const DEG: f64 = std::f64::consts::PI / 180.0;
const ARCSEC: f64 = DEG / 3600.0;

/// The scale factors of NovAtel's RAWIMUSX table (OEM7 documentation; the same numbers as
/// `getImuRawScaleFactors` of NovAtel's novatel_oem7_driver, MIT licence, which converts
/// feet with 1/3.2808 where this uses the exact 0.3048 m, 1.3e-5 apart).
pub const IMU_TYPES: &[ImuType] = &[
    increment(1, "HG1700_AG11", p2(33), p2(27) * FOOT),
    increment(4, "HG1700_AG17", p2(33), p2(26) * FOOT),
    increment(5, "HG1900_CA29", p2(33), p2(27) * FOOT),
    increment(8, "LN200", p2(19), p2(14)),
    increment(11, "HG1700_AG58", p2(33), p2(27) * FOOT),
    increment(12, "HG1700_AG62", p2(33), p2(26) * FOOT),
    increment(13, "IMAR_FSAS", 0.1 * p2(8) * ARCSEC, 0.05 * p2(15)),
    increment(16, "KVH_COTS", 0.1 / (3600.0 * 256.0), 0.05 * p2(15)),
    increment(20, "HG1930_AA99", p2(33), p2(27) * FOOT),
    increment(26, "ISA100C", 1e-9, 2e-8),
    increment(27, "HG1900_CA50", p2(33), p2(27) * FOOT),
    increment(28, "HG1930_CA50", p2(33), p2(27) * FOOT),
    increment(31, "ADIS16488", 720.0 * p2(31) * DEG, 200.0 * p2(31)),
    increment(32, "STIM300", p2(21) * DEG, p2(22)),
    increment(33, "KVH_1750", 0.1 / (3600.0 * 256.0), 0.05 * p2(15)),
    rate(
        41,
        "EPSON_G320",
        0.008 * p2(16) * DEG,
        0.2 * p2(16) * ONE_G / 1000.0,
    ),
    increment(52, "LITEF_MICROIMU", 1e-9, 2e-8),
    increment(56, "STIM300D", p2(21) * DEG, p2(22)),
    increment(58, "HG4930_AN01", p2(33), p2(29)),
    rate(
        61,
        "EPSON_G370",
        0.0151515 * p2(16) * DEG,
        0.4 * p2(16) * ONE_G / 1000.0,
    ),
    rate(
        62,
        "EPSON_G320_200HZ",
        0.008 * p2(16) * DEG,
        0.2 * p2(16) * ONE_G / 1000.0,
    ),
    increment(68, "HG4930_AN04", p2(33), p2(29)),
    increment(69, "HG4930_AN04_400HZ", p2(33), p2(29)),
];

/// The IMU type named `name` (NovAtel's name, any case) or numbered `name`.
pub fn imu_type(name: &str) -> Option<&'static ImuType> {
    let code: Option<u32> = name.parse().ok();
    IMU_TYPES
        .iter()
        .find(|t| Some(t.code) == code || t.name.eq_ignore_ascii_case(name))
}

/// The CRC-32 table of NovAtel's algorithm (the reflected polynomial 0xEDB88320).
const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// NovAtel's CRC-32 of `bytes`: start 0, no final inversion.
pub fn crc32(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0u32, |crc, &b| {
        (crc >> 8) ^ CRC_TABLE[((crc ^ u32::from(b)) & 0xff) as usize]
    })
}

/// True when the first line of `head` (a file's first bytes) is a NovAtel ASCII log: `#` or
/// `%`, a log name ending in `A`, a comma, a `;` ending the header, and `*` before 8 hex
/// digits (when the line ends within `head`).
pub fn looks_like(head: &[u8]) -> bool {
    let end = head.iter().position(|&b| b == b'\n');
    let line = trim_cr(&head[..end.unwrap_or(head.len())]);
    let (Some(&sync), Some(comma)) = (line.first(), line.iter().position(|&b| b == b',')) else {
        return false;
    };
    // A line that begins with its comma has no sync byte and no name.
    let Some(name) = line.get(1..comma) else {
        return false;
    };
    let named = (sync == b'#' || sync == b'%')
        && name.len() >= 4
        && name.ends_with(b"A")
        && name
            .iter()
            .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit());
    let headed = line.contains(&b';');
    let crc = match end {
        Some(_) => line.len() > 9 && line[line.len() - 9] == b'*',
        None => true,
    };
    named && headed && crc
}

fn trim_cr(line: &[u8]) -> &[u8] {
    line.strip_suffix(b"\r").unwrap_or(line)
}

/// The RAWIMU logs read, and where their fields are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// RAWIMUSA, RAWIMUA: week, seconds, status, then the six values.
    Plain,
    /// RAWIMUSXA, RAWIMUXA: info, IMU type, week, seconds, status, then the six values.
    Extended,
}

fn kind(name: &str) -> Option<Kind> {
    match name {
        "RAWIMUSA" | "RAWIMUA" => Some(Kind::Plain),
        "RAWIMUSXA" | "RAWIMUXA" => Some(Kind::Extended),
        _ => None,
    }
}

/// Why a line was not read.
enum Skip {
    /// Its CRC did not match (or it had none).
    Crc,
    /// A log other than a RAWIMU one, by name.
    Other(String),
}

/// One RAWIMU line's sample: IMU type (extended logs), GPS week and seconds, the counts
/// (accelerometer then gyroscope) in the sensor's x, y, z.
struct Line {
    imu_type: Option<u32>,
    week: u32,
    seconds: f64,
    accel: Vector3<f64>,
    gyro: Vector3<f64>,
}

/// Parses one line (without its line end); an error text for a line whose CRC held but
/// whose fields are wrong.
fn parse(line: &[u8]) -> std::result::Result<std::result::Result<Line, Skip>, String> {
    let star = match line.iter().rposition(|&b| b == b'*') {
        Some(s) if line.len() == s + 9 => s,
        _ => return Ok(Err(Skip::Crc)),
    };
    let stated = std::str::from_utf8(&line[star + 1..])
        .ok()
        .and_then(|h| u32::from_str_radix(h, 16).ok());
    if stated != Some(crc32(&line[1..star])) {
        return Ok(Err(Skip::Crc));
    }
    // The CRC held, so the bytes are what the receiver wrote: ASCII.
    let text = std::str::from_utf8(&line[1..star]).map_err(|_| "not ASCII".to_string())?;
    let (header, body) = text
        .split_once(';')
        .ok_or_else(|| "no ';' after the header".to_string())?;
    let name = header.split(',').next().unwrap_or_default();
    let Some(kind) = kind(name) else {
        return Ok(Err(Skip::Other(name.to_string())));
    };
    let fields: Vec<&str> = body.split(',').collect();
    let first = match kind {
        Kind::Plain => 0,
        Kind::Extended => 2,
    };
    if fields.len() != first + 9 {
        return Err(format!(
            "{name} has {} fields after its header, not {}",
            fields.len(),
            first + 9
        ));
    }
    let imu_type = match kind {
        Kind::Plain => None,
        Kind::Extended => Some(
            fields[1]
                .parse()
                .map_err(|_| format!("{name}: IMU type '{}' is not a number", fields[1]))?,
        ),
    };
    let week = fields[first]
        .parse()
        .map_err(|_| format!("{name}: GPS week '{}' is not a number", fields[first]))?;
    let seconds: f64 = fields[first + 1]
        .parse()
        .ok()
        .filter(|s: &f64| s.is_finite() && *s >= 0.0)
        .ok_or_else(|| format!("{name}: seconds '{}' is not a time", fields[first + 1]))?;
    let mut v = [0.0; 6];
    for (k, x) in v.iter_mut().enumerate() {
        let f = fields[first + 3 + k];
        *x = f
            .parse::<i64>()
            .map_err(|_| format!("{name}: value {} '{f}' is not an integer count", k + 1))?
            as f64;
    }
    // The log's order is z, −y, x for each sensor.
    Ok(Ok(Line {
        imu_type,
        week,
        seconds,
        accel: Vector3::new(v[2], -v[1], v[0]),
        gyro: Vector3::new(v[5], -v[4], v[3]),
    }))
}

/// Reads the NovAtel ASCII log `path` (named `file` in messages).
pub fn read(path: &Path, file: &str, how: &LogFormat) -> Result<Samples> {
    let bad = |message: String| Error::File {
        file: file.to_string(),
        message,
    };
    let bytes = super::map(path)?;
    let told = match &how.imu_type {
        Some(name) => Some(imu_type(name).ok_or_else(|| {
            bad(format!(
                "--imu-type {name} is not a NovAtel IMU type; one of: {}",
                IMU_TYPES
                    .iter()
                    .map(|t| format!("{} ({})", t.name, t.code))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?),
        None => None,
    };
    let (mut t, mut accel, mut gyro) = (Vec::new(), Vec::new(), Vec::new());
    let mut week0 = None;
    let mut logged_type: Option<u32> = None;
    let (mut lines, mut crc_bad, mut first_bad) = (0usize, 0usize, None);
    let mut others: Vec<(String, usize)> = Vec::new();
    // Other logs and bad lines come between the samples: their errors name the file's line.
    let mut numbers = super::LineNumbers::default();
    for (k, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = trim_cr(raw);
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        lines += 1;
        let got = parse(line).map_err(|why| bad(format!("line {}: {why}", k + 1)))?;
        let s = match got {
            Ok(s) => s,
            Err(Skip::Crc) => {
                crc_bad += 1;
                first_bad.get_or_insert(k + 1);
                continue;
            }
            Err(Skip::Other(name)) => {
                match others.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, c)) => *c += 1,
                    None => others.push((name, 1)),
                }
                continue;
            }
        };
        if let Some(code) = s.imu_type {
            match logged_type {
                None => logged_type = Some(code),
                Some(c) if c != code => {
                    return Err(bad(format!(
                        "line {}: IMU type {code}, but the lines before are of IMU type {c}: \
                         one IMU per file",
                        k + 1
                    )));
                }
                Some(_) => {}
            }
        }
        let w0 = *week0.get_or_insert(s.week);
        t.push(f64::from(s.week.wrapping_sub(w0)) * 604_800.0 + s.seconds);
        accel.push(s.accel);
        gyro.push(s.gyro);
        numbers.push(k + 1);
    }
    if crc_bad * 100 > lines {
        return Err(bad(format!(
            "{crc_bad} of {lines} lines fail their CRC-32 (the first: line {}): the file is \
             damaged, or it is not NovAtel ASCII",
            first_bad.unwrap_or(0)
        )));
    }
    let listed = || {
        others
            .iter()
            .map(|(n, c)| format!("{n} ({c})"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if t.is_empty() {
        return Err(bad(format!(
            "no RAWIMUSXA, RAWIMUSA, RAWIMUXA or RAWIMUA lines; the file has: {}",
            if others.is_empty() {
                "none with a good CRC".to_string()
            } else {
                listed()
            }
        )));
    }
    let ty = match (logged_type, told) {
        (Some(code), Some(told)) if code != told.code => {
            return Err(bad(format!(
                "the lines say IMU type {code}, but --imu-type says {} ({})",
                told.name, told.code
            )));
        }
        (Some(code), _) => imu_type(&code.to_string()).ok_or_else(|| {
            bad(format!(
                "IMU type {code} has no scale factors in accelcal's table (docs/logs.md); \
                 convert its counts with the IMU's documented scale and give a text log"
            ))
        })?,
        (None, Some(told)) => told,
        (None, None) => {
            return Err(bad(
                "RAWIMUSA and RAWIMUA lines do not say which IMU they come from, and the scale \
                 of their counts is the IMU's: give --imu-type NAME (docs/logs.md lists them), \
                 or log RAWIMUSXA, which says it"
                    .into(),
            ));
        }
    };
    let (per_s, unit_note) = match ty.count {
        Count::Increment { gyro: g, accel: a } => {
            if t.len() < 2 {
                return Err(bad(
                    "one sample: increments need a sample step to become rates".into(),
                ));
            }
            let step = median_step(&t);
            if !(step > 0.0) {
                return Err(bad("the lines' times do not advance".into()));
            }
            (
                (g / step, a / step),
                format!("increments over the {step:.6} s median step"),
            )
        }
        Count::Rate { gyro: g, accel: a } => ((g, a), "rates".to_string()),
    };
    for v in &mut accel {
        *v *= per_s.1;
    }
    for v in &mut gyro {
        *v *= per_s.0;
    }
    let n = t.len();
    let mut said = format!(
        "{file}: NovAtel RAWIMU lines of an {} (IMU type {}; {}; {unit_note})",
        ty.name,
        ty.code,
        counted(n, t[0], t[n - 1])
    );
    if crc_bad > 0 {
        said += &format!(
            "; {crc_bad} line{} failed the CRC-32 and {} skipped (the first: line {})",
            if crc_bad == 1 { "" } else { "s" },
            if crc_bad == 1 { "was" } else { "were" },
            first_bad.unwrap_or(0)
        );
    }
    if !others.is_empty() {
        said += &format!("; other logs skipped: {}", listed());
    }
    let notes = if crc_bad > 0 {
        vec![format!(
            "{file}: {crc_bad} line{} failed the CRC-32 and {} skipped (the first: line {}); \
             the counts of the others are whole, so the rates are unaffected",
            if crc_bad == 1 { "" } else { "s" },
            if crc_bad == 1 { "was" } else { "were" },
            first_bad.unwrap_or(0)
        )]
    } else {
        Vec::new()
    };
    Ok(Samples {
        t,
        accel,
        gyro: Some(gyro),
        said,
        notes,
        lines: Some(numbers),
        ..Samples::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lines of NovAtel's own framer tests (novatel_edie, `SHORT_ASCII_COMPLETE`, and a
    /// published RAWIMUSXA of an iMAR FSAS): their CRCs as the receiver wrote them.
    const HG1700: &str = "%RAWIMUSXA,1692,484620.664;00,11,1692,484620.664389000,00801503,\
                          43110635,-817242,-202184,-215194,-41188,-9895*a5db8c7b";
    const FSAS: &str = "%RAWIMUSXA,2075,507495.165;00,13,2075,507495.165000000,00000000,32068,\
                        -1612,-1320,256,1536,-255*dd88585c";

    #[test]
    fn the_crc_of_novatels_own_lines_holds_and_one_changed_digit_breaks_it() {
        for line in [HG1700, FSAS] {
            let (body, crc) = line[1..].split_once('*').unwrap();
            assert_eq!(format!("{:08x}", crc32(body.as_bytes())), crc, "{line}");
            assert!(parse(line.as_bytes()).unwrap().is_ok());
            // The last value's last digit changed by one.
            let mut changed = line.as_bytes().to_vec();
            let at = line.len() - 10;
            changed[at] = if changed[at] == b'5' { b'6' } else { b'5' };
            assert!(matches!(parse(&changed), Ok(Err(Skip::Crc))));
        }
        assert!(looks_like(HG1700.as_bytes()));
        assert!(looks_like(format!("{FSAS}\r\n{FSAS}").as_bytes()));
        assert!(!looks_like(b"#t,ax,ay,az\n0,1,2,3\n"));
        assert!(!looks_like(b"# DATA, recorded;  by hand\n"));
        // A first line that begins with its comma (the fuzz corpus found it panicking).
        assert!(!looks_like(b",ax,ay;az*00000000\n"));
        assert!(!looks_like(b","));
    }

    #[test]
    fn the_axes_are_mapped_from_z_minus_y_x() {
        let Ok(Ok(s)) = parse(HG1700.as_bytes()) else {
            panic!("parses");
        };
        // Fields: z 43110635, −y −817242, x −202184; gyro z −215194, −y −41188, x −9895.
        assert_eq!(s.accel, Vector3::new(-202_184.0, 817_242.0, 43_110_635.0));
        assert_eq!(s.gyro, Vector3::new(-9_895.0, 41_188.0, -215_194.0));
        assert_eq!(
            (s.imu_type, s.week, s.seconds),
            (Some(11), 1692, 484_620.664_389)
        );
        // An HG1700-AG58 at 100 Hz: 43110635 counts of 2^-27 ft/s per 0.01 s is 9.79 m/s².
        let a = 43_110_635.0 * p2(27) * FOOT / 0.01;
        assert!((a - 9.790).abs() < 1e-3, "{a}");
    }

    #[test]
    fn the_table_has_each_code_once_and_names_find_their_type() {
        for (i, a) in IMU_TYPES.iter().enumerate() {
            assert!(
                IMU_TYPES[i + 1..]
                    .iter()
                    .all(|b| b.code != a.code && b.name != a.name)
            );
        }
        assert_eq!(imu_type("isa100c").unwrap().code, 26);
        assert_eq!(imu_type("58").unwrap().name, "HG4930_AN01");
        assert!(imu_type("HG9999").is_none());
        // 2^-33 rad is the HG1700's published 1.16415321826934814453e-10 rad per count.
        assert_eq!(p2(33), 1.164_153_218_269_348_1e-10);
    }
}
