//! Writing results in job order: records buffered until a shard is full, then its Parquet
//! file, its MCAP log and the manifest are written (each atomically, in that order), so the
//! shards on disk are always a prefix of the sweep's records and the manifest says which.
use foresight_labeler::{Job, JobResult};
use foresight_schema::{Environment, Record};
use foresight_shards::manifest::{FailureEntry, Manifest, ShardEntry};
use foresight_shards::ShardError;
use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};

/// Directory of the Parquet shards inside a run directory.
pub const SHARDS_DIR: &str = "shards";
/// Directory of the MCAP logs inside a run directory.
pub const LOGS_DIR: &str = "logs";

/// The ordered writer of one run.
pub struct ShardWriter {
    dir: PathBuf,
    prefix: String,
    shard_records: usize,
    buffer: Vec<Record>,
    environments: BTreeMap<u32, Environment>,
    /// Jobs appended whose records are not all written: (position, records still buffered).
    unwritten: VecDeque<(u32, usize)>,
    /// Position of the next job to append.
    next_position: u32,
    /// The manifest as on disk after the last write.
    pub manifest: Manifest,
}

impl ShardWriter {
    /// A writer continuing `manifest` (fresh or loaded for `--resume`) in `dir`; shard files are
    /// named `{prefix}-{n:05}`.
    pub fn new(
        dir: &Path,
        prefix: &str,
        shard_records: u32,
        manifest: Manifest,
    ) -> Result<Self, ShardError> {
        for sub in [SHARDS_DIR, LOGS_DIR] {
            let d = dir.join(sub);
            std::fs::create_dir_all(&d).map_err(|source| ShardError::Io {
                path: d.clone(),
                source,
            })?;
            remove_stale_temporaries(&d)?;
        }
        Ok(Self {
            dir: dir.to_owned(),
            prefix: prefix.to_owned(),
            shard_records: shard_records as usize,
            buffer: Vec::new(),
            environments: BTreeMap::new(),
            unwritten: VecDeque::new(),
            next_position: manifest.jobs_done,
            manifest,
        })
    }

    /// Appends the result of the job at `position` (which must be the next one), dropping its
    /// first `skip` records (already written before a resume); writes every shard that fills.
    pub fn append(
        &mut self,
        position: u32,
        job: &Job,
        result: JobResult,
        skip: u32,
    ) -> Result<(), ShardError> {
        assert_eq!(
            position, self.next_position,
            "results are appended in job order"
        );
        self.next_position += 1;
        for f in &result.failures {
            self.manifest.failures.push(FailureEntry {
                job: job.index,
                env_index: job.env_index,
                state_id: f.state_id,
                task_id: f.task_id.clone(),
                reason: f.reason.clone(),
            });
        }
        if let Some(env) = result.environment {
            self.environments.insert(job.env_index, env);
        }
        let records: Vec<Record> = result.records.into_iter().skip(skip as usize).collect();
        self.unwritten.push_back((position, records.len()));
        self.buffer.extend(records);
        while self.buffer.len() >= self.shard_records {
            self.write_shard(self.shard_records)?;
        }
        Ok(())
    }

    /// Writes what is left and marks the manifest complete; [`ShardWriter::save`] it after
    /// adding the run's statistics.
    pub fn finish(&mut self) -> Result<(), ShardError> {
        if !self.buffer.is_empty() {
            self.write_shard(self.buffer.len())?;
        }
        self.settle();
        self.manifest.complete = self.manifest.jobs_done == self.manifest.jobs_total;
        Ok(())
    }

    /// Writes the manifest as it is (e.g. at the start of a run, so `--resume` finds it).
    pub fn save(&self) -> Result<(), ShardError> {
        self.manifest.write(&self.dir)
    }

    /// Moves `jobs_done` / `partial_records` past every job with nothing left in the buffer.
    fn settle(&mut self) {
        while let Some(&(position, 0)) = self.unwritten.front() {
            self.unwritten.pop_front();
            self.manifest.jobs_done = position + 1;
            self.manifest.partial_records = 0;
        }
    }

    fn write_shard(&mut self, n: usize) -> Result<(), ShardError> {
        let records: Vec<Record> = self.buffer.drain(..n).collect();
        let number = self.manifest.shards.len();
        let name = format!("{}-{number:05}", self.prefix);
        let parquet = format!("{SHARDS_DIR}/{name}.parquet");
        let mcap = format!("{LOGS_DIR}/{name}.mcap");
        let env_indices: std::collections::BTreeSet<u32> =
            records.iter().map(|r| r.id.env_index).collect();
        let envs: Vec<&Environment> = env_indices
            .iter()
            .filter_map(|i| self.environments.get(i))
            .collect();
        let parquet_sha256 =
            foresight_shards::parquet::write_shard(&self.dir.join(&parquet), &records)?;
        let mcap_sha256 =
            foresight_shards::mcap::write_log(&self.dir.join(&mcap), &envs, &records)?;
        // Account the written records against the jobs they came from, oldest first.
        let mut left = n;
        while left > 0 {
            self.settle();
            let front = self
                .unwritten
                .front_mut()
                .expect("buffered records belong to jobs");
            let take = front.1.min(left);
            front.1 -= take;
            left -= take;
            self.manifest.partial_records += take as u32;
        }
        self.settle();
        self.manifest.records += n as u64;
        self.manifest.shards.push(ShardEntry {
            parquet,
            mcap,
            records: n as u32,
            parquet_sha256,
            mcap_sha256,
            first: records.first().expect("n ≥ 1").id.clone(),
            last: records.last().expect("n ≥ 1").id.clone(),
        });
        // Environments no longer referenced by buffered records can go.
        // (A later job of the same environment brings it again in its result.)
        let still: std::collections::BTreeSet<u32> =
            self.buffer.iter().map(|r| r.id.env_index).collect();
        self.environments.retain(|i, _| still.contains(i));
        self.manifest.write(&self.dir)
    }
}

/// Removes `.name.tmp-PID` files a killed run left behind.
fn remove_stale_temporaries(dir: &Path) -> Result<(), ShardError> {
    let entries = std::fs::read_dir(dir).map_err(|source| ShardError::Io {
        path: dir.to_owned(),
        source,
    })?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && name.contains(".tmp-") {
            let _ = std::fs::remove_file(e.path());
        }
    }
    Ok(())
}
