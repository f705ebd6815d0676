//! PX4 ULog (`.ulg`), read from its documented format (docs.px4.io, "ULog File Format"): a
//! 16-byte header, then messages of `u16 size, u8 type, payload`. Definitions ('F' formats
//! of each topic's struct) come first; 'A' subscribes a topic instance to a message id and
//! 'D' carries one sample of it. Appended data (the header's flag bits) and dropouts ('O')
//! are handled as pyulog handles them: each appended section is read up to its offset, and
//! a dropout is a gap in the times, counted and said.
//!
//! Topics: `sensor_combined` by default (`gyro_rad`, `accelerometer_m_s2` at `timestamp`);
//! `sensor_accel` (and `sensor_gyro`) of an instance with `--instance N`, their `x, y, z` at
//! `timestamp_sample` and their `device_id` kept.
//!
//! The magnetometer (gauss, PX4's unit) beside them: `sensor_combined.magnetometer_ga` where
//! the struct has it (PX4 before 1.9, held there for each sample), else `vehicle_magnetometer`
//! instance 0 (`magnetometer_ga`) beside `sensor_combined`, and `sensor_mag` of the same
//! instance (`x, y, z`, its `device_id`) beside `sensor_accel`; each sample the nearest
//! magnetometer sample ([`super::topics::hold`]). The temperature (°C) of `sensor_accel`
//! is kept as the column `temp`.

use super::{Column, DeviceIds, Samples, counted, mag_columns};
use crate::error::{Error, Result};
use crate::io::log::LogFormat;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

/// The first 7 bytes of every ULog file.
pub const MAGIC: &[u8] = b"ULog\x01\x12\x35";

/// The topics of PX4's IMU samples.
const IMU_TOPICS: &[&str] = &[
    "sensor_combined",
    "sensor_accel",
    "sensor_gyro",
    "sensor_mag",
    "vehicle_magnetometer",
];

/// The bit of the first incompatible flag byte that says data were appended.
const DATA_APPENDED: u8 = 1;

/// One field of a topic's struct.
#[derive(Clone, Debug)]
struct Field {
    ty: String,
    count: usize,
    name: String,
}

/// Where a sample's fields are in a 'D' payload (after its 2-byte message id).
#[derive(Clone, Debug)]
enum Layout {
    /// sensor_combined: time, gyroscope, accelerometer, and the magnetometer when the struct
    /// has one.
    Combined {
        t: usize,
        gyro: usize,
        accel: usize,
        mag: Option<usize>,
    },
    /// sensor_accel, sensor_gyro, sensor_mag or vehicle_magnetometer: time, x y z, and the
    /// device id and temperature when present.
    Single {
        sensor: Sensor,
        t: usize,
        xyz: usize,
        device_id: Option<usize>,
        temperature: Option<usize>,
    },
}

/// Which sensor a [`Layout::Single`] topic samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sensor {
    Accel,
    Gyro,
    Mag,
}

/// A subscribed topic instance and what was seen of it.
#[derive(Clone, Debug)]
struct Subscription {
    name: String,
    instance: u8,
    /// Offset of `timestamp` (µs) in the payload, when the struct has one.
    timestamp: Option<usize>,
    count: usize,
    first_us: Option<u64>,
    last_us: u64,
}

/// Which topics are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Wanted {
    Combined,
    Accel { gyro: bool },
}

/// Reads `sensor_combined`, or `sensor_accel` (+ `sensor_gyro`) of `--instance N`.
pub(super) fn read(path: &Path, file: &str, how: &LogFormat) -> Result<Samples> {
    let topics: Vec<&str> = how.topics.iter().map(String::as_str).collect();
    let wanted = match (topics.as_slice(), how.instance) {
        ([], None) | (["sensor_combined"], None) => Wanted::Combined,
        ([], Some(_)) | (["sensor_accel", "sensor_gyro"] | ["sensor_gyro", "sensor_accel"], _) => {
            Wanted::Accel { gyro: true }
        }
        (["sensor_accel"], _) => Wanted::Accel { gyro: false },
        (["sensor_combined"], Some(_)) => {
            return Err(bad(
                file,
                "sensor_combined has one instance: --instance is for sensor_accel and \
                 sensor_gyro",
            ));
        }
        _ => {
            return Err(bad(
                file,
                "a ULog is read from sensor_combined (the default), or from sensor_accel and \
                 sensor_gyro of one --instance N (--topic sensor_accel alone: no gyroscope)",
            ));
        }
    };
    let instance = how.instance.unwrap_or(0);
    let instance = u8::try_from(instance)
        .map_err(|_| bad(file, &format!("--instance {instance}: at most 255")))?;
    let f = std::fs::File::open(path).map_err(|error| Error::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let mut reader = Reader::new(file, BufReader::with_capacity(1 << 16, f));
    reader.run(wanted, instance)?;
    reader.samples(wanted, instance)
}

fn bad(file: &str, message: &str) -> Error {
    Error::File {
        file: file.to_string(),
        message: message.to_string(),
    }
}

/// The state of one pass over the file.
struct Reader<'a, R> {
    file: &'a str,
    input: R,
    pos: u64,
    formats: HashMap<String, Vec<Field>>,
    subscriptions: HashMap<u16, Subscription>,
    layouts: HashMap<u16, Layout>,
    appended: Vec<u64>,
    dropouts: usize,
    dropout_ms: u64,
    unknown_ids: usize,
    t: Vec<f64>,
    accel: Vec<Vector3<f64>>,
    gyro_t: Vec<f64>,
    gyro: Vec<Vector3<f64>>,
    /// The magnetometer held in sensor_combined, one per sample.
    mag_inline: Vec<Vector3<f64>>,
    /// The magnetometer's own samples (sensor_mag, vehicle_magnetometer) and its topic.
    mag_t: Vec<f64>,
    mag: Vec<Vector3<f64>>,
    mag_topic: String,
    /// sensor_accel's temperature, one per sample.
    temp: Vec<f64>,
    device_ids: DeviceIds,
}

impl<'a, R: Read + Seek> Reader<'a, R> {
    fn new(file: &'a str, input: R) -> Self {
        Reader {
            file,
            input,
            pos: 0,
            formats: HashMap::new(),
            subscriptions: HashMap::new(),
            layouts: HashMap::new(),
            appended: Vec::new(),
            dropouts: 0,
            dropout_ms: 0,
            unknown_ids: 0,
            t: Vec::new(),
            accel: Vec::new(),
            gyro_t: Vec::new(),
            gyro: Vec::new(),
            mag_inline: Vec::new(),
            mag_t: Vec::new(),
            mag: Vec::new(),
            mag_topic: String::new(),
            temp: Vec::new(),
            device_ids: DeviceIds::default(),
        }
    }

    fn corrupt(&self, what: &str) -> Error {
        bad(self.file, &format!("byte {}: {what}", self.pos))
    }

    /// Reads exactly `buf.len()` bytes; false at a clean or cut end of file.
    fn fill(&mut self, buf: &mut [u8]) -> Result<bool> {
        let mut n = 0;
        while n < buf.len() {
            match self.input.read(&mut buf[n..]) {
                Ok(0) => return Ok(false),
                Ok(k) => n += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(error) => {
                    return Err(Error::Io {
                        path: self.file.into(),
                        error,
                    });
                }
            }
        }
        self.pos += buf.len() as u64;
        Ok(true)
    }

    /// The whole file: header, then every message, section by section when data were
    /// appended.
    fn run(&mut self, wanted: Wanted, instance: u8) -> Result<()> {
        let mut header = [0u8; 16];
        if !self.fill(&mut header)? || !header.starts_with(MAGIC) {
            return Err(self.corrupt("not a ULog file (the header is cut or wrong)"));
        }
        let mut payload = Vec::new();
        // pyulog reads each appended section up to the next offset, a message that runs past
        // it being dropped, then continues at the offset; the last section runs to the end.
        let mut until = None;
        let mut next_offset = 0;
        loop {
            let mut head = [0u8; 3];
            if !self.fill(&mut head)? {
                break;
            }
            let size = u16::from_le_bytes([head[0], head[1]]) as usize;
            payload.resize(size, 0);
            if !self.fill(&mut payload)? {
                break; // a cut last message, as a logger that lost power leaves it
            }
            if let Some(end) = until
                && self.pos > end
            {
                self.seek(end)?;
                next_offset += 1;
                until = self.appended.get(next_offset).copied();
                continue;
            }
            self.message(head[2], &payload, wanted, instance)?;
            if head[2] == b'B' && until.is_none() {
                until = self.appended.first().copied();
            }
        }
        Ok(())
    }

    fn seek(&mut self, to: u64) -> Result<()> {
        self.input
            .seek(SeekFrom::Start(to))
            .map_err(|error| Error::Io {
                path: self.file.into(),
                error,
            })?;
        self.pos = to;
        Ok(())
    }

    fn message(&mut self, kind: u8, p: &[u8], wanted: Wanted, instance: u8) -> Result<()> {
        match kind {
            b'B' => self.flag_bits(p),
            b'F' => self.format(p),
            b'A' => self.subscribe(p, wanted, instance),
            b'D' => self.data(p),
            b'O' if p.len() >= 2 => {
                self.dropouts += 1;
                self.dropout_ms += u64::from(u16::from_le_bytes([p[0], p[1]]));
                Ok(())
            }
            // Info, parameters, log text, sync, unsubscribe, and types a later version may add
            // (the format says a reader skips what it does not know).
            _ => Ok(()),
        }
    }

    fn flag_bits(&mut self, p: &[u8]) -> Result<()> {
        if p.len() < 40 {
            return Err(self.corrupt("flag bits message shorter than 40 bytes"));
        }
        let incompat = &p[8..16];
        if incompat[0] & !DATA_APPENDED != 0 || incompat[1..].iter().any(|&b| b != 0) {
            return Err(self.corrupt(
                "the file sets an incompatible flag this reader does not know (a newer ULog \
                 version): convert it with a current pyulog (ulog2csv)",
            ));
        }
        if incompat[0] & DATA_APPENDED != 0 {
            self.appended = (0..3)
                .map(|k| u64::from_le_bytes(p[16 + 8 * k..24 + 8 * k].try_into().unwrap()))
                .filter(|&o| o > 0)
                .collect();
        }
        Ok(())
    }

    /// 'F': `name:type field;type[n] field;…`.
    fn format(&mut self, p: &[u8]) -> Result<()> {
        let text = std::str::from_utf8(p).map_err(|_| self.corrupt("format not UTF-8"))?;
        let Some((name, fields)) = text.split_once(':') else {
            return Err(self.corrupt("format without ':'"));
        };
        let mut parsed = Vec::new();
        for f in fields.split(';').filter(|f| !f.is_empty()) {
            let Some((ty, field)) = f.split_once(' ') else {
                return Err(self.corrupt(&format!("format {name}: field '{f}' without a name")));
            };
            let (ty, count) = match ty.split_once('[') {
                Some((ty, n)) => {
                    let n = n.trim_end_matches(']').parse().map_err(|_| {
                        self.corrupt(&format!("format {name}: bad array size in '{f}'"))
                    })?;
                    (ty, n)
                }
                None => (ty, 1),
            };
            parsed.push(Field {
                ty: ty.to_string(),
                count,
                name: field.to_string(),
            });
        }
        self.formats.insert(name.to_string(), parsed);
        Ok(())
    }

    /// Size in bytes of one value of `ty` (nested types by their formats).
    fn size_of(&self, ty: &str, depth: usize) -> Option<usize> {
        Some(match ty {
            "int8_t" | "uint8_t" | "bool" | "char" => 1,
            "int16_t" | "uint16_t" => 2,
            "int32_t" | "uint32_t" | "float" => 4,
            "int64_t" | "uint64_t" | "double" => 8,
            nested if depth < 16 => {
                let fields = self.formats.get(nested)?;
                let mut size = 0;
                for f in fields {
                    size += self.size_of(&f.ty, depth + 1)? * f.count;
                }
                size
            }
            _ => return None,
        })
    }

    /// Offset of field `name` of type `ty` × `count` in the struct `format`, when present.
    fn offset(&self, format: &str, name: &str, ty: &str, count: usize) -> Result<Option<usize>> {
        let Some(fields) = self.formats.get(format) else {
            return Ok(None);
        };
        let mut at = 0;
        for f in fields {
            if f.name == name {
                if f.ty != ty || f.count != count {
                    return Err(self.corrupt(&format!(
                        "{format}.{name} is {}[{}], expected {ty}[{count}]",
                        f.ty, f.count
                    )));
                }
                return Ok(Some(at));
            }
            let size = self
                .size_of(&f.ty, 0)
                .ok_or_else(|| self.corrupt(&format!("{format}: unknown type '{}'", f.ty)))?;
            at += size * f.count;
        }
        Ok(None)
    }

    fn required(&self, format: &str, name: &str, ty: &str, count: usize) -> Result<usize> {
        self.offset(format, name, ty, count)?.ok_or_else(|| {
            bad(
                self.file,
                &format!("topic {format} has no field {name} (its format in this log)"),
            )
        })
    }

    /// 'A': `u8 instance, u16 id, name`.
    fn subscribe(&mut self, p: &[u8], wanted: Wanted, instance: u8) -> Result<()> {
        if p.len() < 3 {
            return Err(self.corrupt("subscription shorter than 3 bytes"));
        }
        let multi = p[0];
        let id = u16::from_le_bytes([p[1], p[2]]);
        let name = String::from_utf8_lossy(&p[3..]).into_owned();
        let timestamp = self.offset(&name, "timestamp", "uint64_t", 1)?;
        let layout = match (name.as_str(), wanted) {
            ("sensor_combined", Wanted::Combined) if multi == instance => Some(Layout::Combined {
                t: self.required(&name, "timestamp", "uint64_t", 1)?,
                gyro: self.required(&name, "gyro_rad", "float", 3)?,
                accel: self.required(&name, "accelerometer_m_s2", "float", 3)?,
                mag: self.offset(&name, "magnetometer_ga", "float", 3)?,
            }),
            // PX4 publishes one vehicle_magnetometer per magnetometer; the first is the one
            // its estimator starts on.
            ("vehicle_magnetometer", Wanted::Combined) if multi == 0 => Some(Layout::Single {
                sensor: Sensor::Mag,
                t: self.required(&name, "timestamp", "uint64_t", 1)?,
                xyz: self.required(&name, "magnetometer_ga", "float", 3)?,
                device_id: None,
                temperature: None,
            }),
            ("sensor_accel", Wanted::Accel { .. })
            | ("sensor_gyro", Wanted::Accel { gyro: true })
            | ("sensor_mag", Wanted::Accel { .. })
                if multi == instance =>
            {
                // The time the sample was taken, when the struct has it; `timestamp` is when
                // it was published.
                let t = match self.offset(&name, "timestamp_sample", "uint64_t", 1)? {
                    Some(t) => t,
                    None => self.required(&name, "timestamp", "uint64_t", 1)?,
                };
                let x = self.required(&name, "x", "float", 1)?;
                for (axis, at) in [("y", x + 4), ("z", x + 8)] {
                    if self.offset(&name, axis, "float", 1)? != Some(at) {
                        return Err(self.corrupt(&format!("{name}: x, y, z are not in sequence")));
                    }
                }
                let sensor = match name.as_str() {
                    "sensor_accel" => Sensor::Accel,
                    "sensor_gyro" => Sensor::Gyro,
                    _ => Sensor::Mag,
                };
                Some(Layout::Single {
                    sensor,
                    t,
                    xyz: x,
                    device_id: self.offset(&name, "device_id", "uint32_t", 1)?,
                    temperature: self.offset(&name, "temperature", "float", 1)?,
                })
            }
            _ => None,
        };
        if let Some(Layout::Single {
            sensor: Sensor::Mag,
            ..
        }) = layout
        {
            self.mag_topic = format!("{name} instance {multi}");
        }
        if let Some(layout) = layout {
            self.layouts.insert(id, layout);
        }
        self.subscriptions.insert(
            id,
            Subscription {
                name,
                instance: multi,
                timestamp,
                count: 0,
                first_us: None,
                last_us: 0,
            },
        );
        Ok(())
    }

    /// 'D': `u16 id, struct`.
    fn data(&mut self, p: &[u8]) -> Result<()> {
        if p.len() < 2 {
            return Err(self.corrupt("data message shorter than 2 bytes"));
        }
        let id = u16::from_le_bytes([p[0], p[1]]);
        let body = &p[2..];
        let Some(sub) = self.subscriptions.get_mut(&id) else {
            // pyulog warns and goes on: the file is most likely corrupt there.
            self.unknown_ids += 1;
            return Ok(());
        };
        sub.count += 1;
        if let Some(at) = sub.timestamp
            && let Some(us) = u64_at(body, at)
        {
            sub.first_us.get_or_insert(us);
            sub.last_us = us;
        }
        let Some(layout) = self.layouts.get(&id) else {
            return Ok(());
        };
        let short = || Error::File {
            file: self.file.to_string(),
            message: format!(
                "byte {}: a sample of {} is shorter than its format",
                self.pos, self.subscriptions[&id].name
            ),
        };
        match *layout {
            Layout::Combined {
                t,
                gyro,
                accel,
                mag,
            } => {
                let (Some(us), Some(g), Some(a)) =
                    (u64_at(body, t), vec3_at(body, gyro), vec3_at(body, accel))
                else {
                    return Err(short());
                };
                if let Some(at) = mag {
                    self.mag_inline.push(vec3_at(body, at).ok_or_else(short)?);
                }
                self.t.push(seconds(us));
                self.gyro.push(g);
                self.accel.push(a);
            }
            Layout::Single {
                sensor,
                t,
                xyz,
                device_id,
                temperature,
            } => {
                let (Some(us), Some(v)) = (u64_at(body, t), vec3_at(body, xyz)) else {
                    return Err(short());
                };
                let id = device_id.and_then(|at| u32_at(body, at));
                match sensor {
                    Sensor::Gyro => {
                        self.gyro_t.push(seconds(us));
                        self.gyro.push(v);
                        self.device_ids.gyro = id.or(self.device_ids.gyro);
                    }
                    Sensor::Mag => {
                        self.mag_t.push(seconds(us));
                        self.mag.push(v);
                        self.device_ids.mag = id.or(self.device_ids.mag);
                    }
                    Sensor::Accel => {
                        self.t.push(seconds(us));
                        self.accel.push(v);
                        self.device_ids.accel = id.or(self.device_ids.accel);
                        if let Some(at) = temperature {
                            let c = body.get(at..at + 4).ok_or_else(short)?;
                            self.temp
                                .push(f64::from(f32::from_le_bytes(c.try_into().unwrap())));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The samples, with the sentence that says what was read, or an error listing the
    /// topics when the one wanted is absent.
    fn samples(self, wanted: Wanted, instance: u8) -> Result<Samples> {
        let accel_topic = match wanted {
            Wanted::Combined => "sensor_combined",
            Wanted::Accel { .. } => "sensor_accel",
        };
        if self.accel.is_empty() {
            return Err(bad(
                self.file,
                &format!(
                    "no samples of {accel_topic} instance {instance}; the log has {}",
                    self.listed()
                ),
            ));
        }
        let (first, last) = (self.t[0], self.t[self.t.len() - 1]);
        let mut said = format!(
            "{}: {accel_topic}{} ({})",
            self.file,
            if wanted == Wanted::Combined {
                String::new()
            } else {
                format!(" instance {instance}")
            },
            counted(self.accel.len(), first, last)
        );
        if let Some(id) = self.device_ids.accel {
            said += &format!(", device_id {id} (0x{id:06x})");
        }
        let mut beside_said = String::new();
        let columns = self.beside(&mut beside_said);
        let gyro = match wanted {
            Wanted::Combined => Some(self.gyro),
            Wanted::Accel { gyro: false } => None,
            Wanted::Accel { gyro: true } => {
                if self.gyro.is_empty() {
                    return Err(bad(
                        self.file,
                        &format!(
                            "no samples of sensor_gyro instance {instance} (give --topic \
                             sensor_accel to read the accelerometer alone); the log has {}",
                            self.listed()
                        ),
                    ));
                }
                said += &format!(" with sensor_gyro instance {instance}");
                Some(super::topics::pair(
                    self.file,
                    &self.t,
                    &self.gyro_t,
                    &self.gyro,
                )?)
            }
        };
        if self.dropouts > 0 {
            said += &format!(
                "; {} dropouts ({} ms in all) left gaps",
                self.dropouts, self.dropout_ms
            );
        }
        if self.unknown_ids > 0 {
            said += &format!(
                "; {} data messages of no subscribed topic were skipped (the file is corrupt \
                 there)",
                self.unknown_ids
            );
        }
        said += &beside_said;
        Ok(Samples {
            t: self.t,
            accel: self.accel,
            gyro,
            said,
            device_ids: self.device_ids,
            columns,
            notes: Vec::new(),
            lines: None,
        })
    }

    /// The magnetometer's and the temperature's columns, with what was read said (or why
    /// not).
    fn beside(&self, said: &mut String) -> Vec<Column> {
        let mut columns = Vec::new();
        if !self.mag_inline.is_empty() {
            *said += ", magnetometer from sensor_combined.magnetometer_ga (G)";
            columns.extend(mag_columns(
                &self.mag_inline,
                "G",
                "sensor_combined.magnetometer_ga",
            ));
        } else if !self.mag.is_empty() {
            match super::topics::hold(&self.t, &self.mag_t, &self.mag) {
                Ok(values) => {
                    *said += &format!(", magnetometer from {} (G)", self.mag_topic);
                    columns.extend(mag_columns(&values, "G", &self.mag_topic));
                }
                Err(why) => *said += &format!("; magnetometer {} left out: {why}", self.mag_topic),
            }
        }
        // A sensor that has no thermometer reports NaN (PX4's sensor_mag does).
        if !self.temp.is_empty() && self.temp.iter().all(|c| c.is_finite()) {
            let (lo, hi) = self
                .temp
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &c| {
                    (lo.min(c), hi.max(c))
                });
            *said += &format!(", temperature {lo:.1} to {hi:.1} °C");
            columns.push(Column {
                name: "temp",
                unit: "°C",
                from: "sensor_accel.temperature".into(),
                values: self.temp.clone(),
            });
        }
        columns
    }

    /// The log's IMU topics with their instance, count and rate.
    fn listed(&self) -> String {
        let mut subs: Vec<&Subscription> = self
            .subscriptions
            .values()
            .filter(|s| IMU_TOPICS.contains(&s.name.as_str()))
            .collect();
        subs.sort_by(|a, b| (&a.name, a.instance).cmp(&(&b.name, b.instance)));
        let list: Vec<String> = subs
            .iter()
            .map(|s| match s.first_us {
                Some(first) => format!(
                    "{} instance {} ({})",
                    s.name,
                    s.instance,
                    counted(s.count, seconds(first), seconds(s.last_us))
                ),
                None => format!("{} instance {} ({} samples)", s.name, s.instance, s.count),
            })
            .collect();
        if list.is_empty() {
            "none of sensor_combined, sensor_accel, sensor_gyro".into()
        } else {
            list.join(", ")
        }
    }
}

/// µs to s, correctly rounded (as numpy's `timestamp / 1e6`).
fn seconds(us: u64) -> f64 {
    us as f64 / 1e6
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

fn vec3_at(b: &[u8], at: usize) -> Option<Vector3<f64>> {
    let f = |k: usize| -> Option<f64> {
        let bytes = b.get(at + 4 * k..at + 4 * k + 4)?;
        Some(f64::from(f32::from_le_bytes(bytes.try_into().ok()?)))
    };
    Some(Vector3::new(f(0)?, f(1)?, f(2)?))
}
