//! The crate's error type: invalid options and misuse of the ask/tell protocol.

/// Everything that can go wrong when configuring or driving [`crate::Cmaes`].
///
/// Bad fitness values are not errors: NaN is ranked worst, like `+inf`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CmaesError {
    /// The start point has no coordinates.
    #[error("the start point x0 must have at least one coordinate")]
    EmptyStart,
    /// A coordinate of the start point is NaN or infinite.
    #[error("x0[{index}] = {value} is not finite")]
    NonFiniteStart {
        /// Coordinate index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// The initial step size is not a positive finite number.
    #[error("sigma0 = {sigma0} must be positive and finite")]
    InvalidSigma0 {
        /// Offending value.
        sigma0: f64,
    },
    /// Population size below 2.
    #[error("population size lambda = {lambda} must be at least 2")]
    PopulationTooSmall {
        /// Offending value.
        lambda: usize,
    },
    /// Parent number outside `1..=lambda`.
    #[error("parent number mu = {mu} must lie in 1..={lambda}")]
    InvalidParentNumber {
        /// Offending parent number.
        mu: usize,
        /// Population size.
        lambda: usize,
    },
    /// A bounds vector has the wrong length.
    #[error("bounds.{which} has {len} entries, x0 has {dim}")]
    BoundsDimension {
        /// `"lower"` or `"upper"`.
        which: &'static str,
        /// Length given.
        len: usize,
        /// Problem dimension.
        dim: usize,
    },
    /// A lower bound is not below its upper bound (or is NaN).
    #[error("bounds on coordinate {index}: lower {lower} must be below upper {upper}")]
    EmptyInterval {
        /// Coordinate index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// An integer coordinate index is out of range.
    #[error("integer coordinate {index} is out of range for dimension {dim}")]
    IntegerIndex {
        /// Offending index.
        index: usize,
        /// Problem dimension.
        dim: usize,
    },
    /// An integer coordinate's bounds contain no integer.
    #[error("integer coordinate {index}: [{lower}, {upper}] contains no integer")]
    NoIntegerInBounds {
        /// Coordinate index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// The minimum standard deviation of integer coordinates is negative or not finite.
    #[error("integer_min_std = {value} must be finite and non-negative")]
    InvalidIntegerMinStd {
        /// Offending value.
        value: f64,
    },
    /// `tell` was called without a pending population from `ask`.
    #[error("tell called without a population from ask")]
    TellWithoutAsk,
    /// `tell` got a different number of fitness values than the population size.
    #[error("tell got {got} fitness values for a population of {expected}")]
    FitnessCount {
        /// Values given.
        got: usize,
        /// Population size.
        expected: usize,
    },
}
