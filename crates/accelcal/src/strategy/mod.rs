//! Identification strategies: how solvers are combined into a calibration.

pub mod direct;
pub mod four_phase;
pub mod joint;
pub mod monte_carlo;
pub mod swarm;
