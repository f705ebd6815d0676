//! The covariance of overlapping Allan variance estimates under a mixture of white,
//! flicker and random-walk rate noise, for the fit's weights and the points' equivalent
//! degrees of freedom.
//!
//! Each estimate is a quadratic form of Gaussian data: Q_a = Σ_j D_j(a)² / (2·M_a) with
//! D_j(a) = (S_{j+2a} − 2·S_{j+a} + S_j)/a. For Gaussian data (Isserlis)
//! Cov(Q_a, Q_b) = Σ_l n_ab(l)·c_ab(l)² / (2·M_a·M_b), where c_ab(l) = Cov(D_j(a), D_{j+l}(b))
//! and n_ab(l) counts the pairs (j, j + l) inside both records. The second differences only
//! need the generalized covariance K(u) of the prefix sum S (the "phase"), known in closed
//! form for each noise:
//!
//! | noise (rate) | AVAR(τ) | K(u), u in samples |
//! |---|---|---|
//! | white, density N | N²/τ | −σ²·\|u\|/2, σ² = N²/τ₀ |
//! | flicker (bias instability B) | (2 ln 2/π)·B² | B²/(2π)·u²·ln\|u\| |
//! | random walk, density K | K²·τ/3 | K²·τ₀·\|u\|³/12 |
//!
//! This is the computation behind Greenhall's equivalent degrees of freedom, done for the
//! fitted mixture instead of a single dominant noise, and kept as a full matrix because
//! octave-spaced estimates share data (for white noise the correlation of m and 2m is 0.46).
//!
//! Cost: c_ab is piecewise polynomial with kinks at multiples of a and b, so for a ≥ 32 the
//! lag sum is taken on a grid of step a/16 (the shape is scale-free: c scales as λ⁻¹, λ⁰ and
//! λ¹ for the three noises when a, b and l scale by λ). Pairs more than 2¹⁰ apart in m are
//! taken as uncorrelated: their correlation is below 0.05 for random walk (which decays by
//! about 0.7 an octave) and below 0.001 for white and flicker noise (see the tests); beyond
//! 2⁶ apart the flicker tail of c is left out, its share being below 1e-3 there.

use rayon::prelude::*;

/// The three noises, in the order of the fit's parameters.
pub const NOISES: usize = 3;

/// Largest ratio of cluster sizes whose covariance is computed (2^MAX_OCTAVES).
const MAX_OCTAVES: u32 = 10;

/// Largest ratio of cluster sizes for which the flicker tail of c is summed (2^TAIL_OCTAVES).
const TAIL_OCTAVES: u32 = 6;

/// Cluster size at which the lag grid starts to be coarser than one sample.
const BASE: usize = 16;

/// The generalized covariance kernels K_t(u) with unit coefficients.
fn kernel(t: usize, u: f64) -> f64 {
    let a = u.abs();
    match t {
        0 => -0.5 * a,
        1 if a == 0.0 => 0.0,
        1 => u * u * a.ln(),
        _ => a * a * a / 12.0,
    }
}

/// How c scales with λ for each noise (exponent of λ).
const SCALE: [i32; NOISES] = [-1, 0, 1];

/// The unit-coefficient lag sums of every pair of cluster sizes: for pair (i, j) and noises
/// (t, u), Σ_l n_ij(l)·c_t(l)·c_u(l). Computed once per record length and reused for every
/// axis and every iteration of the fit.
#[derive(Clone, Debug)]
pub struct Basis {
    /// The cluster sizes.
    pub clusters: Vec<usize>,
    /// Number of pairs M = n − 2m + 1 at each cluster size.
    pub pairs: Vec<f64>,
    /// Per pair (i ≤ j), the six sums in the order (0,0), (0,1), (0,2), (1,1), (1,2), (2,2).
    sums: Vec<[f64; 6]>,
}

/// Index of the noise pair (t ≤ u) in the six sums.
fn pair_index(t: usize, u: usize) -> usize {
    let (t, u) = if t <= u { (t, u) } else { (u, t) };
    match (t, u) {
        (0, 0) => 0,
        (0, 1) => 1,
        (0, 2) => 2,
        (1, 1) => 3,
        (1, 2) => 4,
        _ => 5,
    }
}

impl Basis {
    /// The basis for a record of `n` samples and the cluster sizes `clusters` (each at most
    /// n/2, increasing).
    pub fn new(n: usize, clusters: &[usize]) -> Basis {
        let pairs: Vec<f64> = clusters.iter().map(|&m| (n + 1 - 2 * m) as f64).collect();
        let k = clusters.len();
        let rows: Vec<Vec<[f64; 6]>> = (0..k)
            .into_par_iter()
            .map(|i| {
                (0..k)
                    .map(|j| {
                        let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
                        let (a, b) = (clusters[lo], clusters[hi]);
                        if b > a << MAX_OCTAVES {
                            return [0.0; 6];
                        }
                        lag_sums(a, b, pairs[lo] as usize, pairs[hi] as usize)
                    })
                    .collect()
            })
            .collect();
        let sums = rows.into_iter().flatten().collect();
        Basis {
            clusters: clusters.to_vec(),
            pairs,
            sums,
        }
    }

    /// Cov(Q_i, Q_j) for the kernel coefficients `alpha` (white σ², flicker B²/(2π), random
    /// walk K²·τ₀; units of y² per sample as in the module table).
    pub fn covariance(&self, i: usize, j: usize, alpha: &[f64; NOISES]) -> f64 {
        let k = self.clusters.len();
        let s = &self.sums[i * k + j];
        let mut total = 0.0;
        for t in 0..NOISES {
            for u in 0..NOISES {
                total += alpha[t] * alpha[u] * s[pair_index(t, u)];
            }
        }
        total / (2.0 * self.pairs[i] * self.pairs[j])
    }
}

/// Σ_l n_ab(l)·c_t(l)·c_u(l) for the six noise pairs, for cluster sizes a ≤ b with Ma and Mb
/// pairs.
fn lag_sums(a: usize, b: usize, ma: usize, mb: usize) -> [f64; 6] {
    // Scale down to a' = BASE when a is larger: λ = a / a', a power of two when a is.
    let lambda = if a > BASE {
        a as f64 / BASE as f64
    } else {
        1.0
    };
    let (a_s, b_s) = if a > BASE {
        (BASE as i64, (b as f64 / lambda).round() as i64)
    } else {
        (a as i64, b as i64)
    };
    // c vanishes outside (−2b, 2a) for white and random walk; flicker decays as l⁻², and a
    // margin of twice the span leaves less than 1e-4 of its sum.
    let margin = if b <= a << TAIL_OCTAVES {
        2 * (a_s + b_s)
    } else {
        0
    };
    let (l_lo, l_hi) = (-2 * b_s - margin, 2 * a_s + margin);
    // K_t at every integer argument the nine terms can take, once.
    let (u_lo, u_hi) = (l_lo - 2 * a_s, l_hi + 2 * b_s);
    let table: Vec<[f64; NOISES]> = (u_lo..=u_hi)
        .map(|u| std::array::from_fn(|t| kernel(t, u as f64)))
        .collect();
    let w = [1.0, -2.0, 1.0];
    let norm = 1.0 / (a_s * b_s) as f64;
    let mut out = [0.0; 6];
    for l in l_lo..=l_hi {
        // Pairs (j, j + l) with j in [0, Ma) and j + l in [0, Mb), at the real lag.
        let l_real = (l as f64 * lambda).round() as i64;
        let count = (ma as i64).min(mb as i64 - l_real) - 0i64.max(-l_real);
        if count <= 0 {
            continue;
        }
        let mut c = [0.0; NOISES];
        for (p, wp) in w.iter().enumerate() {
            for (s, ws) in w.iter().enumerate() {
                let u = l + s as i64 * b_s - p as i64 * a_s;
                let k = &table[(u - u_lo) as usize];
                for t in 0..NOISES {
                    c[t] += wp * ws * k[t];
                }
            }
        }
        for t in 0..NOISES {
            for u in t..NOISES {
                out[pair_index(t, u)] += count as f64 * c[t] * c[u] * norm * norm;
            }
        }
    }
    for t in 0..NOISES {
        for u in t..NOISES {
            // The grid step λ is the measure of each lag; each c scales as λ^SCALE.
            out[pair_index(t, u)] *= lambda.powi(1 + SCALE[t] + SCALE[u]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Riley's edf approximations for the overlapping Allan variance (NIST SP 1065, §5.3),
    /// with N the number of phase points (samples + 1) and m the cluster size.
    fn riley_white(n_phase: f64, m: f64) -> f64 {
        (3.0 * (n_phase - 1.0) / (2.0 * m) - 2.0 * (n_phase - 2.0) / n_phase) * 4.0 * m * m
            / (4.0 * m * m + 5.0)
    }
    fn riley_random_walk(n_phase: f64, m: f64) -> f64 {
        (n_phase - 2.0) / m * ((n_phase - 1.0).powi(2) - 3.0 * m * (n_phase - 1.0) + 4.0 * m * m)
            / (n_phase - 3.0).powi(2)
    }

    /// edf = 2·AVAR²/Var for a single noise.
    fn edf(basis: &Basis, i: usize, alpha: [f64; 3], avar: f64) -> f64 {
        2.0 * avar * avar / basis.covariance(i, i, &alpha)
    }

    #[test]
    fn edf_of_pure_noises_matches_rileys_formulas() {
        let n = 100_000;
        let clusters = super::super::allan::octave_clusters(n);
        let basis = Basis::new(n, &clusters);
        for (i, &m) in clusters.iter().enumerate() {
            let mf = m as f64;
            let white = edf(&basis, i, [1.0, 0.0, 0.0], 1.0 / mf);
            let r = riley_white(n as f64 + 1.0, mf);
            assert!(
                (white / r - 1.0).abs() < 0.03,
                "white m={m}: {white} vs {r}"
            );
            let rw = edf(&basis, i, [0.0, 0.0, 1.0], mf / 3.0);
            let r = riley_random_walk(n as f64 + 1.0, mf);
            // Riley's random-walk formula is itself an approximation good to about 10 %.
            assert!(
                (rw / r - 1.0).abs() < 0.12,
                "random walk m={m}: {rw} vs {r}"
            );
        }
    }

    #[test]
    fn correlation_of_octaves_decays() {
        let n = 1 << 16;
        let clusters = super::super::allan::octave_clusters(n);
        let basis = Basis::new(n, &clusters);
        let rho = |i: usize, j: usize, alpha: [f64; 3]| {
            basis.covariance(i, j, &alpha)
                / (basis.covariance(i, i, &alpha) * basis.covariance(j, j, &alpha)).sqrt()
        };
        // The discrete white-noise value for m = 1, 2 worked by hand: 1.5/√(6·1.75).
        let white = [1.0, 0.0, 0.0];
        assert!((rho(0, 1, white) - 1.5 / (6.0f64 * 1.75).sqrt()).abs() < 1e-4);
        for (alpha, limit) in [
            (white, 1e-3),
            ([0.0, 1.0, 0.0], 1e-3),
            ([0.0, 0.0, 1.0], 0.05),
        ] {
            let far = rho(0, MAX_OCTAVES as usize, alpha);
            assert!(far.abs() < limit, "{alpha:?}: ρ over 2¹⁰ = {far}");
            assert!(rho(0, 1, alpha) > far);
        }
    }
}
