//! Static positions: what every identification method consumes.

use nalgebra::Vector3;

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

    /// The standard errors, if every position has them.
    pub fn standard_errors(&self) -> Option<Vec<Vector3<f64>>> {
        self.items.iter().map(|p| p.se).collect()
    }
}
