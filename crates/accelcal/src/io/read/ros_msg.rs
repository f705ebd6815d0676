//! `sensor_msgs/Imu` as ROS 1 serializes it (little-endian, packed) and as ROS 2 does (CDR:
//! a 4-byte encapsulation header, then each primitive aligned to its size), and the samples
//! gathered from the chosen topics.

use super::topics::{Kind, Topic, choose, hold, pair};
use super::{Column, DeviceIds, Samples, counted, mag_columns};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::borrow::Cow;

/// One `sensor_msgs/Imu` message: the header stamp and the two vectors that accelcal reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Imu {
    /// Header stamp (ns since the epoch, or since boot for a sim clock).
    pub stamp_ns: i64,
    /// `angular_velocity` (rad/s).
    pub gyro: Vector3<f64>,
    /// True unless `angular_velocity_covariance[0]` is −1, ROS's mark of a field not filled.
    pub has_gyro: bool,
    /// `linear_acceleration` (m/s²).
    pub accel: Vector3<f64>,
    /// True unless `linear_acceleration_covariance[0]` is −1.
    pub has_accel: bool,
}

/// A message's header stamp and the body after the header, its float64s little-endian.
#[derive(Clone, Debug, PartialEq)]
pub struct Stamped<'a> {
    /// Header stamp (ns).
    pub stamp_ns: i64,
    /// The bytes after the header (`frame_id`), 8-aligned in CDR.
    pub body: Cow<'a, [u8]>,
}

impl Stamped<'_> {
    /// The float64 at position `k` of the body (every field after the header of the messages
    /// read here is a float64).
    fn f64(&self, k: usize) -> Option<f64> {
        Some(f64::from_le_bytes(
            self.body.get(8 * k..8 * k + 8)?.try_into().ok()?,
        ))
    }

    fn vector(&self, k: usize) -> Option<Vector3<f64>> {
        Some(Vector3::new(
            self.f64(k)?,
            self.f64(k + 1)?,
            self.f64(k + 2)?,
        ))
    }

    /// The body, when it holds at least `n` float64s: a message cut anywhere, even in the
    /// covariance read last of all, is not a sample.
    fn holding(self, n: usize) -> Option<Self> {
        (self.body.len() >= 8 * n).then_some(self)
    }
}

fn stamp(sec: i64, nsec: u32) -> Option<i64> {
    if nsec >= 1_000_000_000 {
        return None;
    }
    Some(sec.checked_mul(1_000_000_000)? + i64::from(nsec))
}

/// A ROS 1 message: `u32 seq, u32 sec, u32 nsec, string frame_id`, then the body.
pub fn stamped_ros1(data: &[u8]) -> Option<Stamped<'_>> {
    let u32_at = |at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(data.get(at..at + 4)?.try_into().ok()?))
    };
    let len = u32_at(12)? as usize;
    let body = data.get(16usize.checked_add(len)?..)?;
    Some(Stamped {
        stamp_ns: stamp(i64::from(u32_at(4)?), u32_at(8)?)?,
        body: Cow::Borrowed(body),
    })
}

/// A ROS 2 CDR message (little- or big-endian): `i32 sec, u32 nanosec, string frame_id`
/// (length with its NUL), then the body aligned to 8 bytes from the end of the encapsulation
/// header; a big-endian body is turned little-endian word by word.
pub fn stamped_cdr(data: &[u8]) -> Option<Stamped<'_>> {
    let little = match data.get(..2)? {
        [0, 1] => true,
        [0, 0] => false,
        _ => return None,
    };
    let b = data.get(4..)?;
    let u32_at = |at: usize| -> Option<u32> {
        let bytes: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
        Some(if little {
            u32::from_le_bytes(bytes)
        } else {
            u32::from_be_bytes(bytes)
        })
    };
    let stamp_ns = stamp(i64::from(u32_at(0)? as i32), u32_at(4)?)?;
    let len = u32_at(8)? as usize;
    let at = 12usize.checked_add(len)?.next_multiple_of(8);
    let body = b.get(at..)?;
    let body = if little {
        Cow::Borrowed(body)
    } else {
        let mut swapped = body.to_vec();
        for word in swapped.chunks_exact_mut(8) {
            word.reverse();
        }
        Cow::Owned(swapped)
    };
    Some(Stamped { stamp_ns, body })
}

/// Float64s of a body: an Imu's are orientation (4), its covariance (9), angular velocity
/// (3), its covariance, linear acceleration (3), its covariance.
const IMU_GYRO: usize = 4 + 9;
const IMU_ACCEL: usize = IMU_GYRO + 3 + 9;
const IMU_LEN: usize = IMU_ACCEL + 3 + 9;

/// The Imu of a message's header and body.
pub fn imu(m: Stamped<'_>) -> Option<Imu> {
    let m = m.holding(IMU_LEN)?;
    Some(Imu {
        stamp_ns: m.stamp_ns,
        gyro: m.vector(IMU_GYRO)?,
        has_gyro: m.f64(IMU_GYRO + 3)? != -1.0,
        accel: m.vector(IMU_ACCEL)?,
        has_accel: m.f64(IMU_ACCEL + 3)? != -1.0,
    })
}

/// A ROS 1 `sensor_msgs/Imu`.
pub fn imu_ros1(data: &[u8]) -> Option<Imu> {
    imu(stamped_ros1(data)?)
}

/// A ROS 2 (CDR) `sensor_msgs/msg/Imu`.
pub fn imu_cdr(data: &[u8]) -> Option<Imu> {
    imu(stamped_cdr(data)?)
}

/// The vector (or, for a thermometer, the value in `x`) of a `sensor_msgs/MagneticField`
/// (`magnetic_field`, then its covariance), `geometry_msgs/Vector3Stamped` (`vector`) or
/// `sensor_msgs/Temperature` (`temperature`, `variance`) message.
pub fn reading(kind: Kind, m: Stamped<'_>) -> Option<(i64, Vector3<f64>)> {
    let m = match kind {
        Kind::MagneticField => m.holding(3 + 9)?,
        Kind::Vector3Stamped => m.holding(3)?,
        Kind::Temperature => m.holding(2)?,
        Kind::Imu | Kind::Other => return None,
    };
    let v = match kind {
        Kind::Temperature => Vector3::new(m.f64(0)?, 0.0, 0.0),
        _ => m.vector(0)?,
    };
    Some((m.stamp_ns, v))
}

/// A magnetometer's or thermometer's topic being gathered.
#[derive(Debug)]
struct Beside {
    topic: Topic,
    kind: Kind,
    stamps: Vec<i64>,
    values: Vec<Vector3<f64>>,
}

/// The samples of the chosen topics as they arrive: the first topic gives the accelerometer
/// (and the gyroscope, when it is the only one), a second the gyroscope; the magnetometer's
/// and thermometer's topics are gathered beside them.
#[derive(Debug)]
pub struct Gather {
    topics: Vec<Topic>,
    why: String,
    stamps: [Vec<i64>; 2],
    accel: Vec<Vector3<f64>>,
    gyro: [Vec<Vector3<f64>>; 2],
    has_gyro: bool,
    has_accel: bool,
    beside: Vec<Beside>,
    notes: Vec<String>,
}

impl Gather {
    /// Gathers `topics` (one or two, as [`super::topics::choose`] gives them), chosen for the
    /// reason `why`; `expected` messages of the first are room reserved.
    pub fn new(topics: Vec<Topic>, why: String) -> Gather {
        let n = topics.first().map_or(0, |t| t.count);
        Gather {
            stamps: [Vec::with_capacity(n), Vec::new()],
            accel: Vec::with_capacity(n),
            gyro: [
                Vec::with_capacity(if topics.len() == 1 { n } else { 0 }),
                Vec::new(),
            ],
            topics,
            why,
            has_gyro: true,
            has_accel: true,
            beside: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Which of the chosen topics `name` is (0: accelerometer, 1: gyroscope), if either.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.topics.iter().position(|t| t.name == name)
    }

    /// Adds message `m` of topic `k` (from [`Gather::index`]).
    pub fn push(&mut self, k: usize, m: Imu) {
        self.stamps[k].push(m.stamp_ns);
        if k == 0 {
            self.accel.push(m.accel);
            self.has_accel &= m.has_accel;
        }
        if k == 1 || self.topics.len() == 1 {
            self.gyro[k].push(m.gyro);
            self.has_gyro &= m.has_gyro;
        }
    }

    /// The samples, times in s from the first accelerometer stamp, with the sentence that says
    /// what was read.
    pub fn finish(self, file: &str) -> Result<Samples> {
        let err = |message: String| Error::File {
            file: file.to_string(),
            message,
        };
        let name = &self.topics[0].name;
        if !self.has_accel {
            return Err(err(format!(
                "topic {name} marks its linear_acceleration as not filled (covariance −1): \
                 it has no accelerometer"
            )));
        }
        let Some(&origin) = self.stamps[0].first() else {
            return Err(err(format!("topic {name} has no messages")));
        };
        let seconds =
            |s: &[i64]| -> Vec<f64> { s.iter().map(|&ns| seconds_since(ns, origin)).collect() };
        let [stamps, gyro_stamps] = self.stamps;
        let t = into_seconds(stamps, origin);
        let mut said = format!(
            "{file}: topic {name} ({}, {}; {}), times from its header stamps",
            self.why,
            self.topics[0].ty,
            counted(t.len(), t[0], t[t.len() - 1])
        );
        let [g0, g1] = self.gyro;
        let gyro = if self.topics.len() == 2 {
            said += &format!(", gyroscope from {}", self.topics[1].name);
            let tg = into_seconds(gyro_stamps, origin);
            Some(pair(file, &t, &tg, &g1)?)
        } else if self.has_gyro && g0.iter().any(|g| *g != Vector3::zeros()) {
            Some(g0)
        } else {
            said += ", no gyroscope (its angular_velocity is empty)";
            None
        };
        let mut columns = Vec::new();
        for b in &self.beside {
            let what = if b.kind == Kind::Temperature {
                "temperature"
            } else {
                "magnetometer"
            };
            match hold(&t, &seconds(&b.stamps), &b.values) {
                Ok(values) => {
                    let unit = b.kind.unit();
                    said += &format!(", {what} from {} ({unit})", b.topic.name);
                    if b.kind == Kind::Temperature {
                        columns.push(Column {
                            name: "temp",
                            unit,
                            from: format!("{} temperature", b.topic.name),
                            values: values.iter().map(|v| v.x).collect(),
                        });
                    } else {
                        columns.extend(mag_columns(&values, unit, &b.topic.name));
                    }
                }
                Err(why) => said += &format!("; {what} {} left out: {why}", b.topic.name),
            }
        }
        for note in &self.notes {
            said += &format!("; {note}");
        }
        Ok(Samples {
            t,
            accel: self.accel,
            gyro,
            said,
            device_ids: DeviceIds::default(),
            columns,
            notes: Vec::new(),
            lines: None,
        })
    }
}

/// The time of the stamp `ns` in s after the stamp `origin` (exact differences in ns, then
/// one correctly rounded division: the same f64 whatever the stamps' epoch).
fn seconds_since(ns: i64, origin: i64) -> f64 {
    (ns - origin) as f64 / 1e9
}

/// The stamps as times in s after `origin`, converted in place: the collect reuses the
/// stamps' allocation (i64 and f64 have one size and alignment), so that a bag's reader peaks
/// at the log's 56 bytes a sample instead of holding the 8 of the stamps beside them.
fn into_seconds(stamps: Vec<i64>, origin: i64) -> Vec<f64> {
    stamps
        .into_iter()
        .map(|ns| seconds_since(ns, origin))
        .collect()
}

/// Messages of a bag, in file order: `each(f)` calls `f(topic, message number, bytes)` with
/// the topic's index in the bag's list of topics.
pub type EachMessage<'a> =
    dyn FnMut(&mut dyn FnMut(usize, usize, &[u8]) -> Result<()>) -> Result<()> + 'a;

/// What a topic of the bag is read for.
#[derive(Clone, Copy, Debug)]
enum Role {
    Imu(usize),
    Beside(usize),
}

/// The IMU samples of a bag whose `topics` are known, with its magnetometer and temperature:
/// the topics `asked` (`--topic`) or its one IMU topic (and its one MagneticField and one
/// Temperature topic), each message a ROS 2 CDR one when `cdr`, else ROS 1's. When the
/// choice fails because several IMU topics are there, a pass over them gives their rates for
/// the message.
pub fn read_topics(
    file: &str,
    mut topics: Vec<Topic>,
    asked: &[String],
    cdr: bool,
    each: &mut EachMessage<'_>,
) -> Result<Samples> {
    let stamped = if cdr { stamped_cdr } else { stamped_ros1 };
    let decode = |data: &[u8]| stamped(data).and_then(imu);
    let (beside, asked_imu, notes) = choose_beside(&topics, asked);
    let (chosen, why) = match choose(file, &topics, &asked_imu) {
        Ok(chosen) => chosen,
        Err(e) => {
            if topics.iter().filter(|t| t.is_imu()).count() < 2 || !asked_imu.is_empty() {
                return Err(e);
            }
            each(&mut |k, _, data| {
                if topics[k].is_imu()
                    && let Some(m) = decode(data)
                {
                    let t = m.stamp_ns as f64 / 1e9;
                    topics[k].span.get_or_insert((t, t)).1 = t;
                }
                Ok(())
            })?;
            choose(file, &topics, &asked_imu)?
        }
    };
    let mut gather = Gather::new(chosen, why);
    gather.notes = notes;
    gather.beside = beside
        .into_iter()
        .map(|k| Beside {
            topic: topics[k].clone(),
            kind: topics[k].kind(),
            stamps: Vec::with_capacity(topics[k].count),
            values: Vec::with_capacity(topics[k].count),
        })
        .collect();
    let wanted: Vec<Option<Role>> = topics
        .iter()
        .map(|t| match gather.index(&t.name) {
            Some(g) => Some(Role::Imu(g)),
            None => gather
                .beside
                .iter()
                .position(|b| b.topic.name == t.name)
                .map(Role::Beside),
        })
        .collect();
    each(&mut |k, index, data| {
        let invalid = || Error::File {
            file: file.to_string(),
            message: format!(
                "message {index} ({} bytes, on {}) is not a valid {}",
                data.len(),
                topics[k].name,
                topics[k].ty
            ),
        };
        match wanted[k] {
            None => {}
            Some(Role::Imu(g)) => gather.push(g, decode(data).ok_or_else(invalid)?),
            Some(Role::Beside(b)) => {
                let b = &mut gather.beside[b];
                let (ns, v) = stamped(data)
                    .and_then(|m| reading(b.kind, m))
                    .ok_or_else(invalid)?;
                b.stamps.push(ns);
                b.values.push(v);
            }
        }
        Ok(())
    })?;
    gather.finish(file)
}

/// The magnetometer's and thermometer's topics to read beside the IMU (indices into
/// `topics`), the `--topic` names left for the IMU, and what was not read and why.
/// Whether a topic is of a kind read beside the IMU.
type TopicTest = fn(&Topic) -> bool;

fn choose_beside(topics: &[Topic], asked: &[String]) -> (Vec<usize>, Vec<String>, Vec<String>) {
    let mut beside = Vec::new();
    let mut imu = Vec::new();
    for name in asked {
        match topics.iter().position(|t| &t.name == name) {
            Some(k) if topics[k].kind().is_beside() => beside.push(k),
            _ => imu.push(name.clone()),
        }
    }
    let mut notes = Vec::new();
    let magnetic = |k: &usize| topics[*k].kind().is_magnetic();
    // Without --topic for them: the one MagneticField topic (or else the one Vector3Stamped
    // topic named for a magnetometer), and the one Temperature topic.
    let kinds: [(&str, TopicTest); 3] = [
        ("sensor_msgs/MagneticField", |t| {
            t.kind() == Kind::MagneticField
        }),
        ("magnetometer Vector3Stamped", |t| {
            t.kind() == Kind::Vector3Stamped && t.name.to_lowercase().contains("mag")
        }),
        ("sensor_msgs/Temperature", |t| t.kind() == Kind::Temperature),
    ];
    let mut several_magnetic = false;
    for (k, (what, is)) in kinds.into_iter().enumerate() {
        let wanted_already = if k < 2 {
            several_magnetic || beside.iter().any(magnetic)
        } else {
            beside
                .iter()
                .any(|&b| topics[b].kind() == Kind::Temperature)
        };
        if wanted_already {
            continue;
        }
        let found: Vec<usize> = (0..topics.len()).filter(|&k| is(&topics[k])).collect();
        match found.as_slice() {
            [] => {}
            [one] => beside.push(*one),
            several => {
                several_magnetic |= k < 2;
                notes.push(format!(
                    "{} {what} topics ({}): none read; give --topic NAME for one",
                    several.len(),
                    several
                        .iter()
                        .map(|&k| topics[k].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            }
        }
    }
    (beside, imu, notes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An Imu body: orientation, covariances filled with `cov`, the two vectors.
    fn body(gyro: [f64; 3], accel: [f64; 3], cov: f64) -> Vec<u8> {
        let mut v = Vec::new();
        let mut put = |x: f64| v.extend_from_slice(&x.to_le_bytes());
        [0.0, 0.0, 0.0, 1.0].into_iter().for_each(&mut put);
        (0..9).for_each(|_| put(cov));
        gyro.into_iter().for_each(&mut put);
        (0..9).for_each(|_| put(cov));
        accel.into_iter().for_each(&mut put);
        (0..9).for_each(|_| put(cov));
        v
    }

    #[test]
    fn ros1_and_cdr_messages_decode_to_the_same_sample() {
        let mut ros1 = Vec::new();
        for x in [7u32, 1_326_899_528, 250_000_000, 4] {
            ros1.extend_from_slice(&x.to_le_bytes());
        }
        ros1.extend_from_slice(b"/imu");
        ros1.extend(body([0.1, -0.2, 0.3], [0.05, 0.04, 9.81], 0.0));
        let a = imu_ros1(&ros1).unwrap();
        assert_eq!(a.stamp_ns, 1_326_899_528_250_000_000);
        assert_eq!((a.gyro.y, a.accel.z, a.has_gyro), (-0.2, 9.81, true));
        // CDR: header 00 01 00 00; sec, nanosec, string "/imu\0" (5) → 17 bytes, padded to 24.
        let mut cdr = vec![0, 1, 0, 0];
        for x in [1_326_899_528u32, 250_000_000, 5] {
            cdr.extend_from_slice(&x.to_le_bytes());
        }
        cdr.extend_from_slice(b"/imu\0\0\0\0\0\0\0\0");
        cdr.extend(body([0.1, -0.2, 0.3], [0.05, 0.04, 9.81], -1.0));
        let b = imu_cdr(&cdr).unwrap();
        assert_eq!((b.stamp_ns, b.gyro, b.accel), (a.stamp_ns, a.gyro, a.accel));
        assert!(!b.has_gyro && !b.has_accel);
        assert_eq!(imu_cdr(&cdr[..cdr.len() - 1]), None);
        assert_eq!(imu_ros1(&ros1[..100]), None);
    }

    #[test]
    fn stamps_become_seconds_in_their_own_allocation() {
        let stamps: Vec<i64> = (0..1000)
            .map(|j| 1_735_000_000_123_456_789 + j * 5_000_000)
            .collect();
        let at = stamps.as_ptr() as usize;
        let t = into_seconds(stamps, 1_735_000_000_123_456_789);
        assert_eq!(t.as_ptr() as usize, at, "the stamps' memory was not reused");
        assert_eq!((t[0], t[1], t[999]), (0.0, 0.005, 4.995));
    }
}
