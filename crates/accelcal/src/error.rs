//! The library's error type. Every variant says whether the user's input was at fault
//! (exit code 2) or the computation failed (exit code 1).

use crate::model::InverseError;
use std::path::PathBuf;

/// Everything that can go wrong in accelcal.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A cell or row of an input file is wrong.
    #[error("{file}:{line}: column '{column}': {message}")]
    Input {
        /// The file, as the user named it.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The column's name (or number, when the file has no header).
        column: String,
        /// What is wrong with it.
        message: String,
    },
    /// A line of a YAML input file (a noise file) is wrong: the message names its key.
    #[error("{file}:{line}: {message}")]
    Yaml {
        /// The file, as the user named it.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong with it, and the key it is given for.
        message: String,
    },
    /// A whole file is unusable (empty, no header, missing columns).
    #[error("{file}: {message}")]
    File {
        /// The file, as the user named it.
        file: String,
        /// What is wrong with it.
        message: String,
    },
    /// The data cannot determine what was asked of it (too few positions, no known
    /// orientations, …).
    #[error("{0}")]
    Data(String),
    /// JᵀJ is singular: the data cannot fix these coefficients.
    #[error(
        "the positions cannot determine {names} (singular value ratio {ratio:.1e} < 1e-10): \
         add positions that point in more different directions, or fix those coefficients",
        names = .names.join(", ")
    )]
    RankDeficient {
        /// Names of the coefficients in the unobservable directions.
        names: Vec<&'static str>,
        /// Smallest over largest singular value of the scaled Jacobian.
        ratio: f64,
    },
    /// An output would overwrite an existing file.
    #[error("{0}: already exists (use --force to replace it)")]
    Exists(PathBuf),
    /// Reading or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error (not a `source`: the message already shows it).
        error: std::io::Error,
    },
    /// The coefficients cannot calibrate a reading.
    #[error(transparent)]
    Inverse(#[from] InverseError),
    /// The data were read correctly but cannot support a result (a log that never rests, too
    /// few static intervals, a fit inconsistent with static data): exit code 1, with what to
    /// do.
    #[error("{0}")]
    Refused(String),
    /// A solver failed to produce a finite result.
    #[error("computation failed: {0}")]
    Computation(String),
}

impl Error {
    /// True when the user's input or request is at fault (exit code 2), false when the
    /// computation failed (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            Error::Computation(_) | Error::Inverse(_) | Error::Refused(_)
        )
    }
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
