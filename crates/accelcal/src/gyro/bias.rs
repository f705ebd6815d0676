//! The gyroscope's bias followed through the log (issue 28): every rest measures it, so the
//! bias during a turn comes from the rests on either side. Three models of its drift, all of
//! the same form — a value per rest, linear in time between neighbouring rests:
//!
//! * `constant`: one value, the rests' means weighted by their inverse squared standard errors;
//! * `linear`: each rest's own mean;
//! * `smoothed`: a Kalman–RTS smoother of a random walk observed by the rests' means, with the
//!   walk's strength estimated from the rests by maximum likelihood. Between two observations
//!   the smoothed mean of a random walk is exactly the linear interpolation of its values there.
//!
//! `constant` and `linear` are its limits of no walk and of an unbounded walk. Which model a
//! log gets is decided by the turns' leave-one-turn-out error (see [`super::loto`]).

use super::motion::Rest;
use nalgebra::Vector3;

/// How the bias is followed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BiasKind {
    /// One bias for the whole log.
    Constant,
    /// Each rest's mean, linear in time between rests.
    Linear,
    /// A random walk smoothed from the rests' means.
    Smoothed,
}

impl BiasKind {
    /// The name in the calibration file.
    pub fn name(&self) -> &'static str {
        match self {
            BiasKind::Constant => "constant",
            BiasKind::Linear => "linear",
            BiasKind::Smoothed => "smoothed",
        }
    }

    /// The kind of a name written by [`BiasKind::name`].
    pub fn from_name(name: &str) -> Option<BiasKind> {
        [BiasKind::Constant, BiasKind::Linear, BiasKind::Smoothed]
            .into_iter()
            .find(|k| k.name() == name)
    }
}

/// The followed bias: its value at each rest's middle, linear in time between them.
#[derive(Clone, Debug, PartialEq)]
pub struct BiasTrack {
    /// The model.
    pub kind: BiasKind,
    /// The random walk's strength per axis (raw units/√s): the bias's change over t seconds
    /// has the standard deviation walk·√t. Estimated from the rests (used by `smoothed`).
    pub walk: Vector3<f64>,
    /// Middle of each rest (s), increasing.
    pub t: Vec<f64>,
    /// The bias there (raw units).
    pub bias: Vec<Vector3<f64>>,
    /// Its variance there (raw units²), per axis.
    pub var: Vec<Vector3<f64>>,
    /// Covariance of the values at rest j and j + 1, per axis (one fewer than the rests).
    pub cov_next: Vec<Vector3<f64>>,
}

impl BiasTrack {
    /// The bias at time `t`: linear between the neighbouring rests, the first or last rest's
    /// value before the first or after the last.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let n = self.t.len();
        if n == 0 {
            return Vector3::zeros();
        }
        if t <= self.t[0] {
            return self.bias[0];
        }
        if t >= self.t[n - 1] {
            return self.bias[n - 1];
        }
        let j = self.t.partition_point(|&x| x <= t) - 1;
        let u = (t - self.t[j]) / (self.t[j + 1] - self.t[j]);
        self.bias[j] * (1.0 - u) + self.bias[j + 1] * u
    }
}

/// Below this share of the largest rest's variance (or 1e-300), a rest's measurement variance
/// is floored: a noise-free simulation has none, and the smoother's algebra needs some.
const VAR_FLOOR: f64 = 1e-24;

/// Each rest's measurement variance of its bias per axis (raw²), floored.
fn measurement_var(rests: &[Rest]) -> Vec<Vector3<f64>> {
    let largest = rests
        .iter()
        .map(|r| r.gyro_se.amax().powi(2).max(r.gyro_mean.amax().powi(2)))
        .fold(0.0, f64::max);
    let floor = (VAR_FLOOR * largest).max(1e-300);
    rests
        .iter()
        .map(|r| r.gyro_se.map(|s| (s * s).max(floor)))
        .collect()
}

/// One axis smoothed: values, variances and lag-one covariances at the rests for the walk
/// variance `q` per second (q = 0: the weighted mean; q = ∞: the measurements), and the log
/// likelihood of the measurements under that walk.
fn smooth_axis(t: &[f64], y: &[f64], r: &[f64], q: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    let n = y.len();
    if q.is_infinite() {
        return (
            y.to_vec(),
            r.to_vec(),
            vec![0.0; n.saturating_sub(1)],
            f64::NAN,
        );
    }
    // Forward Kalman filter from the first measurement (no prior beyond it).
    let (mut x, mut p) = (vec![y[0]], vec![r[0]]);
    let mut prior_p = vec![0.0];
    let mut loglik = 0.0;
    for j in 1..n {
        let pp = p[j - 1] + q * (t[j] - t[j - 1]);
        let s = pp + r[j];
        let nu = y[j] - x[j - 1];
        loglik -= 0.5 * (s.ln() + nu * nu / s);
        let k = pp / s;
        x.push(x[j - 1] + k * nu);
        p.push((1.0 - k) * pp);
        prior_p.push(pp);
    }
    // Rauch–Tung–Striebel backward pass.
    let (mut xs, mut ps) = (x.clone(), p.clone());
    let mut cov = vec![0.0; n.saturating_sub(1)];
    for j in (0..n.saturating_sub(1)).rev() {
        let c = p[j] / prior_p[j + 1];
        xs[j] = x[j] + c * (xs[j + 1] - x[j]);
        ps[j] = p[j] + c * c * (ps[j + 1] - prior_p[j + 1]);
        cov[j] = c * ps[j + 1];
    }
    (xs, ps, cov, loglik)
}

/// The walk variance per second of one axis with the largest likelihood, on a log grid around
/// the scatter of the rests' successive differences (0 included).
fn walk_ml(t: &[f64], y: &[f64], r: &[f64]) -> f64 {
    let n = y.len();
    if n < 3 {
        return 0.0;
    }
    let scatter = (1..n)
        .map(|j| (y[j] - y[j - 1]).powi(2) / (t[j] - t[j - 1]))
        .sum::<f64>()
        / (n - 1) as f64;
    if !(scatter > 0.0) {
        return 0.0;
    }
    let grid =
        std::iter::once(0.0).chain((0..=60).map(|i| scatter * 10f64.powf(-5.0 + i as f64 / 10.0)));
    grid.map(|q| (q, smooth_axis(t, y, r, q).3))
        .fold((0.0, f64::NEG_INFINITY), |best, (q, l)| {
            if l > best.1 { (q, l) } else { best }
        })
        .0
}

/// The walk's variance per second per axis (raw²/s), by maximum likelihood from the rests.
pub fn estimate_walk(rests: &[Rest]) -> Vector3<f64> {
    let t: Vec<f64> = rests.iter().map(|r| r.t_mid).collect();
    let r = measurement_var(rests);
    Vector3::from_fn(|a, _| {
        let y: Vec<f64> = rests.iter().map(|x| x.gyro_mean[a]).collect();
        let ra: Vec<f64> = r.iter().map(|v| v[a]).collect();
        walk_ml(&t, &y, &ra)
    })
}

/// The bias of model `kind` at every rest, with `q` the walk's variance per second per axis
/// (used by `smoothed`, and recorded for `linear`).
pub fn track(rests: &[Rest], kind: BiasKind, q: &Vector3<f64>) -> BiasTrack {
    let t: Vec<f64> = rests.iter().map(|r| r.t_mid).collect();
    let r = measurement_var(rests);
    let n = rests.len();
    let mut bias = vec![Vector3::zeros(); n];
    let mut var = vec![Vector3::zeros(); n];
    let mut cov_next = vec![Vector3::zeros(); n.saturating_sub(1)];
    for a in 0..3 {
        let y: Vec<f64> = rests.iter().map(|x| x.gyro_mean[a]).collect();
        let ra: Vec<f64> = r.iter().map(|v| v[a]).collect();
        let qa = match kind {
            BiasKind::Constant => 0.0,
            BiasKind::Linear => f64::INFINITY,
            BiasKind::Smoothed => q[a],
        };
        let (xs, ps, cov, _) = smooth_axis(&t, &y, &ra, qa);
        for j in 0..n {
            bias[j][a] = xs[j];
            var[j][a] = ps[j];
        }
        for j in 0..cov.len() {
            cov_next[j][a] = cov[j];
        }
    }
    let walk = q.map(f64::sqrt);
    BiasTrack {
        kind,
        walk,
        t,
        bias,
        var,
        cov_next,
    }
}

/// The variance (per unit walk variance per second) of the integral over [a, c] of a random
/// walk pinned at 0 and T (a Brownian bridge), 0 ≤ a ≤ c ≤ T: what linear interpolation
/// between two rests misses of a walking bias over the turn between them (in raw·s per √q).
pub fn bridge_integral_var(a: f64, c: f64, big_t: f64) -> f64 {
    if !(big_t > 0.0) || c <= a {
        return 0.0;
    }
    let l = c - a;
    // ∫∫ min(s, t) over [a, c]² minus (∫ s)²/T.
    (a * l * l + l.powi(3) / 3.0 - ((c * c - a * a) / 2.0).powi(2) / big_t).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoother_limits_are_the_weighted_mean_and_the_measurements() {
        let t = [0.0, 5.0, 9.0, 20.0];
        let y = [1.0, 2.0, 4.0, 3.0];
        let r = [1.0, 0.5, 2.0, 1.0];
        let (x0, p0, _, _) = smooth_axis(&t, &y, &r, 0.0);
        let w: f64 = r.iter().map(|v| 1.0 / v).sum();
        let mean = y.iter().zip(&r).map(|(y, r)| y / r).sum::<f64>() / w;
        for j in 0..4 {
            assert!((x0[j] - mean).abs() < 1e-12 && (p0[j] - 1.0 / w).abs() < 1e-12);
        }
        let (xi, _, _, _) = smooth_axis(&t, &y, &r, 1e12);
        for j in 0..4 {
            assert!((xi[j] - y[j]).abs() < 1e-9, "{} {}", xi[j], y[j]);
        }
    }

    /// The smoother against the batch solution of the same Gaussian problem: minimise
    /// Σ (y_j − x_j)²/r_j + Σ (x_{j+1} − x_j)²/(q·Δt_j), whose inverse Hessian is the posterior
    /// covariance.
    #[test]
    fn smoother_matches_the_batch_least_squares_solution() {
        let t = [0.0, 2.0, 5.0, 6.0, 11.0];
        let y = [0.3, -0.1, 0.4, 0.2, 0.9];
        let r = [0.04, 0.09, 0.01, 0.05, 0.02];
        let q = 0.03;
        let n = 5;
        let mut h = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut g = nalgebra::DVector::<f64>::zeros(n);
        for j in 0..n {
            h[(j, j)] += 1.0 / r[j];
            g[j] += y[j] / r[j];
        }
        for j in 0..n - 1 {
            let w = 1.0 / (q * (t[j + 1] - t[j]));
            h[(j, j)] += w;
            h[(j + 1, j + 1)] += w;
            h[(j, j + 1)] -= w;
            h[(j + 1, j)] -= w;
        }
        let cov = h.clone().try_inverse().unwrap();
        let x: nalgebra::DVector<f64> = &cov * g;
        let (xs, ps, cn, _) = smooth_axis(&t, &y, &r, q);
        for j in 0..n {
            assert!((xs[j] - x[j]).abs() < 1e-12, "{j}: {} vs {}", xs[j], x[j]);
            assert!((ps[j] - cov[(j, j)]).abs() < 1e-12);
        }
        for j in 0..n - 1 {
            assert!((cn[j] - cov[(j, j + 1)]).abs() < 1e-12);
        }
    }

    #[test]
    fn bridge_variance_against_a_sum() {
        // Var ∫_a^c B = ∫∫ (min(s,t) − s·t/T) ds dt, summed on a fine grid.
        let (a, c, big_t) = (1.0, 3.5, 5.0);
        let n = 800;
        let h = (c - a) / n as f64;
        let mut sum = 0.0;
        for i in 0..n {
            let s = a + (i as f64 + 0.5) * h;
            for k in 0..n {
                let u = a + (k as f64 + 0.5) * h;
                sum += (s.min(u) - s * u / big_t) * h * h;
            }
        }
        assert!((bridge_integral_var(a, c, big_t) - sum).abs() < 1e-5 * sum);
    }

    #[test]
    fn track_interpolates_between_rests() {
        let tr = BiasTrack {
            kind: BiasKind::Linear,
            walk: Vector3::zeros(),
            t: vec![1.0, 3.0],
            bias: vec![Vector3::new(1.0, 0.0, 2.0), Vector3::new(3.0, 4.0, 2.0)],
            var: vec![Vector3::zeros(); 2],
            cov_next: vec![Vector3::zeros()],
        };
        assert_eq!(tr.at(0.0), Vector3::new(1.0, 0.0, 2.0));
        assert_eq!(tr.at(2.5), Vector3::new(2.5, 3.0, 2.0));
        assert_eq!(tr.at(9.0), Vector3::new(3.0, 4.0, 2.0));
    }
}
