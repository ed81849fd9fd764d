//! The trainer of the anticipatory-cost estimator.
//!
//! [`data::load`] reads the records of sweep runs (manifests and checksums verified),
//! [`split::by_environment`] holds out whole environments, [`net::Net`] is the TransformerConv
//! network on tch, [`adagrad::Adagrad`] and [`adagrad::step_lr`] are the optimiser and
//! schedule, and [`train::train`] runs it all and writes a model directory (`model.safetensors`,
//! `model.json`, `metrics.jsonl`, `pred_vs_true.png`, `val_predictions.csv`) that
//! `foresight_gnn::Estimator` loads without libtorch.
#![deny(missing_docs)]

pub mod adagrad;
pub mod data;
pub mod net;
pub mod plot;
pub mod split;
pub mod train;
pub mod weights;

use std::path::PathBuf;

/// Why training failed.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A flag's value is out of range or conflicts with the data.
    #[error("{0}")]
    Config(String),
    /// The output directory already holds a model.
    #[error("{0} already holds a model (model.json); choose a new --out directory")]
    Exists(PathBuf),
    /// The training data could not be read.
    #[error(transparent)]
    Data(#[from] data::DataError),
    /// A record cannot be turned into features.
    #[error("record {record}: {source}")]
    Record {
        /// The record.
        record: String,
        /// Why.
        source: foresight_gnn::GnnError,
    },
    /// A model or vocabulary file is bad.
    #[error(transparent)]
    Model(#[from] foresight_gnn::GnnError),
    /// Writing an output failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}
