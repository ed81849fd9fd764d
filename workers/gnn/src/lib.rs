//! The anticipatory-cost estimator outside the trainer.
//!
//! A scene graph becomes node inputs through an [`Encoder`] (name embedding from the
//! committed all-MiniLM-L6-v2 [`EmbeddingTable`], one-hot node kind, normalised position,
//! attribute bits) and edge attributes; [`ModelSpec`] is a model directory's `model.json`;
//! [`Estimator`] loads `model.json` + `model.safetensors` and evaluates the network natively,
//! batched over many graphs, so that workers need no libtorch; [`KeptPass`] and
//! [`PassChange`] evaluate a graph that differs a little from a kept one by recomputing only
//! the rows the difference reaches.
#![deny(missing_docs)]

pub mod error;
pub mod features;
pub mod incremental;
pub mod native;
pub mod packed;
pub mod spec;
pub mod vocab;

pub use error::GnnError;
pub use features::{EncodedGraph, Encoder, FeatureLayout, GraphBatch, Normaliser};
pub use incremental::{KeptPass, PassChange};
pub use native::{Estimator, WeightFile};
pub use spec::{Architecture, ModelSpec};
pub use vocab::EmbeddingTable;
