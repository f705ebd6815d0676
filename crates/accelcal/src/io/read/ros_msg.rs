//! `sensor_msgs/Imu` as ROS 1 serializes it (little-endian, packed) and as ROS 2 does (CDR:
//! a 4-byte encapsulation header, then each primitive aligned to its size), and the samples
//! gathered from the chosen topics.

use super::topics::{Topic, choose, pair};
use super::{Samples, counted};
use crate::error::{Error, Result};
use nalgebra::Vector3;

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

/// Bytes of `geometry_msgs/Quaternion` and a 3×3 covariance: what lies between the vectors.
const QUATERNION: usize = 32;
const COVARIANCE: usize = 72;
const VECTOR: usize = 24;

/// A ROS 1 message: `u32 seq, u32 sec, u32 nsec, string frame_id`, then the body.
pub fn imu_ros1(data: &[u8]) -> Option<Imu> {
    let sec = u32::from_le_bytes(data.get(4..8)?.try_into().ok()?);
    let nsec = u32::from_le_bytes(data.get(8..12)?.try_into().ok()?);
    let len = u32::from_le_bytes(data.get(12..16)?.try_into().ok()?) as usize;
    let body = 16usize.checked_add(len)?;
    imu_body(data, body, i64::from(sec), nsec)
}

/// A ROS 2 CDR message (little- or big-endian): `i32 sec, u32 nanosec, string frame_id`
/// (length with its NUL), then the body aligned to 8 bytes from the end of the encapsulation
/// header.
pub fn imu_cdr(data: &[u8]) -> Option<Imu> {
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
    let sec = u32_at(0)? as i32;
    let nsec = u32_at(4)?;
    let len = u32_at(8)? as usize;
    let body = 12usize.checked_add(len)?.next_multiple_of(8);
    if little {
        imu_body(b, body, i64::from(sec), nsec)
    } else {
        let mut swapped = b
            .get(..body + QUATERNION + 3 * COVARIANCE + 2 * VECTOR)?
            .to_vec();
        for word in swapped[body..].chunks_exact_mut(8) {
            word.reverse();
        }
        imu_body(&swapped, body, i64::from(sec), nsec)
    }
}

/// The vectors of an Imu body starting at `at` (orientation, its covariance, angular
/// velocity, its covariance, linear acceleration, its covariance), all little-endian f64.
fn imu_body(b: &[u8], at: usize, sec: i64, nsec: u32) -> Option<Imu> {
    let f = |at: usize| -> Option<f64> {
        Some(f64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
    };
    let v =
        |at: usize| -> Option<Vector3<f64>> { Some(Vector3::new(f(at)?, f(at + 8)?, f(at + 16)?)) };
    let gyro_at = at + QUATERNION + COVARIANCE;
    let accel_at = gyro_at + VECTOR + COVARIANCE;
    // A message cut anywhere, even in the covariance read last of all, is not a sample.
    b.get(at..accel_at + VECTOR + COVARIANCE)?;
    if nsec >= 1_000_000_000 {
        return None;
    }
    Some(Imu {
        stamp_ns: sec.checked_mul(1_000_000_000)? + i64::from(nsec),
        gyro: v(gyro_at)?,
        has_gyro: f(gyro_at + VECTOR)? != -1.0,
        accel: v(accel_at)?,
        has_accel: f(accel_at + VECTOR)? != -1.0,
    })
}

/// The samples of the chosen topics as they arrive: the first topic gives the accelerometer
/// (and the gyroscope, when it is the only one), a second the gyroscope.
#[derive(Debug)]
pub struct Gather {
    topics: Vec<Topic>,
    why: String,
    stamps: [Vec<i64>; 2],
    accel: Vec<Vector3<f64>>,
    gyro: [Vec<Vector3<f64>>; 2],
    has_gyro: bool,
    has_accel: bool,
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
            |s: &[i64]| -> Vec<f64> { s.iter().map(|&ns| (ns - origin) as f64 / 1e9).collect() };
        let t = seconds(&self.stamps[0]);
        let mut said = format!(
            "{file}: topic {name} ({}, {}; {}), times from its header stamps",
            self.why,
            self.topics[0].ty,
            counted(t.len(), t[0], t[t.len() - 1])
        );
        let [g0, g1] = self.gyro;
        let gyro = if self.topics.len() == 2 {
            said += &format!(", gyroscope from {}", self.topics[1].name);
            let tg = seconds(&self.stamps[1]);
            Some(pair(file, &t, &tg, &g1)?)
        } else if self.has_gyro && g0.iter().any(|g| *g != Vector3::zeros()) {
            Some(g0)
        } else {
            said += ", no gyroscope (its angular_velocity is empty)";
            None
        };
        Ok(Samples {
            t,
            accel: self.accel,
            gyro,
            said,
            device_id: None,
        })
    }
}

/// Messages of a bag, in file order: `each(f)` calls `f(topic, message number, bytes)` with
/// the topic's index in the bag's list of topics.
pub type EachMessage<'a> =
    dyn FnMut(&mut dyn FnMut(usize, usize, &[u8]) -> Result<()>) -> Result<()> + 'a;

/// The IMU samples of a bag whose `topics` are known: the topics `asked` (`--topic`) or its
/// one IMU topic, each message decoded by `decode`. When the choice fails because several
/// IMU topics are there, a pass over them gives their rates for the message.
pub fn read_topics(
    file: &str,
    mut topics: Vec<Topic>,
    asked: &[String],
    decode: fn(&[u8]) -> Option<Imu>,
    each: &mut EachMessage<'_>,
) -> Result<Samples> {
    let (chosen, why) = match choose(file, &topics, asked) {
        Ok(chosen) => chosen,
        Err(e) => {
            if topics.iter().filter(|t| t.is_imu()).count() < 2 || !asked.is_empty() {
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
            choose(file, &topics, asked)?
        }
    };
    let mut gather = Gather::new(chosen, why);
    let wanted: Vec<Option<usize>> = topics.iter().map(|t| gather.index(&t.name)).collect();
    each(&mut |k, index, data| {
        let Some(g) = wanted[k] else {
            return Ok(());
        };
        let m = decode(data).ok_or_else(|| Error::File {
            file: file.to_string(),
            message: format!(
                "message {index} ({} bytes, on {}) is not a valid sensor_msgs/Imu",
                data.len(),
                topics[k].name
            ),
        })?;
        gather.push(g, m);
        Ok(())
    })?;
    gather.finish(file)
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
}
