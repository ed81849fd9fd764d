//! `model.json`: what a model directory holds besides its weights — architecture, feature
//! layout, vocabulary, normaliser, training configuration, data provenance and metrics — and
//! the names and shapes of the tensors in `model.safetensors`.
use crate::features::{FeatureLayout, Normaliser, NODE_KINDS};
use crate::GnnError;
use foresight_schema::{Domain, NodeKind};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `format` of every model.json.
pub const MODEL_FORMAT: &str = "foresight-gnn";
/// Version of the model directory layout; bumped on incompatible changes.
pub const MODEL_FORMAT_VERSION: u32 = 1;
/// The weights file in a model directory.
pub const WEIGHTS_FILE: &str = "model.safetensors";
/// The description file in a model directory.
pub const SPEC_FILE: &str = "model.json";
/// Tensor holding the vocabulary's name embeddings (rows in `vocabulary` order).
pub const VOCABULARY_TENSOR: &str = "vocabulary.embeddings";

/// The network: TransformerConv layers with BatchNorm and LeakyReLU, mean+add readout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Architecture {
    /// Layer type (`transformer-conv`, PyG's `TransformerConv` semantics).
    pub kind: String,
    /// Width of a node's input vector.
    pub input_dim: usize,
    /// Output width of each conv layer.
    pub hidden: Vec<usize>,
    /// Attention heads (1).
    pub heads: usize,
    /// Width of the edge attribute (1).
    pub edge_dim: usize,
    /// LeakyReLU slope.
    pub negative_slope: f64,
    /// BatchNorm epsilon.
    pub batch_norm_eps: f64,
    /// Graph readout (`mean+add`: concatenated mean and sum pools).
    pub readout: String,
}

impl Architecture {
    /// The reference architecture for `input_dim` inputs and these layer widths.
    pub fn transformer_conv(input_dim: usize, hidden: Vec<usize>) -> Self {
        Architecture {
            kind: "transformer-conv".into(),
            input_dim,
            hidden,
            heads: 1,
            edge_dim: 1,
            negative_slope: 0.1,
            batch_norm_eps: 1e-5,
            readout: "mean+add".into(),
        }
    }

    /// Input and output width of conv layer `l`.
    pub fn layer_dims(&self, l: usize) -> (usize, usize) {
        let input = if l == 0 {
            self.input_dim
        } else {
            self.hidden[l - 1]
        };
        (input, self.hidden[l])
    }

    /// Every weight tensor's name and shape (PyG's parameter names), vocabulary excluded.
    pub fn tensor_shapes(&self) -> Vec<(String, Vec<usize>)> {
        let mut out = Vec::new();
        for l in 0..self.hidden.len() {
            let (i, o) = self.layer_dims(l);
            for lin in ["lin_query", "lin_key", "lin_value", "lin_skip"] {
                out.push((format!("convs.{l}.{lin}.weight"), vec![o, i]));
                out.push((format!("convs.{l}.{lin}.bias"), vec![o]));
            }
            out.push((format!("convs.{l}.lin_edge.weight"), vec![o, self.edge_dim]));
            for p in ["weight", "bias", "running_mean", "running_var"] {
                out.push((format!("norms.{l}.{p}"), vec![o]));
            }
        }
        let last = *self.hidden.last().unwrap_or(&0);
        out.push(("lin.weight".into(), vec![1, 2 * last]));
        out.push(("lin.bias".into(), vec![1]));
        out
    }
}

/// Where the name embeddings came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmbeddingSpec {
    /// The sentence-embedding model.
    pub model: String,
    /// Its output width.
    pub dim: usize,
    /// The script that ran it.
    pub script: String,
    /// SHA-256 of the table file the vocabulary was taken from.
    pub table_sha256: String,
}

/// One named span of a node's input vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// What it holds.
    pub name: String,
    /// First index.
    pub offset: usize,
    /// Width.
    pub len: usize,
}

/// The node inputs a model expects.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureSpec {
    /// Domain of the graphs it was trained on.
    pub domain: Domain,
    /// The embedding's provenance.
    pub embedding: EmbeddingSpec,
    /// The layout.
    pub layout: FeatureLayout,
    /// Node kinds in one-hot order.
    pub node_kinds: Vec<NodeKind>,
    /// The input vector's spans, for readers of the weights.
    pub segments: Vec<Segment>,
}

impl FeatureSpec {
    /// The spec of `layout` for `domain` with `embedding`.
    pub fn new(domain: Domain, embedding: EmbeddingSpec, layout: FeatureLayout) -> Self {
        let e = layout.embedding_dim;
        let a = layout.attribute_names.len();
        let segments = vec![
            Segment {
                name: "name_embedding".into(),
                offset: 0,
                len: e,
            },
            Segment {
                name: "node_kind_one_hot".into(),
                offset: e,
                len: NODE_KINDS,
            },
            Segment {
                name: "position_normalised".into(),
                offset: e + NODE_KINDS,
                len: 2,
            },
            Segment {
                name: "attribute_bits".into(),
                offset: e + NODE_KINDS + 2,
                len: a,
            },
        ];
        FeatureSpec {
            domain,
            embedding,
            layout,
            node_kinds: NodeKind::ALL.to_vec(),
            segments,
        }
    }
}

/// A data set a model was trained on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataSource {
    /// The run directory, as given.
    pub dir: String,
    /// Its sweep id.
    pub sweep_id: String,
    /// Its configuration hash.
    pub config_hash: String,
    /// SHA-256 of its manifest.json.
    pub manifest_sha256: String,
    /// Records read from it.
    pub records: u64,
}

/// The model a warm-started model started from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parent {
    /// Its directory, as given.
    pub dir: String,
    /// SHA-256 of its weights file.
    pub weights_sha256: String,
    /// Its validation MAE, when it recorded one.
    pub val_mae: Option<f64>,
}

/// The contents of `model.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// [`MODEL_FORMAT_VERSION`] when written.
    pub format_version: u32,
    /// The network.
    pub architecture: Architecture,
    /// Its inputs.
    pub features: FeatureSpec,
    /// Node names with embeddings, in the row order of [`VOCABULARY_TENSOR`].
    pub vocabulary: Vec<String>,
    /// Input and label normalisation.
    pub normaliser: Normaliser,
    /// The training configuration (the trainer's; opaque here).
    pub training: serde_json::Value,
    /// The data it was trained on.
    pub data: Vec<DataSource>,
    /// Final metrics (the trainer's; opaque here).
    pub metrics: serde_json::Value,
    /// The model it was warm-started from.
    pub parent: Option<Parent>,
    /// SHA-256 of `model.safetensors`.
    pub weights_sha256: String,
    /// Program and version that wrote it.
    pub created_by: String,
}

impl ModelSpec {
    /// Reads and checks `DIR/model.json`.
    pub fn read(dir: &Path) -> Result<Self, GnnError> {
        let path = dir.join(SPEC_FILE);
        let text = std::fs::read_to_string(&path).map_err(|source| GnnError::Io {
            path: path.clone(),
            source,
        })?;
        let spec: ModelSpec =
            serde_json::from_str(&text).map_err(|e| GnnError::bad_file(&path, e))?;
        spec.check().map_err(|m| GnnError::bad_file(&path, m))?;
        Ok(spec)
    }

    /// Writes `DIR/model.json`.
    pub fn write(&self, dir: &Path) -> Result<(), GnnError> {
        let path = dir.join(SPEC_FILE);
        let text = serde_json::to_string_pretty(self).expect("a spec serialises");
        std::fs::write(&path, text + "\n").map_err(|source| GnnError::Io { path, source })
    }

    /// Internal consistency: format, version, widths.
    pub fn check(&self) -> Result<(), String> {
        if self.format != MODEL_FORMAT {
            return Err(format!(
                "format is {:?}, expected {MODEL_FORMAT:?}",
                self.format
            ));
        }
        if self.format_version != MODEL_FORMAT_VERSION {
            return Err(format!(
                "format_version {} is not the supported {MODEL_FORMAT_VERSION}",
                self.format_version
            ));
        }
        let a = &self.architecture;
        if a.kind != "transformer-conv" || a.readout != "mean+add" {
            return Err(format!(
                "unsupported architecture {:?} with readout {:?}",
                a.kind, a.readout
            ));
        }
        if a.heads != 1 || a.edge_dim != 1 {
            return Err(format!(
                "only 1 head and edge_dim 1 are supported (got {} and {})",
                a.heads, a.edge_dim
            ));
        }
        if a.hidden.is_empty() || a.hidden.contains(&0) {
            return Err(format!(
                "hidden widths {:?} must be non-empty and positive",
                a.hidden
            ));
        }
        let layout = &self.features.layout;
        if a.input_dim != layout.input_dim() {
            return Err(format!(
                "input_dim {} does not match the feature layout's {}",
                a.input_dim,
                layout.input_dim()
            ));
        }
        if self.features.embedding.dim != layout.embedding_dim {
            return Err(format!(
                "embedding dim {} does not match the layout's {}",
                self.features.embedding.dim, layout.embedding_dim
            ));
        }
        if self.features.node_kinds != NodeKind::ALL {
            return Err(format!(
                "node kinds {:?} are not this build's {:?}",
                self.features.node_kinds,
                NodeKind::ALL
            ));
        }
        Ok(())
    }
}
