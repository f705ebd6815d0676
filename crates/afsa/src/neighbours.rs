//! Who sees whom in a SAFSA snapshot: the best better neighbour of a fish and the crowd
//! around a point, with "within Visual" meaning |(a − b) ⊘ Visual| < 1.
//!
//! Positions are divided by Visual once per iteration and stored in order of increasing
//! value, so a fish's best neighbour is the first better fish in that order that lies within
//! reach, and the scan usually stops after a few fish instead of testing all N − 1.

use crate::swarm::Swarm;

/// The ranked, scaled snapshot of one iteration.
#[derive(Debug, Clone, Default)]
pub(crate) struct Neighbours {
    dim: usize,
    /// Fish index by rank.
    order: Vec<usize>,
    /// Positions ⊘ Visual, by rank.
    scaled: Vec<f64>,
    /// Values by rank.
    values: Vec<f64>,
    /// k_n by rank; 0 until counted (a fish always counts itself).
    crowd: Vec<u32>,
    inv_visual: Vec<f64>,
    own: Vec<f64>,
}

#[inline]
fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() < 1.0
}

impl Neighbours {
    /// Takes the snapshot of `swarm` for `visual`.
    pub(crate) fn rank(&mut self, swarm: &Swarm, visual: &[f64]) {
        let (n, d) = (swarm.len(), swarm.dim());
        self.dim = d;
        self.inv_visual.clear();
        self.inv_visual.extend(visual.iter().map(|v| 1.0 / v));
        self.order.clear();
        self.order.extend(0..n);
        let values = swarm.values();
        // Ties go to the lower index, so "the best neighbour" is well defined.
        self.order
            .sort_unstable_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
        self.scaled.clear();
        self.values.clear();
        for &k in &self.order {
            let row = swarm.position(k).iter().zip(&self.inv_visual);
            self.scaled.extend(row.map(|(x, iv)| x * iv));
            self.values.push(values[k]);
        }
        self.crowd.clear();
        self.crowd.resize(n, 0);
        self.own.resize(d, 0.0);
    }

    fn scale_into_own(&mut self, x: &[f64]) {
        for ((o, &v), &iv) in self.own.iter_mut().zip(x).zip(&self.inv_visual) {
            *o = v * iv;
        }
    }

    /// Number of fish within Visual of point `x`.
    pub(crate) fn count_within(&mut self, x: &[f64]) -> usize {
        self.scale_into_own(x);
        self.scaled
            .chunks_exact(self.dim)
            .filter(|row| close(row, &self.own))
            .count()
    }

    /// The best fish within Visual of `x` (the position of a fish valued `fx`) that is
    /// strictly better than `fx`, with its crowd k_n (itself included).
    pub(crate) fn best_better(&mut self, x: &[f64], fx: f64) -> Option<(usize, u32)> {
        self.scale_into_own(x);
        let d = self.dim;
        // The asking fish stops the scan too, since its value is not below itself.
        let rank = self
            .values
            .iter()
            .take_while(|&&v| v < fx)
            .zip(self.scaled.chunks_exact(d))
            .position(|(_, row)| close(row, &self.own))?;
        if self.crowd[rank] == 0 {
            let me = &self.scaled[rank * d..(rank + 1) * d];
            self.crowd[rank] = self
                .scaled
                .chunks_exact(d)
                .filter(|row| close(row, me))
                .count() as u32;
        }
        Some((self.order[rank], self.crowd[rank]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_better_neighbour_and_crowds() {
        // 1-D fish at 0, 0.4, 3, 0.9 (values x²), Visual 1.
        let xs = [0.0, 0.4, 3.0, 0.9];
        let swarm = Swarm::from_parts(1, xs.to_vec(), xs.iter().map(|x| x * x).collect());
        let mut nb = Neighbours::default();
        nb.rank(&swarm, &[1.0]);
        // Fish 3 (0.9) sees fish 0 (distance 0.9 < 1), the best; fish 0 has 3 fish around it.
        assert_eq!(nb.best_better(&[0.9], 0.81), Some((0, 3)));
        // Fish 1 also sees fish 0.
        assert_eq!(nb.best_better(&[0.4], 0.16), Some((0, 3)));
        // Fish 0 is the best: nobody better. Fish 2 sees nobody.
        assert_eq!(nb.best_better(&[0.0], 0.0), None);
        assert_eq!(nb.best_better(&[3.0], 9.0), None);
        assert_eq!(nb.count_within(&[1.3]), 2); // 0.4 and 0.9
        // Exactly Visual away (3.0 from 2.0) is not within.
        assert_eq!(nb.count_within(&[2.0]), 0);
        // With Visual 0.6 fish 3 no longer sees fish 0, but sees fish 1, which has fish 0,
        // itself and fish 3 around it.
        nb.rank(&swarm, &[0.6]);
        assert_eq!(nb.best_better(&[0.9], 0.81), Some((1, 3)));
    }

    #[test]
    fn within_is_the_norm_of_the_scaled_difference() {
        // Visual (2, 0.5) around the origin: (1.9, 0) is within, (0, 0.5) is not, and
        // (1.5, 0.4) is not: 0.75² + 0.8² > 1 although each component is within.
        let xs = [1.9, 0.0, 0.0, 0.5, 1.5, 0.4];
        let swarm = Swarm::from_parts(2, xs.to_vec(), vec![0.0; 3]);
        let mut nb = Neighbours::default();
        nb.rank(&swarm, &[2.0, 0.5]);
        assert_eq!(nb.count_within(&[0.0, 0.0]), 1);
        assert_eq!(nb.count_within(&[1.0, 0.0]), 2); // not (0, 0.5): 0.25 + 1
    }
}
