//! The crate's error type.

use thiserror::Error;

/// Why a configuration or an input was rejected.
///
/// The library never panics on bad configuration: every constructor that takes user values checks
/// them and returns one of these.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SinsError {
    /// A sample rate was not a finite number ≥ the stated minimum (Hz).
    #[error("sample rate must be finite and at least {min_hz} Hz, got {rate_hz} Hz")]
    InvalidRate {
        /// The rejected rate, Hz.
        rate_hz: f64,
        /// The smallest accepted rate, Hz.
        min_hz: f64,
    },
    /// A duration was not finite and positive, or was too long to simulate.
    #[error("{what} must be finite, positive and at most {max_s} s, got {value_s} s")]
    InvalidDuration {
        /// Which duration ("navigation duration", "alignment duration").
        what: &'static str,
        /// The rejected value, s.
        value_s: f64,
        /// The largest accepted value, s.
        max_s: f64,
    },
    /// A latitude was not finite or not strictly between −90° and +90° (the NED frame and the
    /// longitude rate are singular at the poles).
    #[error("latitude must be finite and strictly between -90° and 90°, got {latitude_deg}°")]
    InvalidLatitude {
        /// The rejected latitude, degrees.
        latitude_deg: f64,
    },
    /// A longitude or height was not finite, or the height was below the Earth's centre region.
    #[error("{what} is not valid: {value}")]
    InvalidPosition {
        /// Which quantity ("longitude", "height").
        what: &'static str,
        /// The rejected value (rad for longitude, m for height).
        value: f64,
    },
    /// A sensor error parameter was not finite (or an ARW was negative).
    #[error("sensor parameter {what} must be finite{extra}, got {value}")]
    InvalidSensorParameter {
        /// Which parameter.
        what: &'static str,
        /// An extra condition ("" or " and ≥ 0").
        extra: &'static str,
        /// The rejected value (in the parameter's documented unit).
        value: f64,
    },
    /// An attitude (or one of its angles) was not finite.
    #[error("attitude ({what}) must be finite, got {value} rad")]
    InvalidAttitude {
        /// Which quantity ("attitude quaternion", "roll", …).
        what: &'static str,
        /// The rejected value, rad.
        value: f64,
    },
    /// Coarse alignment needs a measurable gravity and Earth rate that are not parallel.
    #[error("coarse alignment is degenerate: {reason}")]
    DegenerateAlignment {
        /// What was degenerate.
        reason: &'static str,
    },
    /// The initial velocity was not finite.
    #[error("initial velocity must be finite, got [{0}, {1}, {2}] m/s")]
    InvalidVelocity(f64, f64, f64),
    /// The navigation solution became non-finite (inputs finite but absurdly large).
    #[error("the navigation solution diverged to a non-finite value")]
    Diverged,
    /// The accelerometer error function returned a non-finite specific force.
    #[error("the accelerometer error function returned a non-finite value")]
    NonFiniteAccelerometer,
}
