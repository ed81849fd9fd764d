//! The error type of environment construction and loading.
use std::path::PathBuf;

/// Why an environment could not be built, loaded or checked.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// A location (a container's access pose, the start pose) cannot be reached or placed.
    #[error("location {location} is unreachable: {reason}")]
    Unreachable {
        /// The location's id.
        location: String,
        /// Why.
        reason: String,
    },
    /// A generator could not fit what it was asked for.
    #[error("cannot generate environment: {0}")]
    Generation(String),
    /// An input file is malformed.
    #[error("{path}: {message}")]
    BadInput {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// Reading or parsing a schema file failed.
    #[error(transparent)]
    Schema(#[from] foresight_schema::SchemaError),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, WorldError>;
