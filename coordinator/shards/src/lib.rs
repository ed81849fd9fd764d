//! The files a sweep leaves behind, and reading them back.
//!
//! [`parquet`] writes and reads training shards (one row per [`foresight_schema::Record`],
//! zstd); [`mcap`] writes and reads replayable logs (JSON messages with JSON Schemas, zstd
//! chunks); [`manifest`] is the sweep's table of contents with checksums. Every write goes to
//! a temporary file renamed into place, so a crash never leaves a half-written shard under
//! its final name; every read verifies what it can and names the file when it fails.
#![deny(missing_docs)]

pub mod manifest;
pub mod mcap;
pub mod parquet;

use std::path::{Path, PathBuf};

/// A dataset file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// The operating system refused.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not what it should be (truncated, corrupt, wrong columns, bad JSON).
    #[error("{path}: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl ShardError {
    /// A corrupt-file error.
    pub fn corrupt(path: &Path, message: impl std::fmt::Display) -> Self {
        ShardError::Corrupt {
            path: path.to_owned(),
            message: message.to_string(),
        }
    }
}

impl From<foresight_schema::SchemaError> for ShardError {
    fn from(e: foresight_schema::SchemaError) -> Self {
        match e {
            foresight_schema::SchemaError::Io { path, source } => ShardError::Io { path, source },
            other => ShardError::Corrupt {
                path: PathBuf::new(),
                message: other.to_string(),
            },
        }
    }
}

/// SHA-256 of bytes, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex::encode(sha2::Sha256::digest(bytes))
}

/// Reads a whole file, naming it on failure.
pub fn read_file(path: &Path) -> Result<Vec<u8>, ShardError> {
    std::fs::read(path).map_err(|source| ShardError::Io {
        path: path.to_owned(),
        source,
    })
}
