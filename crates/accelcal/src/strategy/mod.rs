//! Identification strategies: how solvers are combined into a calibration.

pub mod direct;
