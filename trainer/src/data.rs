//! Training data: every record of the given sweep runs (manifest checked, shard checksums
//! verified), with its environment, scene graph and label.
use foresight_gnn::spec::DataSource;
use foresight_schema::{Domain, SceneGraph};
use foresight_shards::manifest::Manifest;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// What can be wrong with the training data.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// A run directory or shard could not be read or failed its checks.
    #[error(transparent)]
    Shards(#[from] foresight_shards::ShardError),
    /// The data cannot be trained on (mixed domains, nothing to train on, ...).
    #[error("{dir}: {message}")]
    Unusable {
        /// The run directory concerned.
        dir: PathBuf,
        /// Why.
        message: String,
    },
}

/// One labelled graph.
#[derive(Debug, Clone)]
pub struct Example {
    /// Its environment (the unit of the train/validation split).
    pub env_id: String,
    /// Its record id, for prediction listings.
    pub record: String,
    /// The scene graph.
    pub graph: SceneGraph,
    /// V_AP of its state.
    pub label: f64,
}

/// All examples of some runs, and where they came from.
#[derive(Debug, Clone)]
pub struct Dataset {
    /// The domain of every graph.
    pub domain: Domain,
    /// The runs, as the model records them.
    pub sources: Vec<DataSource>,
    /// The examples, in run then record order.
    pub examples: Vec<Example>,
}

/// Reads every record of the runs in `dirs` (each a sweep output or merged directory).
pub fn load(dirs: &[PathBuf]) -> Result<Dataset, DataError> {
    let mut examples = Vec::new();
    let mut sources = Vec::new();
    let mut domain: Option<(Domain, PathBuf)> = None;
    for dir in dirs {
        let manifest = Manifest::read(dir)?;
        let manifest_bytes = foresight_shards::read_file(&dir.join("manifest.json"))?;
        let records = manifest.read_records(dir)?;
        if records.is_empty() {
            return Err(unusable(dir, "the run has no records"));
        }
        for r in &records {
            let d = r.scene_graph.domain;
            match &domain {
                None => domain = Some((d, dir.clone())),
                Some((first, first_dir)) if *first != d => {
                    return Err(unusable(
                        dir,
                        format!(
                            "has {} graphs but {} has {} graphs: one model per domain",
                            d.as_str(),
                            first_dir.display(),
                            first.as_str()
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
        sources.push(DataSource {
            dir: dir.display().to_string(),
            sweep_id: manifest.sweep_id.clone(),
            config_hash: manifest.config_hash.clone(),
            manifest_sha256: hex::encode(Sha256::digest(&manifest_bytes)),
            records: records.len() as u64,
        });
        examples.extend(records.into_iter().map(|r| Example {
            // Not qualified by the sweep: the same environment labelled by two sweeps (random
            // and sequence states of one ProcTHOR house) must fall on one side of the split,
            // else held-out houses leak into training. Ids are derived from what builds the
            // environment (generation seed, file, house), so equal ids are the same place.
            env_id: r.id.env_id.clone(),
            record: r.id.to_string(),
            label: r.label,
            graph: r.scene_graph,
        }));
    }
    let (domain, _) =
        domain.ok_or_else(|| unusable(Path::new("."), "no data directories given"))?;
    Ok(Dataset {
        domain,
        sources,
        examples,
    })
}

fn unusable(dir: &Path, message: impl Into<String>) -> DataError {
    DataError::Unusable {
        dir: dir.to_path_buf(),
        message: message.into(),
    }
}
