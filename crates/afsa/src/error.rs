//! Errors of configuration and of objectives.

use thiserror::Error;

/// Everything that can go wrong before or during a swarm run.
///
/// Bad configuration is reported before any evaluation of the objective, so that a caller
/// never pays for a run that could not have been meaningful.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AfsaError {
    /// The swarm has no fish (N = 0).
    #[error("the swarm needs at least one fish (N = 0 was given)")]
    NoFish,
    /// The problem has no dimensions.
    #[error("the start point is empty: the problem needs at least one dimension")]
    EmptyStart,
    /// A component of the start point is NaN or infinite.
    #[error("start[{index}] = {value} is not finite")]
    NonFiniteStart {
        /// Dimension index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A vector parameter has neither one component (broadcast) nor one per dimension.
    #[error("{name} has {got} components, expected 1 or {expected} (one per dimension)")]
    DimensionMismatch {
        /// Parameter name, e.g. "visual".
        name: &'static str,
        /// The problem dimension D.
        expected: usize,
        /// The length that was given.
        got: usize,
    },
    /// A per-dimension length (Visual, Step, Visual_min) is not finite and positive.
    #[error("{name}[{index}] = {value} must be finite and > 0")]
    NonPositive {
        /// Parameter name.
        name: &'static str,
        /// Dimension index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The crowd factor δ lies outside the open interval (0, 1).
    #[error("crowd factor δ = {0} must lie in (0, 1)")]
    CrowdFactor(f64),
    /// The contraction factor range is empty or leaves (0, 1].
    #[error(
        "contraction range [CF_min, CF_max] = [{min}, {max}] must satisfy 0 < CF_min <= CF_max <= 1"
    )]
    ContractionRange {
        /// CF_min.
        min: f64,
        /// CF_max.
        max: f64,
    },
    /// A box bound is NaN or has lo > hi.
    #[error("bounds[{index}] = [{lo}, {hi}] is not an interval (need lo <= hi, no NaN)")]
    Bounds {
        /// Dimension index.
        index: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Any other parameter outside its domain.
    #[error("{name} = {value}: {rule}")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// The offending value, as text.
        value: String,
        /// What the value must satisfy.
        rule: &'static str,
    },
    /// The objective (an argmin `CostFunction`) returned an error, or argmin failed.
    #[error("objective or executor failed: {0}")]
    Objective(String),
}

impl AfsaError {
    /// Recovers an `AfsaError` that went through argmin's `anyhow` error, or wraps any other
    /// error (from a user's `CostFunction` or an observer) as [`AfsaError::Objective`].
    pub fn from_argmin(err: argmin::core::Error) -> Self {
        match err.downcast::<AfsaError>() {
            Ok(e) => e,
            Err(other) => AfsaError::Objective(format!("{other:#}")),
        }
    }
}
