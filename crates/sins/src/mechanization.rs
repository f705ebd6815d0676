//! The NED strapdown mechanization (docs/navigation.md, Mechanization).
//!
//! One [`Navigator::step`] consumes one IMU sample and advances attitude, velocity and position by
//! one sample interval `T`:
//!
//! - **Attitude**: `q_b^n ← q_b^n ⊗ q(σ)`, where `σ = φ − C_n^b ω_in^n T` is the rotation vector of
//!   `ω_nb^b = ω_ib^b − C_n^b(ω_ie^n + ω_en^n)` and `φ = Δθ_k + (1/12) Δθ_{k−1} × Δθ_k` is the
//!   body rotation vector with the two-sample (current plus previous increment) coning
//!   correction. Using the previous increment keeps one attitude update per sample.
//! - **Velocity**: `v_k = v_{k−1} + [I − ½(ζ×)] C_b^n Δv_sf^b + [g^n − (2ω_ie^n + ω_en^n) × v] T`,
//!   where `Δv_sf^b = Δv_k + ½ Δθ_k × Δv_k + (1/12)(Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k)` carries the
//!   rotation and two-sample sculling corrections and `ζ = ω_in^n T`. The Coriolis and transport
//!   terms use the velocity extrapolated to mid-interval, `1.5 v_{k−1} − 0.5 v_{k−2}`.
//! - **Position**: `L += v̄_N T/(R_M + h)`, `λ += v̄_E T/((R_N + h) cos L)` with the trapezoidal mean
//!   velocity. The vertical channel is held: `h` stays at its initial value and `v_D = 0`
//!   (standard for static tests; a free vertical channel diverges).
//!
//! All Earth quantities (radii, gravity, rates) are evaluated at the start of the interval. The
//! step allocates nothing.

use crate::earth::{
    EARTH_RATE_RAD_S, Geodetic, normal_gravity_from_sin, radii_from_sin, transport_rate,
};
use crate::error::SinsError;
use crate::frames::{Attitude, BodyVector, NedVector};
use nalgebra::{Quaternion, UnitQuaternion};

/// Lowest accepted navigator rate, Hz: below it the small-angle expansions of the step lose
/// accuracy for anything but a unit at rest.
pub const MIN_NAV_RATE_HZ: f64 = 1.0;
/// Highest accepted navigator rate, Hz.
pub const MAX_NAV_RATE_HZ: f64 = 100_000.0;

/// The navigation solution at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// Attitude `C_b^n` (body FRD to NED).
    pub attitude: Attitude,
    /// Velocity over the Earth `v^n` resolved in NED, m/s.
    pub velocity: NedVector,
    /// Geodetic position (latitude, longitude in rad; height in m).
    pub position: Geodetic,
}

impl NavState {
    /// A unit at rest at `position` with attitude `attitude`.
    pub fn at_rest(attitude: Attitude, position: Geodetic) -> Self {
        Self {
            attitude,
            velocity: NedVector::zeros(),
            position,
        }
    }
}

/// A strapdown navigator running at a fixed sample rate.
#[derive(Debug, Clone)]
pub struct Navigator {
    state: NavState,
    dt_s: f64,
    prev_dtheta: BodyVector,
    prev_dv: BodyVector,
    prev_velocity: NedVector,
    steps: u64,
}

impl Navigator {
    /// A navigator starting from `initial` and fed samples at `rate_hz` (Hz).
    ///
    /// The vertical velocity of `initial` is set to zero (vertical channel held). Errors if the
    /// rate is outside [[`MIN_NAV_RATE_HZ`], [`MAX_NAV_RATE_HZ`]] or the velocity is not finite.
    pub fn new(initial: NavState, rate_hz: f64) -> Result<Self, SinsError> {
        if !rate_hz.is_finite() || !(MIN_NAV_RATE_HZ..=MAX_NAV_RATE_HZ).contains(&rate_hz) {
            return Err(SinsError::InvalidRate {
                rate_hz,
                min_hz: MIN_NAV_RATE_HZ,
            });
        }
        if !initial.velocity.is_finite() {
            let v = initial.velocity;
            return Err(SinsError::InvalidVelocity(v.x(), v.y(), v.z()));
        }
        let mut state = initial;
        state.velocity = NedVector::new(state.velocity.x(), state.velocity.y(), 0.0);
        Ok(Self {
            state,
            dt_s: 1.0 / rate_hz,
            // Zero history makes the first coning/sculling terms vanish, which is exact for the
            // constant rates of a static test and a first-order start otherwise.
            prev_dtheta: BodyVector::zeros(),
            prev_dv: BodyVector::zeros(),
            prev_velocity: state.velocity,
            steps: 0,
        })
    }

    /// The current navigation solution.
    #[inline]
    pub fn state(&self) -> &NavState {
        &self.state
    }

    /// The sample interval `T`, s.
    #[inline]
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Number of samples processed so far.
    #[inline]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Navigation time since the start, s (`steps · T`).
    #[inline]
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// Processes one sample given as mean rates over the interval: the angular rate `ω_ib^b`
    /// (rad/s) and the specific force `f^b` (m/s²), both in the body frame.
    #[inline]
    pub fn step(&mut self, angular_rate_rad_s: BodyVector, specific_force_m_s2: BodyVector) {
        let t = self.dt_s;
        self.step_increments(angular_rate_rad_s * t, specific_force_m_s2 * t);
    }

    /// Processes one sample given as increments over the interval: the angle increment `Δθ`
    /// (rad) and the velocity increment `Δv` (m/s), both in the body frame.
    pub fn step_increments(&mut self, dtheta_rad: BodyVector, dv_m_s: BodyVector) {
        let t = self.dt_s;
        let pos = self.state.position;
        let h = pos.height_m();
        let (sin_l, cos_l) = pos.latitude_rad().sin_cos();
        let radii = radii_from_sin(sin_l);
        let gravity = NedVector::new(0.0, 0.0, normal_gravity_from_sin(sin_l, h));

        let v_old = self.state.velocity;
        let v_mid = v_old * 1.5 - self.prev_velocity * 0.5;
        let w_ie = NedVector::new(EARTH_RATE_RAD_S * cos_l, 0.0, -EARTH_RATE_RAD_S * sin_l);
        let w_en = transport_rate(v_mid, &radii, h, sin_l / cos_l);
        let zeta = (w_ie + w_en) * t;

        let c_bn = self.state.attitude;

        // Velocity, with the attitude of the start of the interval.
        let rotation = dtheta_rad.cross(&dv_m_s) * 0.5;
        let sculling =
            (self.prev_dtheta.cross(&dv_m_s) + self.prev_dv.cross(&dtheta_rad)) * (1.0 / 12.0);
        let dv_n = c_bn.transform(dv_m_s + rotation + sculling);
        // The nav frame turns by ζ during the interval; resolving Δv at mid-interval cancels the
        // body-rotation term above for a unit at rest, which otherwise acts like a 2.5e-7 g bias.
        let dv_sf = dv_n - zeta.cross(&dv_n) * 0.5;
        let coriolis = (w_ie * 2.0 + w_en).cross(&v_mid);
        let v_new = v_old + dv_sf + (gravity - coriolis) * t;
        let v_new = NedVector::new(v_new.x(), v_new.y(), 0.0);

        // Position, trapezoidal in velocity; height held.
        let v_avg = (v_old + v_new) * 0.5;
        let d_lat = v_avg.x() * t / (radii.meridian_m + h);
        let d_lon = v_avg.y() * t / ((radii.prime_vertical_m + h) * cos_l);
        self.state.position.advance(d_lat, d_lon);

        // Attitude: body rotation with coning, minus the nav-frame rotation seen in the body.
        let phi = dtheta_rad + self.prev_dtheta.cross(&dtheta_rad) * (1.0 / 12.0);
        let sigma = phi - c_bn.inverse().transform(zeta);
        let mut q = c_bn.raw() * rotation_vector_to_quaternion(sigma);
        q.renormalize();
        self.state.attitude = Attitude::from_raw(q);

        self.state.velocity = v_new;
        self.prev_velocity = v_old;
        self.prev_dtheta = dtheta_rad;
        self.prev_dv = dv_m_s;
        self.steps += 1;
    }
}

/// The unit quaternion of rotation vector `rv` (rad). Per-sample angles are ~1e-6 rad, where the
/// generic axis–angle path would divide tiny numbers and cost a sin/cos; the Taylor series to
/// θ⁴ is exact to double precision for θ < 1e-3 rad.
#[inline]
fn rotation_vector_to_quaternion(rv: BodyVector) -> UnitQuaternion<f64> {
    let v = rv.raw();
    let th2 = v.norm_squared();
    let (w, s) = if th2 < 1e-6 {
        (
            1.0 - th2 / 8.0 + th2 * th2 / 384.0,
            0.5 - th2 / 48.0 + th2 * th2 / 3840.0,
        )
    } else {
        let th = th2.sqrt();
        let (sh, ch) = (0.5 * th).sin_cos();
        (ch, sh / th)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(w, s * v.x, s * v.y, s * v.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    #[test]
    fn series_quaternion_matches_axis_angle() {
        // Both branches against nalgebra's exact axis–angle at angles around the switch point:
        // the series must agree to rounding (1e-15) on either side of θ = 1e-3 rad.
        for &th in &[1e-9, 1e-6, 9.99e-4, 1.001e-3, 0.3] {
            let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
            let ours = rotation_vector_to_quaternion(BodyVector::from_raw(axis * th));
            let exact = UnitQuaternion::from_scaled_axis(axis * th);
            assert!(ours.angle_to(&exact) < 1e-15, "θ = {th}");
            assert_relative_eq!(ours.quaternion().norm(), 1.0, epsilon = 1e-15);
        }
    }

    #[test]
    fn rejects_bad_rates() {
        let s = NavState::at_rest(Attitude::identity(), Geodetic::harbin());
        for r in [0.0, -100.0, f64::NAN, f64::INFINITY, 0.5, 1e6] {
            assert!(matches!(
                Navigator::new(s, r),
                Err(SinsError::InvalidRate { .. })
            ));
        }
        assert!(Navigator::new(s, 100.0).is_ok());
    }

    #[test]
    fn coning_correction_reduces_attitude_error() {
        // Classical coning: q(t) = [cos(α/2), 0, sin(α/2) cos Ωt, sin(α/2) sin Ωt] has body rate
        // ω = 2 q* ⊗ q̇ = (−2Ω sin²(α/2), −Ω sin α sin Ωt, Ω sin α cos Ωt), which integrates in
        // closed form over each interval. Only the body-rotation part of the update is exercised
        // (no Earth terms), which is where coning acts.
        let alpha: f64 = 1f64.to_radians();
        let big_omega: f64 = 2.0 * std::f64::consts::PI * 2.0; // 2 Hz cone
        let rate = 100.0;
        let t_s = 1.0 / rate;
        let n = 1000;
        let q_exact = |t: f64| {
            UnitQuaternion::new_unchecked(Quaternion::new(
                (alpha / 2.0).cos(),
                0.0,
                (alpha / 2.0).sin() * (big_omega * t).cos(),
                (alpha / 2.0).sin() * (big_omega * t).sin(),
            ))
        };
        let dtheta = |k: usize| {
            let (a, b) = (k as f64 * t_s, (k + 1) as f64 * t_s);
            let x = -2.0 * big_omega * (alpha / 2.0).sin().powi(2) * t_s;
            let y = alpha.sin() * ((big_omega * b).cos() - (big_omega * a).cos());
            let z = alpha.sin() * ((big_omega * b).sin() - (big_omega * a).sin());
            Vector3::new(x, y, z)
        };
        let run = |coning: bool| {
            let mut q = q_exact(0.0);
            let mut prev = Vector3::zeros();
            for k in 0..n {
                let d = dtheta(k);
                let phi = if coning { d + prev.cross(&d) / 12.0 } else { d };
                q *= rotation_vector_to_quaternion(BodyVector::from_raw(phi));
                prev = d;
            }
            q.angle_to(&q_exact(n as f64 * t_s))
        };
        let (with, without) = (run(true), run(false));
        // Without the correction the attitude drifts at ½Ωα²(1 − sin(ΩT)/(ΩT)) (Savage's coning
        // error of the single-sample update), 5.03e-5 rad over these 10 s; the tiny (ΩT)⁴ term
        // dropped from that expression is far inside the 2 % band.
        let theory = 0.5
            * big_omega
            * alpha.sin()
            * alpha.sin()
            * (1.0 - (big_omega * t_s).sin() / (big_omega * t_s))
            * (n as f64 * t_s);
        assert!(
            (without - theory).abs() < 0.02 * theory,
            "uncorrected {without}, theory {theory}"
        );
        // The two-sample correction leaves an error of order (ΩT)² smaller again (~1e-7 rad);
        // demand at least a 100-fold reduction.
        assert!(with < without / 100.0, "with {with}, without {without}");
    }
}
