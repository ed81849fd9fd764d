//! The estimator's error type.
use std::path::PathBuf;

/// What can go wrong building features or loading and running a model.
#[derive(Debug, thiserror::Error)]
pub enum GnnError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A model or vocabulary file is malformed or does not match its description.
    #[error("{path}: {message}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A node name has no embedding.
    #[error(
        "node name {name:?} is not in the {table} vocabulary; add it with \
         `scripts/make-vocab.sh {name:?}` (which reruns all-MiniLM-L6-v2 on the whole table)"
    )]
    UnknownName {
        /// The name.
        name: String,
        /// Which table was searched.
        table: String,
    },
    /// A scene graph does not fit the model (domain, attributes, edges).
    #[error("scene graph does not fit the model: {0}")]
    Mismatch(String),
}

impl GnnError {
    /// A malformed-file error for `path`.
    pub fn bad_file(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        GnnError::BadFile {
            path: path.into(),
            message: message.to_string(),
        }
    }
}
