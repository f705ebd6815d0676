//! Strapdown inertial navigation for accelcal's navigation experiment (paper §7.2;
//! docs/navigation.md).
//!
//! - [`earth`]: the WGS-84 ellipsoid, radii of curvature, Somigliana normal gravity with the
//!   free-air correction, Earth and transport rates, and the eq. 19 position error.
//! - [`frames`]: vectors and rotations typed by frame (NED navigation frame, FRD body frame), so a
//!   frame mix-up does not compile.
//! - [`mechanization`]: the NED navigator (quaternion attitude with two-sample coning correction,
//!   velocity with Coriolis and transport rate, latitude/longitude, height held).
//! - [`alignment`]: analytic coarse alignment from mean specific force and angular rate.
//! - [`static_test`]: the static navigation test — a unit at rest, gyro bias and angle random walk,
//!   an accelerometer error supplied by the caller, and the position error every second.
//!
//! The crate depends on nothing else of accelcal and prints nothing.
//!
//! ```
//! use nalgebra::Vector3;
//! use sins::{Alignment, GyroErrors, StaticTestConfig, run_static_test};
//!
//! // The paper's place and gyros; a short run here, the experiment uses the default 24 h.
//! let config = StaticTestConfig {
//!     hours: 0.05,
//!     gyro: GyroErrors::from_deg_per_hour([0.01; 3], 0.001),
//!     alignment: Alignment::coarse_60s(),
//!     seed: 1,
//!     ..StaticTestConfig::default()
//! };
//! // The accelerometer error: true specific force (body, m/s²) to what the navigator sees.
//! let bias = Vector3::new(1e-4, 0.0, 0.0);
//! let result = run_static_test(&config, |f| f + bias)?;
//! assert_eq!(result.times_s.len(), 181); // every second, t = 0 … 180 s
//! assert!(result.final_error_nmi < 0.1);
//! # Ok::<(), sins::SinsError>(())
//! ```

#![warn(missing_docs)]

pub mod alignment;
pub mod earth;
pub mod error;
pub mod frames;
pub mod mechanization;
pub mod static_test;

pub use alignment::coarse_align;
pub use earth::{Geodetic, position_error_nmi};
pub use error::SinsError;
pub use frames::{Attitude, Body, BodyVector, Ned, NedVector, Rotation, Vector};
pub use mechanization::{NavState, Navigator};
pub use static_test::{
    Alignment, GyroErrors, StaticImu, StaticTestConfig, StaticTestResult, run_static_test,
};
