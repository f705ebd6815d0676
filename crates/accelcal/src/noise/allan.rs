//! The overlapping Allan variance of one axis at octave-spaced cluster sizes.
//!
//! For rate samples y₀ … y_{n−1} at period τ₀ and a cluster of m samples (τ = m·τ₀),
//! AVAR(τ) = Σ_j (ȳ_{j+m} − ȳ_j)² / (2·M), over the M = n − 2m + 1 overlapping pairs of
//! adjacent cluster means. With the prefix sums S_k = Σ_{i<k} (y_i − ȳ), each pair is
//! (S_{j+2m} − 2·S_{j+m} + S_j)/m, so one τ costs O(n) whatever m. Removing the mean first keeps
//! the prefix sums of the order of the noise, not of the offset, so that their differences
//! keep their digits.

/// The cluster sizes: 1, 2, 4, … up to a tenth of the record (octave spacing, the usual
/// choice: adjacent points then share less data than at finer spacing, and the fit's
/// covariance matrix stays well conditioned).
pub fn octave_clusters(n: usize) -> Vec<usize> {
    let mut m = Vec::new();
    let mut k = 1usize;
    while k <= n / 10 {
        m.push(k);
        k *= 2;
    }
    m
}

/// What the Allan variance can be computed of at once: one axis (f64) or three (a vector,
/// one pass over the samples for all of them).
pub trait Lanes:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<f64, Output = Self>
    + std::ops::Div<f64, Output = Self>
    + std::ops::AddAssign
    + Send
    + Sync
{
    /// Zero in every lane.
    fn zero() -> Self;
    /// Not a number in every lane (no value).
    fn nan() -> Self;
    /// Each lane squared.
    fn squared(self) -> Self;
}

impl Lanes for f64 {
    fn zero() -> Self {
        0.0
    }
    fn nan() -> Self {
        f64::NAN
    }
    fn squared(self) -> Self {
        self * self
    }
}

impl Lanes for nalgebra::Vector3<f64> {
    fn zero() -> Self {
        Self::zeros()
    }
    fn nan() -> Self {
        Self::repeat(f64::NAN)
    }
    fn squared(self) -> Self {
        self.component_mul(&self)
    }
}

/// Turns the samples `values` into their prefix sums S₀ = 0, S_k = Σ_{i<k} (y_i − mean), in
/// place (n + 1 entries): a long record needs no second array.
pub fn into_centred_prefix_sums<T: Lanes>(values: &mut Vec<T>) {
    let count = values.len();
    let total = values.iter().fold(T::zero(), |s, &v| s + v);
    let mean = if count > 0 {
        total / count as f64
    } else {
        T::zero()
    };
    let mut s = T::zero();
    for v in values.iter_mut() {
        s += *v - mean;
        *v = s;
    }
    values.insert(0, T::zero());
}

/// Prefix sums S₀ = 0, S_k = Σ_{i<k} (y_i − mean) of `values` (n + 1 entries).
pub fn centred_prefix_sums(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut sums = Vec::with_capacity(values.size_hint().0 + 1);
    sums.extend(values);
    into_centred_prefix_sums(&mut sums);
    sums
}

/// The overlapping Allan variance (units of y²) at cluster size `m` from the prefix sums
/// `sums` of [`into_centred_prefix_sums`]; None when the record holds no pair of clusters.
pub fn avar_from_sums<T: Lanes>(sums: &[T], m: usize) -> Option<T> {
    let n = sums.len().checked_sub(1)?;
    if m == 0 || n < 2 * m {
        return None;
    }
    let pairs = n - 2 * m + 1;
    // Three shifted views of the same slice: the compiler vectorizes the loop.
    let (lo, mid, hi) = (
        &sums[..pairs],
        &sums[m..m + pairs],
        &sums[2 * m..2 * m + pairs],
    );
    let mut acc = T::zero();
    for ((&a, &b), &c) in lo.iter().zip(mid).zip(hi) {
        acc += (c - b * 2.0 + a).squared();
    }
    Some(acc / (2.0 * pairs as f64 * (m * m) as f64))
}

/// The overlapping Allan variance at each cluster size of `clusters` (NaN where the record
/// is too short), the sizes on every thread.
pub fn avar<T: Lanes>(sums: &[T], clusters: &[usize]) -> Vec<T> {
    use rayon::prelude::*;
    clusters
        .par_iter()
        .map(|&m| avar_from_sums(sums, m).unwrap_or_else(T::nan))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_noise_of_a_known_variance_has_avar_sigma2_over_m() {
        // A deterministic ±1 alternating sequence: each cluster mean of even m is 0, of odd m
        // is ±1/m, so AVAR is 0 for even m and (2/m)²/2 = 2/m² for odd m.
        let y: Vec<f64> = (0..1000)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let s = centred_prefix_sums(y.iter().copied());
        assert!(avar_from_sums(&s, 2).unwrap() < 1e-24);
        assert!((avar_from_sums(&s, 3).unwrap() - 2.0 / 9.0).abs() < 1e-12);
        assert_eq!(avar_from_sums(&s, 501), None);
        assert_eq!(octave_clusters(1000), vec![1, 2, 4, 8, 16, 32, 64]);
    }
}
