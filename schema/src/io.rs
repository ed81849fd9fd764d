//! Reading and writing schema files: clear errors naming the file, atomic writes.
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file could not be read, parsed, validated or written.
#[derive(Debug, thiserror::Error)]
pub enum SchemaError {
    /// The operating system refused the read or write.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The file is not valid JSON of the expected shape.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The file parsed but its content is inconsistent.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Reads and parses a JSON file, naming the file, line and column on failure.
pub fn read_json_file<T: DeserializeOwned>(path: &Path) -> Result<T, SchemaError> {
    let bytes = std::fs::read(path).map_err(|source| SchemaError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_json(path, &bytes)
}

/// Parses JSON bytes that came from `path` (used for error messages only).
pub fn parse_json<T: DeserializeOwned>(path: &Path, bytes: &[u8]) -> Result<T, SchemaError> {
    serde_json::from_slice(bytes).map_err(|e| SchemaError::Parse {
        path: path.to_owned(),
        line: e.line(),
        column: e.column(),
        message: if e.is_eof() {
            format!("file is truncated or empty ({e})")
        } else {
            e.to_string()
        },
    })
}

/// Writes `value` as pretty JSON to `path` through a temporary file in the same directory and
/// a rename, so that a reader never sees a partial file and a failure leaves nothing behind.
pub fn write_json_file_atomic<T: Serialize>(path: &Path, value: &T) -> Result<(), SchemaError> {
    let mut bytes = serde_json::to_vec_pretty(value).map_err(|e| SchemaError::Invalid {
        path: path.to_owned(),
        message: format!("cannot serialise: {e}"),
    })?;
    bytes.push(b'\n');
    write_bytes_atomic(path, &bytes)
}

/// Writes raw bytes to `path` atomically (temporary file + rename).
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), SchemaError> {
    let io_err = |source| SchemaError::Io {
        path: path.to_owned(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| SchemaError::Invalid {
            path: path.to_owned(),
            message: "output path has no file name".into(),
        })?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_error_names_file_line_and_column() {
        let err = parse_json::<serde_json::Value>(Path::new("x.json"), b"{\n  \"a\": }")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("x.json:2:"), "{err}");
    }

    #[test]
    fn truncated_file_is_called_truncated() {
        let err = parse_json::<serde_json::Value>(Path::new("t.json"), b"{\"a\": [1, 2")
            .unwrap_err()
            .to_string();
        assert!(err.contains("truncated"), "{err}");
    }

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("schema-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("v.json");
        write_json_file_atomic(&p, &serde_json::json!({"a": 1})).unwrap();
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("v.json")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
