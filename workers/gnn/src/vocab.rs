//! The committed table of name embeddings: every node name of both domains embedded once by
//! the real all-MiniLM-L6-v2 (`scripts/make-vocab.sh`), stored as safetensors.
use crate::GnnError;
use safetensors::tensor::{Dtype, SafeTensors};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Name of the embedding tensor in a table file (rows in `names` order).
pub const TABLE_TENSOR: &str = "embeddings";

/// The table compiled into the binary (`workers/gnn/data/minilm-vocab.safetensors`).
pub const DEFAULT_TABLE_BYTES: &[u8] = include_bytes!("../data/minilm-vocab.safetensors");
/// The path of that table in the repository, for messages.
pub const DEFAULT_TABLE_PATH: &str = "workers/gnn/data/minilm-vocab.safetensors";

/// Name embeddings with their provenance.
#[derive(Debug, Clone, PartialEq)]
pub struct EmbeddingTable {
    /// The sentence-embedding model that produced them.
    pub model: String,
    /// The script that ran it.
    pub script: String,
    /// Width of each embedding.
    pub dim: usize,
    /// The names, one per row.
    pub names: Vec<String>,
    /// Row-major `names.len() × dim` values.
    pub vectors: Vec<f32>,
    /// SHA-256 of the file the table came from.
    pub sha256: String,
    /// Where it came from (for messages).
    pub source: PathBuf,
    rows: HashMap<String, usize>,
}

impl EmbeddingTable {
    /// The table compiled into the binary.
    pub fn builtin() -> Self {
        Self::from_bytes(DEFAULT_TABLE_BYTES, Path::new(DEFAULT_TABLE_PATH))
            .expect("the committed vocabulary table parses")
    }

    /// Reads a table file.
    pub fn read(path: &Path) -> Result<Self, GnnError> {
        let bytes = std::fs::read(path).map_err(|source| GnnError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses table bytes; `path` names them in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, GnnError> {
        let bad = |m: String| GnnError::bad_file(path, m);
        let (_, meta) = SafeTensors::read_metadata(bytes).map_err(|e| bad(e.to_string()))?;
        let meta = meta.metadata().clone().unwrap_or_default();
        let field = |k: &str| {
            meta.get(k)
                .cloned()
                .ok_or_else(|| bad(format!("metadata has no {k:?}")))
        };
        let names: Vec<String> = serde_json::from_str(&field("names")?).map_err(|e| {
            bad(format!(
                "metadata \"names\" is not a JSON list of strings: {e}"
            ))
        })?;
        let st = SafeTensors::deserialize(bytes).map_err(|e| bad(e.to_string()))?;
        let t = st
            .tensor(TABLE_TENSOR)
            .map_err(|_| bad(format!("no tensor {TABLE_TENSOR:?}")))?;
        if t.dtype() != Dtype::F32 || t.shape().len() != 2 || t.shape()[0] != names.len() {
            return Err(bad(format!(
                "tensor {TABLE_TENSOR:?} is {:?} {:?}, expected F32 [{}, dim]",
                t.dtype(),
                t.shape(),
                names.len()
            )));
        }
        let dim = t.shape()[1];
        let vectors = f32_values(t.data());
        let mut rows = HashMap::new();
        for (i, n) in names.iter().enumerate() {
            if rows.insert(n.clone(), i).is_some() {
                return Err(bad(format!("name {n:?} appears twice")));
            }
        }
        Ok(EmbeddingTable {
            model: field("model")?,
            script: field("script")?,
            dim,
            names,
            vectors,
            sha256: hex::encode(Sha256::digest(bytes)),
            source: path.to_path_buf(),
            rows,
        })
    }

    /// The embedding of `name`.
    pub fn get(&self, name: &str) -> Result<&[f32], GnnError> {
        let i = *self.rows.get(name).ok_or_else(|| GnnError::UnknownName {
            name: name.to_string(),
            table: self.source.display().to_string(),
        })?;
        Ok(&self.vectors[i * self.dim..(i + 1) * self.dim])
    }

    /// Whether `name` has an embedding.
    pub fn contains(&self, name: &str) -> bool {
        self.rows.contains_key(name)
    }
}

/// Little-endian f32 values of a tensor's bytes.
pub fn f32_values(data: &[u8]) -> Vec<f32> {
    data.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}
