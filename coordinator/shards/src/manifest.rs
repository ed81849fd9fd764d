//! `manifest.json`: a sweep's configuration and its hash, the code version, the shards written
//! so far with record counts and checksums, how far the jobs have got, and what failed.
//!
//! The manifest is rewritten atomically after every shard, so after a crash it describes
//! exactly the shards on disk; `jobs_done` and `partial_records` say where to resume.
use crate::ShardError;
use foresight_schema::{Record, RecordId};
use serde::{Deserialize, Serialize};
use std::path::{Component, Path, PathBuf};

/// The file name of a manifest inside its run directory.
pub const MANIFEST_FILE: &str = "manifest.json";

/// Which slice of a sweep a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Partition {
    /// This slice, 0-based.
    pub index: u32,
    /// How many slices.
    pub count: u32,
}

impl Partition {
    /// The whole sweep.
    pub const WHOLE: Partition = Partition { index: 0, count: 1 };
}

/// One written shard: its Parquet file and its MCAP log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardEntry {
    /// The Parquet file, relative to the manifest's directory.
    pub parquet: String,
    /// The MCAP log of the same records, relative to the manifest's directory.
    pub mcap: String,
    /// Records in it.
    pub records: u32,
    /// SHA-256 of the Parquet file.
    pub parquet_sha256: String,
    /// SHA-256 of the MCAP file.
    pub mcap_sha256: String,
    /// Its first record.
    pub first: RecordId,
    /// Its last record.
    pub last: RecordId,
}

/// Something that produced no record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureEntry {
    /// The job's index in the sweep.
    pub job: u32,
    /// Its environment's position in the sweep.
    pub env_index: u32,
    /// The state, or `None` when the whole job failed.
    pub state_id: Option<u32>,
    /// The task whose planning failed, if one did.
    pub task_id: Option<String>,
    /// Why.
    pub reason: String,
}

/// Timings of a run (not part of the records: they differ between runs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// Worker time spent labelling (sum over workers), seconds.
    pub labelling_s: f64,
    /// Coordinator time spent encoding, sending, receiving and decoding jobs and results.
    pub ipc_s: f64,
    /// Coordinator time spent writing shards, logs and manifests.
    pub writing_s: f64,
    /// Workers restarted after dying.
    pub worker_restarts: u32,
    /// Records written by this run (not earlier ones it resumed) per second of wall time.
    pub records_per_s: f64,
}

/// A run's table of contents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// File format version.
    pub schema_version: u32,
    /// The sweep's id.
    pub sweep_id: String,
    /// The configuration as run (paths resolved).
    pub config: serde_json::Value,
    /// SHA-256 of the canonical JSON of `config`.
    pub config_hash: String,
    /// The foresight version that wrote it.
    pub code_version: String,
    /// Which slices this manifest covers (a merged manifest lists them all).
    pub partitions: Vec<Partition>,
    /// Jobs in these partitions.
    pub jobs_total: u32,
    /// Jobs whose records are all in shards (a prefix of the partition's jobs).
    pub jobs_done: u32,
    /// Records of the next job already in shards.
    pub partial_records: u32,
    /// Records in all shards.
    pub records: u64,
    /// The shards, in record order.
    pub shards: Vec<ShardEntry>,
    /// Everything that produced no record, in job order.
    pub failures: Vec<FailureEntry>,
    /// Whether every job is done.
    pub complete: bool,
    /// Timings of the last run (absent until it ends).
    pub stats: Option<RunStats>,
}

impl Manifest {
    /// Reads `DIR/manifest.json`.
    pub fn read(dir: &Path) -> Result<Manifest, ShardError> {
        let path = dir.join(MANIFEST_FILE);
        let m: Manifest = foresight_schema::read_json_file(&path).map_err(|e| match e {
            foresight_schema::SchemaError::Io { path, source } => ShardError::Io { path, source },
            other => ShardError::corrupt(&path, other),
        })?;
        if m.schema_version != foresight_schema::SCHEMA_VERSION {
            return Err(ShardError::corrupt(
                &path,
                format!(
                    "schema_version {} (this build reads {})",
                    m.schema_version,
                    foresight_schema::SCHEMA_VERSION
                ),
            ));
        }
        Ok(m)
    }

    /// Writes `DIR/manifest.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), ShardError> {
        foresight_schema::write_json_file_atomic(&dir.join(MANIFEST_FILE), self)?;
        Ok(())
    }

    /// Checks every shard and log exists with its recorded checksum.
    pub fn verify(&self, dir: &Path) -> Result<(), ShardError> {
        for s in &self.shards {
            verified_bytes(&dir.join(&s.parquet), &s.parquet_sha256)?;
            verified_bytes(&dir.join(&s.mcap), &s.mcap_sha256)?;
        }
        Ok(())
    }

    /// Every record of every shard, in order, each shard verified against its checksum and
    /// record count first.
    pub fn read_records(&self, dir: &Path) -> Result<Vec<Record>, ShardError> {
        let mut out = Vec::with_capacity(self.records as usize);
        for s in &self.shards {
            let path = dir.join(&s.parquet);
            let bytes = verified_bytes(&path, &s.parquet_sha256)?;
            let records = crate::parquet::read_shard_bytes(&path, bytes)?;
            if records.len() != s.records as usize {
                return Err(ShardError::corrupt(
                    &path,
                    format!("{} records, the manifest says {}", records.len(), s.records),
                ));
            }
            out.extend(records);
        }
        Ok(out)
    }
}

/// A file's bytes, checked against the SHA-256 the manifest recorded for it.
fn verified_bytes(path: &Path, sha256: &str) -> Result<Vec<u8>, ShardError> {
    let bytes = crate::read_file(path)?;
    if crate::sha256_hex(&bytes) != sha256 {
        return Err(ShardError::corrupt(
            path,
            "checksum differs from the manifest's (the file is corrupt or was changed)",
        ));
    }
    Ok(bytes)
}

/// Canonical JSON (keys sorted, as serde_json's map is) and its SHA-256.
pub fn config_hash(config: &serde_json::Value) -> String {
    crate::sha256_hex(
        serde_json::to_string(config)
            .expect("JSON serialises")
            .as_bytes(),
    )
}

/// `to` relative to directory `from` (both made absolute first).
pub fn relative_path(from: &Path, to: &Path) -> Result<String, ShardError> {
    let abs = |p: &Path| {
        std::fs::canonicalize(p).map_err(|source| ShardError::Io {
            path: p.to_owned(),
            source,
        })
    };
    let (from, to) = (abs(from)?, abs(to)?);
    let f: Vec<Component> = from.components().collect();
    let t: Vec<Component> = to.components().collect();
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..f.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    Ok(rel.to_string_lossy().into_owned())
}

/// Why partition manifests cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A file problem.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// The manifests do not form one complete sweep.
    #[error("{0}")]
    Inconsistent(String),
}

/// Combines the manifests of a sweep's partitions (every partition exactly once, all
/// complete, same configuration) into one manifest in `out`, whose shard paths point at the
/// partitions' files. Shards are ordered by partition.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Manifest, MergeError> {
    let mut parts = Vec::new();
    for d in dirs {
        parts.push((d.clone(), Manifest::read(d)?));
    }
    let Some((_, first)) = parts.first() else {
        return Err(MergeError::Inconsistent("no run directories given".into()));
    };
    let first = first.clone();
    let count = first.partitions.first().map_or(1, |p| p.count);
    let mut seen = vec![false; count as usize];
    for (d, m) in &parts {
        let shown = d.display();
        if m.config_hash != first.config_hash {
            return Err(MergeError::Inconsistent(format!(
                "{shown}: configuration hash {} differs from {}'s {}",
                m.config_hash,
                dirs[0].display(),
                first.config_hash
            )));
        }
        if !m.complete {
            return Err(MergeError::Inconsistent(format!(
                "{shown}: the run is not complete ({} of {} jobs); finish it with --resume",
                m.jobs_done, m.jobs_total
            )));
        }
        for p in &m.partitions {
            if p.count != count || p.index >= count {
                return Err(MergeError::Inconsistent(format!(
                    "{shown}: partition {}/{} does not belong to a sweep of {count} partitions",
                    p.index, p.count
                )));
            }
            if std::mem::replace(&mut seen[p.index as usize], true) {
                return Err(MergeError::Inconsistent(format!(
                    "{shown}: partition {}/{count} given twice",
                    p.index
                )));
            }
        }
        m.verify(d)?;
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(MergeError::Inconsistent(format!(
            "partition {missing}/{count} is missing"
        )));
    }
    std::fs::create_dir_all(out).map_err(|source| ShardError::Io {
        path: out.to_owned(),
        source,
    })?;
    parts.sort_by_key(|(_, m)| m.partitions.iter().map(|p| p.index).min());
    let mut merged = Manifest {
        partitions: Vec::new(),
        jobs_total: 0,
        jobs_done: 0,
        partial_records: 0,
        records: 0,
        shards: Vec::new(),
        failures: Vec::new(),
        stats: None,
        ..first
    };
    for (d, m) in parts {
        merged.partitions.extend(&m.partitions);
        merged.jobs_total += m.jobs_total;
        merged.jobs_done += m.jobs_done;
        merged.records += m.records;
        for mut s in m.shards {
            s.parquet = relative_path(out, &d.join(&s.parquet))?;
            s.mcap = relative_path(out, &d.join(&s.mcap))?;
            merged.shards.push(s);
        }
        merged.failures.extend(m.failures);
    }
    merged.partitions.sort_by_key(|p| p.index);
    merged.failures.sort_by_key(|f| (f.job, f.state_id));
    merged.complete = true;
    merged.write(out)?;
    Ok(merged)
}
