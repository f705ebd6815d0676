//! Running sums over a sliding window of samples: the mean and per-axis variance of the window
//! in O(1) per sample, whatever its length (the detector's centred windows and the live
//! guide's trailing one).
//!
//! The sums are of the samples less an offset (a sample of the window), so that a reading of
//! 16 384 counts with a noise of 3 does not lose its variance to cancellation; they are
//! recomputed exactly after as many updates as the window holds (at least [`EXACT_EVERY`]),
//! so that rounding cannot accumulate and the cost stays at most twice that of the updates.

use nalgebra::Vector3;

/// Fewest updates between two exact recomputations of the sums.
pub const EXACT_EVERY: usize = 4096;

/// The sums of a window of samples.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowSums {
    offset: Vector3<f64>,
    s1: Vector3<f64>,
    s2: Vector3<f64>,
    n: usize,
    updates: usize,
}

impl Default for WindowSums {
    fn default() -> Self {
        WindowSums {
            offset: Vector3::zeros(),
            s1: Vector3::zeros(),
            s2: Vector3::zeros(),
            n: 0,
            updates: 0,
        }
    }
}

impl WindowSums {
    /// The exact sums of `samples`, offset by the first of them.
    pub fn of<'a>(samples: impl IntoIterator<Item = &'a Vector3<f64>>) -> WindowSums {
        let mut samples = samples.into_iter().peekable();
        let offset = samples.peek().map_or(Vector3::zeros(), |x| **x);
        let mut w = WindowSums {
            offset,
            ..WindowSums::default()
        };
        for x in samples {
            let d = x - offset;
            w.s1 += d;
            w.s2 += d.component_mul(&d);
            w.n += 1;
        }
        w
    }

    /// Samples in the window.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when the window holds no sample.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds sample `x` to the window.
    pub fn push(&mut self, x: &Vector3<f64>) {
        if self.n == 0 {
            *self = WindowSums::of([x]);
            return;
        }
        let d = x - self.offset;
        self.s1 += d;
        self.s2 += d.component_mul(&d);
        self.n += 1;
        self.updates += 1;
    }

    /// Removes sample `x`, which the window holds.
    pub fn pop(&mut self, x: &Vector3<f64>) {
        let d = x - self.offset;
        self.s1 -= d;
        self.s2 -= d.component_mul(&d);
        self.n -= 1;
        self.updates += 1;
    }

    /// True when enough updates have been made that the sums should be recomputed exactly
    /// (with [`WindowSums::of`] over the samples the window holds).
    pub fn stale(&self) -> bool {
        self.updates >= self.n.max(EXACT_EVERY)
    }

    /// The mean of the window (None when it is empty).
    pub fn mean(&self) -> Option<Vector3<f64>> {
        (self.n > 0).then(|| self.s1 / self.n as f64 + self.offset)
    }

    /// The per-axis sample variance (n − 1 in the denominator; None below two samples).
    pub fn variance(&self) -> Option<Vector3<f64>> {
        if self.n < 2 {
            return None;
        }
        let w = self.n as f64;
        let var = (self.s2 - self.s1.component_mul(&self.s1) / w) / (w - 1.0);
        Some(var.map(|v| v.max(0.0)))
    }

    /// ς, the norm of the per-axis variances (None below two samples).
    pub fn sigma(&self) -> Option<f64> {
        self.variance().map(|v| v.norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sliding sums over a long series of large readings agree with a two-pass variance
    /// computed afresh for every window.
    #[test]
    fn running_sums_match_a_fresh_two_pass_variance() {
        let x: Vec<Vector3<f64>> = (0..20_000)
            .map(|i| {
                let t = i as f64;
                Vector3::new(
                    16384.0 + (t * 0.37).sin() * 3.0,
                    -8000.0 + (t * 1.3).cos(),
                    (t * 0.011).sin() * 16384.0,
                )
            })
            .collect();
        let w = 301;
        let mut sums = WindowSums::of(&x[..w]);
        for lo in 1..x.len() - w {
            sums.pop(&x[lo - 1]);
            sums.push(&x[lo + w - 1]);
            if sums.stale() {
                sums = WindowSums::of(&x[lo..lo + w]);
            }
            if lo % 997 != 0 {
                continue;
            }
            let win = &x[lo..lo + w];
            let mean = win.iter().sum::<Vector3<f64>>() / w as f64;
            let var = win
                .iter()
                .map(|s| (s - mean).component_mul(&(s - mean)))
                .sum::<Vector3<f64>>()
                / (w as f64 - 1.0);
            let got = sums.variance().unwrap();
            for a in 0..3 {
                assert!(
                    (got[a] - var[a]).abs() <= 1e-9 * var[a].max(1.0),
                    "{lo} {a}: {} vs {}",
                    got[a],
                    var[a]
                );
            }
            assert!((sums.mean().unwrap() - mean).amax() < 1e-9);
        }
    }
}
