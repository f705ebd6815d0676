//! Static positions: what every identification method consumes.

use crate::detect::stillness::{MOVE_MIN_G, MOVE_SE};
use nalgebra::Vector3;

/// Whether two mean readings (with their standard errors, sensor units) are the same
/// orientation within their noise: closer than [`MOVE_SE`] standard errors of their difference
/// or [`MOVE_MIN_G`] of `one_g`, the tolerance within which the detector calls the block means
/// of one rest still (docs/logs.md).
pub fn same_orientation(
    a: &Vector3<f64>,
    se_a: &Vector3<f64>,
    b: &Vector3<f64>,
    se_b: &Vector3<f64>,
    one_g: f64,
) -> bool {
    let se = (se_a.component_mul(se_a) + se_b.component_mul(se_b)).map(f64::sqrt);
    (a - b).norm() <= (MOVE_SE * se.norm()).max(MOVE_MIN_G * one_g)
}

/// For each of `readings` (mean, standard error), the index of the first earlier reading at
/// the same orientation ([`same_orientation`]), or its own index: the distinct orientations
/// are the readings that are their own representative. 1 g is the median norm.
pub fn orientation_groups(readings: &[(Vector3<f64>, Vector3<f64>)]) -> Vec<usize> {
    let mut norms: Vec<f64> = readings.iter().map(|(n, _)| n.norm()).collect();
    norms.sort_by(f64::total_cmp);
    let one_g = norms.get(norms.len() / 2).copied().unwrap_or(0.0);
    let mut group: Vec<usize> = Vec::with_capacity(readings.len());
    for (j, (n, se)) in readings.iter().enumerate() {
        let first = (0..j)
            .filter(|&i| group[i] == i)
            .find(|&i| same_orientation(&readings[i].0, &readings[i].1, n, se, one_g));
        group.push(first.unwrap_or(j));
    }
    group
}

/// One static position: the mean raw output over it and what else is known of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Position {
    /// Mean raw output N over the position (sensor units).
    pub n: Vector3<f64>,
    /// Standard error of that mean, per axis (sensor units), when known.
    pub se: Option<Vector3<f64>>,
    /// The true specific force in the reference frame (g), when the orientation is known
    /// (turntable or simulation).
    pub known: Option<Vector3<f64>>,
}

/// A set of static positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Positions {
    /// The positions, in the order they were recorded.
    pub items: Vec<Position>,
}

impl Positions {
    /// Positions from raw readings alone.
    pub fn from_readings(readings: impl IntoIterator<Item = Vector3<f64>>) -> Self {
        Positions {
            items: readings
                .into_iter()
                .map(|n| Position {
                    n,
                    se: None,
                    known: None,
                })
                .collect(),
        }
    }

    /// Number of positions m.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when there are no positions.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The mean raw readings, in order.
    pub fn readings(&self) -> Vec<Vector3<f64>> {
        self.items.iter().map(|p| p.n).collect()
    }

    /// The known orientations, if every position has one.
    pub fn known(&self) -> Option<Vec<Vector3<f64>>> {
        self.items.iter().map(|p| p.known).collect()
    }

    /// Number of distinct orientations ([`orientation_groups`]): what every "needs N" rule
    /// counts, so that a pose repeated or a rest split in two does not count twice.
    pub fn distinct_orientations(&self) -> usize {
        let readings: Vec<_> = self
            .items
            .iter()
            .map(|p| (p.n, p.se.unwrap_or_else(Vector3::zeros)))
            .collect();
        let group = orientation_groups(&readings);
        (0..group.len()).filter(|&j| group[j] == j).count()
    }

    /// The standard errors, if every position has them.
    pub fn standard_errors(&self) -> Option<Vec<Vector3<f64>>> {
        self.items.iter().map(|p| p.se).collect()
    }
}
