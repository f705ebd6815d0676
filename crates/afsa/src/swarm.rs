//! The swarm (positions and values of the fish) and the evaluator that counts every call of
//! the objective and keeps the bulletin candidates of a behaviour loop.

use crate::space::{Bounds, clamp, jitter};
use argmin::core::{CostFunction, Error};
use rand::RngCore;

/// N fish in D dimensions, stored row by row in one buffer so the hot loops stay in cache.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Swarm {
    dim: usize,
    x: Vec<f64>,
    f: Vec<f64>,
}

impl Swarm {
    /// Number of fish N.
    pub fn len(&self) -> usize {
        self.f.len()
    }

    /// True before the swarm is drawn.
    pub fn is_empty(&self) -> bool {
        self.f.is_empty()
    }

    /// Dimension D.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Position of fish `i`.
    pub fn position(&self, i: usize) -> &[f64] {
        &self.x[i * self.dim..(i + 1) * self.dim]
    }

    /// Objective value of fish `i` (NaN already mapped to +∞).
    pub fn value(&self, i: usize) -> f64 {
        self.f[i]
    }

    /// All objective values, fish by fish.
    pub fn values(&self) -> &[f64] {
        &self.f
    }

    /// Builds a swarm from rows of positions and their values.
    #[cfg(test)]
    pub(crate) fn from_parts(dim: usize, x: Vec<f64>, f: Vec<f64>) -> Self {
        debug_assert_eq!(x.len(), dim * f.len());
        Swarm { dim, x, f }
    }

    pub(crate) fn set(&mut self, i: usize, x: &[f64], f: f64) {
        self.x[i * self.dim..(i + 1) * self.dim].copy_from_slice(x);
        self.f[i] = f;
    }

    /// The arithmetic mean of all positions (eq. 3), written into `out`.
    pub(crate) fn centre_into(&self, out: &mut [f64]) {
        out.fill(0.0);
        for row in self.x.chunks_exact(self.dim) {
            for (o, &v) in out.iter_mut().zip(row) {
                *o += v;
            }
        }
        let inv = 1.0 / self.len() as f64;
        out.iter_mut().for_each(|o| *o *= inv);
    }

    /// Lowest value in the swarm and the mean value.
    pub(crate) fn min_mean(&self) -> (f64, f64) {
        let min = self.f.iter().copied().fold(f64::INFINITY, f64::min);
        let mean = self.f.iter().sum::<f64>() / self.len() as f64;
        (min, mean)
    }

    /// Positions and values as mutable parts, for algorithms that rebuild the whole swarm.
    pub(crate) fn parts_mut(&mut self) -> (&mut Vec<f64>, &mut Vec<f64>) {
        (&mut self.x, &mut self.f)
    }
}

/// Evaluates the objective: counts calls, maps NaN to +∞ ("worst"), and remembers the best
/// point of the current behaviour loop until [`Evaluator::take_best`] hands it on.
#[derive(Debug, Clone, Default)]
pub(crate) struct Evaluator {
    /// Objective calls since the solver was created.
    pub(crate) evaluations: u64,
    /// Calls that returned NaN.
    pub(crate) nan_evaluations: u64,
    /// Calls already reported to argmin's `Problem` counts.
    pub(crate) reported: u64,
    pending_x: Vec<f64>,
    pending_f: f64,
    has_pending: bool,
}

impl Evaluator {
    /// f(x), with NaN counted and replaced by +∞.
    #[inline]
    pub(crate) fn eval<O>(&mut self, op: &O, x: &Vec<f64>) -> Result<f64, Error>
    where
        O: CostFunction<Param = Vec<f64>, Output = f64>,
    {
        let mut v = op.cost(x)?;
        self.evaluations += 1;
        if v.is_nan() {
            self.nan_evaluations += 1;
            v = f64::INFINITY;
        }
        // The first point of a loop is kept even at +∞ so that `best` exists after
        // initialization when every value is NaN.
        if !self.has_pending || v < self.pending_f {
            self.pending_x.clear();
            self.pending_x.extend_from_slice(x);
            self.pending_f = v;
            self.has_pending = true;
        }
        Ok(v)
    }

    /// The best point evaluated since the last call, if any.
    pub(crate) fn take_best(&mut self) -> Option<(&[f64], f64)> {
        if !self.has_pending {
            return None;
        }
        self.has_pending = false;
        Some((&self.pending_x, self.pending_f))
    }
}

/// Draws N fish uniformly in `centre ± visual` (clamped) and evaluates them, fish by fish and
/// dimension by dimension: the initial swarm and OAFSA's secondary initialization.
#[allow(clippy::too_many_arguments)]
pub(crate) fn spawn<O, R>(
    swarm: &mut Swarm,
    n: usize,
    centre: &[f64],
    visual: &[f64],
    bounds: Option<&Bounds>,
    rng: &mut R,
    eval: &mut Evaluator,
    op: &O,
    buf: &mut Vec<f64>,
) -> Result<(), Error>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>,
    R: RngCore + ?Sized,
{
    let dim = centre.len();
    swarm.dim = dim;
    swarm.x.clear();
    swarm.f.clear();
    buf.resize(dim, 0.0);
    for _ in 0..n {
        jitter(rng, centre, visual, buf);
        clamp(bounds, buf);
        let v = eval.eval(op, buf)?;
        swarm.x.extend_from_slice(buf);
        swarm.f.push(v);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FnObjective;
    use crate::testing::Scripted;

    #[test]
    fn nan_is_worst_and_counted() {
        let op = FnObjective(|x: &[f64]| if x[0] > 0.0 { f64::NAN } else { x[0] * x[0] });
        let mut e = Evaluator::default();
        assert_eq!(e.eval(&op, &vec![1.0]).unwrap(), f64::INFINITY);
        assert_eq!(e.eval(&op, &vec![-2.0]).unwrap(), 4.0);
        assert_eq!((e.evaluations, e.nan_evaluations), (2, 1));
        let (x, f) = e.take_best().unwrap();
        assert_eq!((x, f), (&[-2.0][..], 4.0));
        assert!(e.take_best().is_none(), "a loop's best is handed on once");
    }

    #[test]
    fn all_nan_loop_still_has_a_best() {
        let op = FnObjective(|_: &[f64]| f64::NAN);
        let mut e = Evaluator::default();
        e.eval(&op, &vec![3.0]).unwrap();
        e.eval(&op, &vec![4.0]).unwrap();
        assert_eq!(e.take_best().unwrap(), (&[3.0][..], f64::INFINITY));
    }

    #[test]
    fn spawn_draws_fish_by_fish_dimension_by_dimension() {
        // start (1, 10), Visual (2, 4): x = start + V·(2u − 1), clamped to hi = (2, 20).
        let mut rng = Scripted::new(&[0.75, 0.25, 0.5, 0.875]);
        let op = FnObjective(|x: &[f64]| x[0] + x[1]);
        let bounds = Bounds::new(vec![0.0, 0.0], vec![2.0, 20.0]).unwrap();
        let (mut swarm, mut e, mut buf) = (Swarm::default(), Evaluator::default(), Vec::new());
        spawn(
            &mut swarm,
            2,
            &[1.0, 10.0],
            &[2.0, 4.0],
            Some(&bounds),
            &mut rng,
            &mut e,
            &op,
            &mut buf,
        )
        .unwrap();
        assert_eq!(swarm.position(0), [2.0, 8.0]); // 1 + 2·0.5, 10 − 4·0.5
        assert_eq!(swarm.position(1), [1.0, 13.0]); // 1 + 0, 10 + 4·0.75
        assert_eq!(swarm.values(), [10.0, 14.0]);
        assert_eq!(e.evaluations, 2);
        assert_eq!(swarm.min_mean(), (10.0, 12.0));
    }
}
