//! The training run: data → split → features → Adagrad/StepLR on MAE → model directory.
use crate::adagrad::{step_lr, Adagrad};
use crate::data::{self, Dataset};
use crate::net::{Net, TensorBatch};
use crate::split::{self, Split};
use crate::weights;
use crate::TrainError;
use foresight_gnn::spec::{
    EmbeddingSpec, FeatureSpec, ModelSpec, Parent, MODEL_FORMAT, MODEL_FORMAT_VERSION, SPEC_FILE,
    WEIGHTS_FILE,
};
use foresight_gnn::{
    Architecture, EmbeddingTable, EncodedGraph, Encoder, FeatureLayout, GraphBatch, Normaliser,
    WeightFile,
};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tch::{nn, Device, Kind, Tensor};

/// The reference layer widths (the authors' 785→256→128→32→8).
pub const DEFAULT_HIDDEN: [usize; 4] = [256, 128, 32, 8];
/// File of per-epoch metrics in a model directory.
pub const METRICS_FILE: &str = "metrics.jsonl";
/// Predicted-vs-true plot in a model directory.
pub const PLOT_FILE: &str = "pred_vs_true.png";
/// Validation predictions in a model directory.
pub const PREDICTIONS_FILE: &str = "val_predictions.csv";
/// Optimiser state in a model directory (Adagrad's accumulators and the step count), read by
/// `--init` so that a warm start continues the same optimiser and learning-rate schedule.
pub const OPTIMIZER_FILE: &str = "optimizer.safetensors";
/// Graphs per forward pass when evaluating.
const EVAL_BATCH: usize = 64;

/// Where to train.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceChoice {
    /// The CPU.
    Cpu,
    /// The first CUDA device.
    Cuda,
}

/// A validated training configuration (recorded in model.json).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Sweep run directories to read.
    pub data: Vec<PathBuf>,
    /// The model directory to write.
    pub out: PathBuf,
    /// Passes over the training set (ignored when `steps` is set).
    pub epochs: u64,
    /// Optimiser steps in all, if fixed.
    pub steps: Option<u64>,
    /// Graphs per step.
    pub batch_size: usize,
    /// Adagrad's learning rate.
    pub lr: f64,
    /// StepLR period, in optimiser steps.
    pub step_size: u64,
    /// StepLR factor.
    pub gamma: f64,
    /// Conv layer widths (`None`: the parent's, or [`DEFAULT_HIDDEN`]).
    pub hidden: Option<Vec<usize>>,
    /// Seed of initialisation, split and batch order.
    pub seed: u64,
    /// Device.
    pub device: DeviceChoice,
    /// A model to warm-start from.
    pub init: Option<PathBuf>,
    /// Fraction of environments held out.
    pub val_fraction: f64,
    /// Intra-op threads of libtorch (`None`: its default).
    pub threads: Option<usize>,
    /// Early stopping: end the run once the held-out MAE has not improved for this many
    /// epochs, and write the epoch with the lowest held-out MAE, not the last (`None`: run
    /// every epoch, write the last).
    #[serde(default)]
    pub patience: Option<u64>,
}

impl TrainConfig {
    /// Checks ranges; the message names the flag.
    pub fn validate(&self) -> Result<(), TrainError> {
        let bad = |m: &str| Err(TrainError::Config(m.to_string()));
        if self.data.is_empty() {
            return bad("--data: give at least one run directory");
        }
        if self.batch_size == 0 {
            return bad("--batch-size must be at least 1");
        }
        if self.steps.is_none() && self.epochs == 0 || self.steps == Some(0) {
            return bad("--epochs / --steps must be at least 1");
        }
        if !(self.lr.is_finite() && self.lr > 0.0) {
            return bad("--lr must be a positive number");
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return bad("--gamma must be in (0, 1]");
        }
        if self.step_size == 0 {
            return bad("--step-size must be at least 1");
        }
        if !(0.0..1.0).contains(&self.val_fraction) {
            return bad("--val-fraction must be in [0, 1)");
        }
        if let Some(h) = &self.hidden {
            if h.is_empty() || h.contains(&0) {
                return bad("--hidden: give positive widths, e.g. 256,128,32,8");
            }
        }
        if self.threads == Some(0) {
            return bad("--threads must be at least 1");
        }
        if self.patience == Some(0) {
            return bad("--patience must be at least 1");
        }
        if self.patience.is_some() && self.val_fraction == 0.0 {
            return bad("--patience needs held-out environments: give --val-fraction above 0");
        }
        Ok(())
    }
}

/// One line of metrics.jsonl.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochMetrics {
    /// 1-based epoch.
    pub epoch: u64,
    /// Optimiser steps so far.
    pub step: u64,
    /// Learning rate at the end of the epoch.
    pub lr: f64,
    /// Mean absolute error of the epoch's training batches (cost units, train mode).
    pub train_mae: f64,
    /// Mean absolute error on the held-out environments (cost units), if any.
    pub val_mae: Option<f64>,
    /// `val_mae` as a percentage of the mean validation label.
    pub val_mae_pct: Option<f64>,
    /// Seconds since training started.
    pub seconds: f64,
}

/// What a finished run reports (also model.json's `metrics`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// Epochs run (a last partial one counts).
    pub epochs: u64,
    /// With early stopping (`--patience`), the epoch whose weights were written: the one with
    /// the lowest held-out MAE (the final metrics below are that epoch's).
    #[serde(default)]
    pub best_epoch: Option<u64>,
    /// Optimiser steps in this run.
    pub steps: u64,
    /// Steps the optimiser had taken before this run (a warm start's parent's total).
    pub initial_step: u64,
    /// Training records and environments.
    pub train_records: usize,
    /// Training environments.
    pub train_environments: usize,
    /// Validation records.
    pub val_records: usize,
    /// Validation environments.
    pub val_environments: usize,
    /// Final training MAE, eval mode (cost units).
    pub train_mae: f64,
    /// Final validation MAE (cost units).
    pub val_mae: Option<f64>,
    /// Mean validation label.
    pub val_mean_label: Option<f64>,
    /// `val_mae` as a percentage of `val_mean_label`.
    pub val_mae_pct: Option<f64>,
    /// Mean training label.
    pub train_mean_label: f64,
    /// MAE of always predicting the mean training label, on validation (the baseline).
    pub val_mae_of_mean: Option<f64>,
    /// The `--init` model's MAE on the same held-out records (native inference): what the
    /// new model must beat to replace it.
    pub parent_val_mae: Option<f64>,
    /// Training throughput, graphs per second (forward + backward + update).
    pub train_graphs_per_s: f64,
    /// Wall time of the optimisation loop, seconds.
    pub train_seconds: f64,
}

/// Inputs prepared for training: vocabulary, normaliser, encoded graphs.
struct Prepared {
    layout: FeatureLayout,
    vocabulary: Vec<String>,
    embeddings: Vec<f32>,
    normaliser: Normaliser,
    encoded: Vec<EncodedGraph>,
    targets: Vec<f32>,
    parent: Option<(ModelSpec, WeightFile, PathBuf)>,
}

fn prepare(
    config: &TrainConfig,
    data: &Dataset,
    split: &Split,
    table: &EmbeddingTable,
) -> Result<Prepared, TrainError> {
    let attribute_names = data.examples[0].graph.attribute_names.clone();
    let layout = FeatureLayout {
        embedding_dim: table.dim,
        attribute_names,
    };
    let (vocabulary, mut embeddings, normaliser, parent) = match &config.init {
        Some(dir) => {
            let spec = ModelSpec::read(dir)?;
            let path = dir.join(WEIGHTS_FILE);
            let bytes = std::fs::read(&path).map_err(|source| TrainError::Io {
                path: path.clone(),
                source,
            })?;
            let file = WeightFile::parse(&bytes, &path)?;
            if spec.features.domain != data.domain || spec.features.layout != layout {
                return Err(TrainError::Config(format!(
                    "--init {}: the model is for {} graphs with layout {:?}, the data is {} with {:?}",
                    dir.display(),
                    spec.features.domain.as_str(),
                    spec.features.layout,
                    data.domain.as_str(),
                    layout
                )));
            }
            if let Some(h) = &config.hidden {
                if *h != spec.architecture.hidden {
                    return Err(TrainError::Config(format!(
                        "--hidden {h:?} differs from the --init model's {:?}",
                        spec.architecture.hidden
                    )));
                }
            }
            let vocabulary = spec.vocabulary.clone();
            let normaliser = spec.normaliser.clone();
            (
                vocabulary,
                Vec::new(),
                normaliser,
                Some((spec, file, dir.clone())),
            )
        }
        None => {
            let normaliser = Normaliser::fit(
                split
                    .train
                    .iter()
                    .map(|&i| (&data.examples[i].graph, data.examples[i].label)),
            );
            (Vec::new(), Vec::new(), normaliser, None)
        }
    };
    // The vocabulary is the whole table (names unseen in training still get their
    // embedding at inference), after the parent's words in the parent's order.
    let mut vocabulary = vocabulary;
    let known: std::collections::HashSet<String> = vocabulary.iter().cloned().collect();
    vocabulary.extend(table.names.iter().filter(|n| !known.contains(*n)).cloned());
    let encoder = Encoder::new(
        layout.clone(),
        normaliser.clone(),
        &vocabulary,
        table.source.display().to_string(),
    );
    let encoded = data
        .examples
        .iter()
        .map(|e| {
            encoder.encode(&e.graph).map_err(|err| TrainError::Record {
                record: e.record.clone(),
                source: err,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let targets = data
        .examples
        .iter()
        .map(|e| normaliser.normalise_label(e.label))
        .collect();
    // Embedding rows: the parent's own for its words (filled in after loading), the table's
    // for the rest.
    let inherited = parent.as_ref().map_or(0, |(s, _, _)| s.vocabulary.len());
    embeddings.resize(inherited * table.dim, 0.0);
    for name in &vocabulary[inherited..] {
        embeddings.extend_from_slice(table.get(name)?);
    }
    Ok(Prepared {
        layout,
        vocabulary,
        embeddings,
        normaliser,
        encoded,
        targets,
        parent,
    })
}

fn device(choice: DeviceChoice) -> Result<Device, TrainError> {
    match choice {
        DeviceChoice::Cpu => Ok(Device::Cpu),
        DeviceChoice::Cuda if tch::Cuda::is_available() => Ok(Device::Cuda(0)),
        DeviceChoice::Cuda => Err(TrainError::Config(
            "--device cuda: libtorch sees no CUDA device on this machine".into(),
        )),
    }
}

/// Predictions (normalised) for `indices`, eval mode, in batches.
fn predict(
    net: &Net,
    prepared: &Prepared,
    vocabulary: &Tensor,
    indices: &[usize],
    device: Device,
) -> Vec<f32> {
    let rest_dim = prepared.layout.rest_dim();
    let mut out = Vec::with_capacity(indices.len());
    tch::no_grad(|| {
        for chunk in indices.chunks(EVAL_BATCH) {
            let batch = GraphBatch::collate(chunk.iter().map(|&i| &prepared.encoded[i]));
            let tb = TensorBatch::new(&batch, vocabulary, rest_dim, device);
            let y = net.forward(&tb, false).to(Device::Cpu);
            out.extend(Vec::<f32>::try_from(&y).expect("float outputs"));
        }
    });
    out
}

fn mae(norm: &Normaliser, predicted: &[f32], labels: &[f64]) -> f64 {
    let total: f64 = predicted
        .iter()
        .zip(labels)
        .map(|(&p, &l)| (norm.denormalise_label(p) - l).abs())
        .sum();
    total / labels.len().max(1) as f64
}

fn optimizer_bytes(optimiser: &Adagrad, total_steps: u64) -> Vec<u8> {
    let values = Vec::<f32>::try_from(&optimiser.state().to(Device::Cpu)).expect("floats");
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let view = safetensors::tensor::TensorView::new(
        safetensors::tensor::Dtype::F32,
        vec![values.len()],
        &bytes,
    )
    .expect("sizes agree");
    let meta = std::collections::HashMap::from([
        ("optimizer".to_string(), "adagrad".to_string()),
        ("steps".to_string(), total_steps.to_string()),
    ]);
    safetensors::tensor::serialize([("adagrad.sum", view)], Some(meta)).expect("serialisable")
}

/// Restores a parent's optimiser state; returns its step count (0 when it saved none).
fn load_optimizer(dir: &Path, optimiser: &mut Adagrad) -> Result<u64, TrainError> {
    let path = dir.join(OPTIMIZER_FILE);
    if !path.exists() {
        return Ok(0);
    }
    let bad = |m: String| TrainError::Model(foresight_gnn::GnnError::bad_file(&path, m));
    let bytes = std::fs::read(&path).map_err(|source| TrainError::Io {
        path: path.clone(),
        source,
    })?;
    let (_, meta) =
        safetensors::SafeTensors::read_metadata(&bytes).map_err(|e| bad(e.to_string()))?;
    let steps: u64 = meta
        .metadata()
        .as_ref()
        .and_then(|m| m.get("steps"))
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| bad("no \"steps\" in the metadata".into()))?;
    let mut file = WeightFile::parse(&bytes, &path)?;
    let n = optimiser.state().numel();
    let values = file.take("adagrad.sum", &[n])?;
    optimiser
        .set_state(&Tensor::from_slice(&values))
        .map_err(bad)?;
    Ok(steps)
}

/// The state of a run at the end of an epoch, kept by early stopping: every variable of the
/// network (batch-norm statistics too), the optimiser's accumulators and the step count.
struct Snapshot {
    epoch: u64,
    step: u64,
    val_mae: f64,
    variables: Vec<(String, Tensor)>,
    optimiser: Tensor,
}

impl Snapshot {
    fn take(vs: &nn::VarStore, optimiser: &Adagrad, epoch: u64, step: u64, val_mae: f64) -> Self {
        let variables = vs
            .variables()
            .into_iter()
            .map(|(name, t)| (name, t.detach().copy()))
            .collect();
        Snapshot {
            epoch,
            step,
            val_mae,
            variables,
            optimiser: optimiser.state().copy(),
        }
    }

    /// Puts the kept values back into `vs` and `optimiser`.
    fn restore(&self, vs: &nn::VarStore, optimiser: &mut Adagrad) -> Result<(), TrainError> {
        let mut live = vs.variables();
        tch::no_grad(|| {
            for (name, kept) in &self.variables {
                live.get_mut(name).expect("the same var store").copy_(kept);
            }
        });
        optimiser
            .set_state(&self.optimiser)
            .map_err(|m| TrainError::Config(format!("restoring the best epoch: {m}")))
    }
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), TrainError> {
    let tmp = path.with_extension("tmp");
    let io = |source| TrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Trains a model as `config` says and writes its directory; returns the report.
pub fn train(config: &TrainConfig) -> Result<TrainReport, TrainError> {
    config.validate()?;
    if config.out.join(SPEC_FILE).exists() {
        return Err(TrainError::Exists(config.out.clone()));
    }
    let data = data::load(&config.data)?;
    let env_ids: Vec<&str> = data.examples.iter().map(|e| e.env_id.as_str()).collect();
    let split = split::by_environment(&env_ids, config.val_fraction, config.seed);
    if split.train.is_empty() {
        return Err(TrainError::Config(
            "no training records after the split".into(),
        ));
    }
    if config.patience.is_some() && split.val.is_empty() {
        return Err(TrainError::Config(
            "--patience needs held-out environments, and the split left none: \
             give more environments or a larger --val-fraction"
                .into(),
        ));
    }
    let table = EmbeddingTable::builtin();
    let mut prepared = prepare(config, &data, &split, &table)?;
    let hidden = match (&config.hidden, &prepared.parent) {
        (Some(h), _) => h.clone(),
        (None, Some((spec, _, _))) => spec.architecture.hidden.clone(),
        (None, None) => DEFAULT_HIDDEN.to_vec(),
    };
    let arch = Architecture::transformer_conv(prepared.layout.input_dim(), hidden);
    if let Some(t) = config.threads {
        tch::set_num_threads(t as i32);
    }
    let device = device(config.device)?;
    tch::manual_seed(config.seed as i64);
    let mut vs = nn::VarStore::new(device);
    let net = Net::new(&vs.root(), &arch, table.dim);
    if let Some((spec, file, _)) = prepared.parent.as_mut() {
        let inherited = spec.vocabulary.len();
        let rows = weights::load_into(&mut vs, &arch, file, inherited, table.dim)?;
        prepared.embeddings[..rows.len()].copy_from_slice(&rows);
    }
    let words = prepared.vocabulary.len();
    let vocabulary = Tensor::from_slice(&prepared.embeddings)
        .view([words as i64, table.dim as i64])
        .to(device);
    std::fs::create_dir_all(&config.out).map_err(|source| TrainError::Io {
        path: config.out.clone(),
        source,
    })?;
    let metrics_path = config.out.join(METRICS_FILE);
    let mut metrics_file =
        std::fs::File::create(&metrics_path).map_err(|source| TrainError::Io {
            path: metrics_path.clone(),
            source,
        })?;

    let batches_per_epoch = split.train.len().div_ceil(config.batch_size) as u64;
    let total_steps = config.steps.unwrap_or(config.epochs * batches_per_epoch);
    let labels = |idx: &[usize]| {
        idx.iter()
            .map(|&i| data.examples[i].label)
            .collect::<Vec<_>>()
    };
    let val_labels = labels(&split.val);
    let val_mean =
        (!val_labels.is_empty()).then(|| val_labels.iter().sum::<f64>() / val_labels.len() as f64);
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ 0x5eed_ba7c);
    let mut optimiser = Adagrad::new(vs.trainable_variables());
    let initial_step = match &prepared.parent {
        Some((_, _, dir)) => load_optimizer(dir, &mut optimiser)?,
        None => 0,
    };
    let bar = indicatif::ProgressBar::new(total_steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps {per_sec} ETA {eta} {msg}",
        )
        .expect("a valid template"),
    );
    let started = Instant::now();
    let mut train_seconds = 0.0;
    let mut step = 0u64;
    let mut epoch = 0u64;
    let mut graphs_trained = 0usize;
    let rest_dim = prepared.layout.rest_dim();
    let norm = prepared.normaliser.clone();
    let mut best: Option<Snapshot> = None;
    while step < total_steps {
        epoch += 1;
        let mut order = split.train.clone();
        order.shuffle(&mut rng);
        let (mut abs_sum, mut seen) = (0f64, 0usize);
        let epoch_start = Instant::now();
        for chunk in order.chunks(config.batch_size) {
            if step >= total_steps {
                break;
            }
            let batch = GraphBatch::collate(chunk.iter().map(|&i| &prepared.encoded[i]));
            let tb = TensorBatch::new(&batch, &vocabulary, rest_dim, device);
            let y: Vec<f32> = chunk.iter().map(|&i| prepared.targets[i]).collect();
            let y = Tensor::from_slice(&y).to(device);
            let predicted = net.forward(&tb, true);
            let loss = (predicted - y).abs().mean(Kind::Float);
            optimiser.zero_grad();
            loss.backward();
            optimiser.step(step_lr(
                config.lr,
                config.gamma,
                config.step_size,
                initial_step + step,
            ));
            step += 1;
            abs_sum += loss.double_value(&[]) * chunk.len() as f64;
            seen += chunk.len();
            graphs_trained += chunk.len();
            bar.inc(1);
        }
        train_seconds += epoch_start.elapsed().as_secs_f64();
        let val_mae = (!split.val.is_empty()).then(|| {
            let p = predict(&net, &prepared, &vocabulary, &split.val, device);
            mae(&norm, &p, &val_labels)
        });
        let m = EpochMetrics {
            epoch,
            step,
            lr: step_lr(
                config.lr,
                config.gamma,
                config.step_size,
                initial_step + step,
            ),
            train_mae: abs_sum / seen.max(1) as f64 * norm.label_std,
            val_mae,
            val_mae_pct: val_mae.zip(val_mean).map(|(m, l)| 100.0 * m / l),
            seconds: started.elapsed().as_secs_f64(),
        };
        bar.set_message(format!(
            "epoch {epoch} train MAE {:.1} val MAE {}",
            m.train_mae,
            val_mae.map_or("-".into(), |v| format!("{v:.1}"))
        ));
        tracing::info!(epoch, step, train_mae = m.train_mae, val_mae = ?m.val_mae, "epoch");
        let line = serde_json::to_string(&m).expect("metrics serialise");
        writeln!(metrics_file, "{line}").map_err(|source| TrainError::Io {
            path: metrics_path.clone(),
            source,
        })?;
        if let (Some(patience), Some(v)) = (config.patience, val_mae) {
            if best.as_ref().is_none_or(|b| v < b.val_mae) {
                best = Some(Snapshot::take(&vs, &optimiser, epoch, step, v));
            }
            let since = epoch - best.as_ref().expect("kept above").epoch;
            if since >= patience {
                tracing::info!(epoch, best_epoch = ?best.as_ref().map(|b| b.epoch), "early stop");
                break;
            }
        }
    }
    bar.finish_and_clear();
    // Early stopping writes the best epoch's network and optimiser, at its step count.
    let kept_step = match &best {
        Some(b) => {
            b.restore(&vs, &mut optimiser)?;
            b.step
        }
        None => step,
    };

    // Final evaluation, predictions listing and plot.
    let train_pred = predict(&net, &prepared, &vocabulary, &split.train, device);
    let train_labels = labels(&split.train);
    let val_pred = predict(&net, &prepared, &vocabulary, &split.val, device);
    let train_mean_label = train_labels.iter().sum::<f64>() / train_labels.len() as f64;
    let val_mae = (!split.val.is_empty()).then(|| mae(&norm, &val_pred, &val_labels));
    let parent_val_mae = match (&prepared.parent, split.val.is_empty()) {
        (Some((_, _, dir)), false) => {
            let parent = foresight_gnn::Estimator::load(dir)?;
            let graphs: Vec<_> = split
                .val
                .iter()
                .map(|&i| data.examples[i].graph.clone())
                .collect();
            let mut total = 0.0;
            for (chunk, labels) in graphs.chunks(EVAL_BATCH).zip(val_labels.chunks(EVAL_BATCH)) {
                let p = parent.predict(chunk)?;
                total += p
                    .iter()
                    .zip(labels)
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>();
            }
            Some(total / graphs.len() as f64)
        }
        _ => None,
    };
    let report = TrainReport {
        parent_val_mae,
        epochs: epoch,
        best_epoch: best.as_ref().map(|b| b.epoch),
        steps: step,
        initial_step,
        train_records: split.train.len(),
        train_environments: split.train_envs,
        val_records: split.val.len(),
        val_environments: split.val_envs.len(),
        train_mae: mae(&norm, &train_pred, &train_labels),
        val_mae,
        val_mean_label: val_mean,
        val_mae_pct: val_mae.zip(val_mean).map(|(m, l)| 100.0 * m / l),
        train_mean_label,
        val_mae_of_mean: (!val_labels.is_empty()).then(|| {
            val_labels
                .iter()
                .map(|l| (l - train_mean_label).abs())
                .sum::<f64>()
                / val_labels.len() as f64
        }),
        train_graphs_per_s: graphs_trained as f64 / train_seconds.max(1e-9),
        train_seconds,
    };
    let mut csv = String::from("record,environment,label,predicted\n");
    for (&i, &p) in split.val.iter().zip(&val_pred) {
        let e = &data.examples[i];
        csv.push_str(&format!(
            "{},{},{},{:.3}\n",
            e.record,
            e.env_id,
            e.label,
            norm.denormalise_label(p)
        ));
    }
    write_atomic(&config.out.join(PREDICTIONS_FILE), csv.as_bytes())?;
    let plot = crate::plot::predicted_vs_true(
        &norm,
        &data,
        (&split.train, &train_pred),
        (&split.val, &val_pred),
        &report,
    )?;
    write_atomic(&config.out.join(PLOT_FILE), &plot)?;

    write_atomic(
        &config.out.join(OPTIMIZER_FILE),
        &optimizer_bytes(&optimiser, initial_step + kept_step),
    )?;
    let bytes = weights::serialize(&vs, &arch, &prepared.embeddings, words, table.dim);
    let weights_sha256 = hex::encode(Sha256::digest(&bytes));
    write_atomic(&config.out.join(WEIGHTS_FILE), &bytes)?;
    let spec = ModelSpec {
        format: MODEL_FORMAT.into(),
        format_version: MODEL_FORMAT_VERSION,
        architecture: arch,
        features: FeatureSpec::new(
            data.domain,
            EmbeddingSpec {
                model: table.model.clone(),
                dim: table.dim,
                script: table.script.clone(),
                table_sha256: table.sha256.clone(),
            },
            prepared.layout.clone(),
        ),
        vocabulary: prepared.vocabulary.clone(),
        normaliser: norm,
        training: serde_json::to_value(config).expect("config serialises"),
        data: data.sources.clone(),
        metrics: serde_json::to_value(&report).expect("report serialises"),
        parent: prepared.parent.as_ref().map(|(spec, _, dir)| Parent {
            dir: dir.display().to_string(),
            weights_sha256: spec.weights_sha256.clone(),
            val_mae: spec.metrics.get("val_mae").and_then(|v| v.as_f64()),
        }),
        weights_sha256,
        created_by: format!("foresight-train {}", env!("CARGO_PKG_VERSION")),
    };
    let text = serde_json::to_string_pretty(&spec).expect("spec serialises") + "\n";
    write_atomic(&config.out.join(SPEC_FILE), text.as_bytes())?;
    Ok(report)
}
