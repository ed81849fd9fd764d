//! One coordinator run of a sweep (or of one partition of it): jobs farmed out to the worker
//! pool, results written in job order, the manifest kept current, `--resume` continuing it.
use crate::config::{partition_jobs, SweepConfig};
use crate::pool::{Dispatcher, JobEnd, Pool, PoolError};
use crate::writer::ShardWriter;
use foresight_labeler::ipc::{Reply, Request};
use foresight_labeler::{JobFailure, JobResult};
use foresight_shards::manifest::{config_hash, Manifest, Partition, RunStats, MANIFEST_FILE};
use foresight_shards::ShardError;
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A job whose worker died this many times is recorded as failed instead of retried again.
pub const MAX_JOB_ATTEMPTS: u32 = 5;

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The configuration.
    pub config: SweepConfig,
    /// The run directory.
    pub out: PathBuf,
    /// Worker processes.
    pub workers: usize,
    /// Which slice of the sweep.
    pub partition: Partition,
    /// Continue the run in `out` from its manifest.
    pub resume: bool,
    /// The `foresight-worker` executable.
    pub worker_exe: PathBuf,
    /// Draw a progress bar (on a terminal).
    pub progress: bool,
}

/// Why a sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// `out` already holds a run and `--resume` was not given, or resume does not fit it.
    #[error("{0}")]
    Usage(String),
    /// A file could not be read or written.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// The worker pool failed.
    #[error(transparent)]
    Pool(#[from] PoolError),
}

/// What a finished run did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// The final manifest.
    pub manifest: Manifest,
    /// Jobs run in this invocation.
    pub jobs_run: usize,
}

/// The code version recorded in manifests.
pub fn code_version() -> String {
    format!(
        "foresight {} ({})",
        env!("CARGO_PKG_VERSION"),
        option_env!("FORESIGHT_GIT_COMMIT").unwrap_or("unknown commit")
    )
}

fn shard_prefix(p: Partition) -> String {
    if p.count == 1 {
        "part".into()
    } else {
        format!("part{}of{}", p.index, p.count)
    }
}

fn fresh_manifest(o: &SweepOptions, jobs_total: usize) -> Manifest {
    let config = o.config.dataset_json();
    Manifest {
        schema_version: foresight_schema::SCHEMA_VERSION,
        sweep_id: o.config.sweep_id.clone(),
        config_hash: config_hash(&config),
        config,
        code_version: code_version(),
        partitions: vec![o.partition],
        jobs_total: jobs_total as u32,
        jobs_done: 0,
        partial_records: 0,
        records: 0,
        shards: Vec::new(),
        failures: Vec::new(),
        complete: false,
        stats: None,
    }
}

/// Loads the manifest to resume from and checks it belongs to this configuration.
fn resume_manifest(
    o: &SweepOptions,
    jobs: &[foresight_labeler::Job],
) -> Result<Manifest, SweepError> {
    let path = o.out.join(MANIFEST_FILE);
    if !path.exists() {
        return Err(SweepError::Usage(format!(
            "--resume: {} does not exist (nothing to resume)",
            path.display()
        )));
    }
    let mut m = Manifest::read(&o.out)?;
    let expected = fresh_manifest(o, jobs.len());
    if m.config_hash != expected.config_hash {
        return Err(SweepError::Usage(format!(
            "--resume: {} was written for another configuration (hash {} ≠ {})",
            path.display(),
            m.config_hash,
            expected.config_hash
        )));
    }
    if m.partitions != expected.partitions {
        return Err(SweepError::Usage(format!(
            "--resume: {} is partition {:?}, not {:?}",
            path.display(),
            m.partitions,
            expected.partitions
        )));
    }
    m.verify(&o.out)?;
    // Failures of jobs not fully written are found again when those jobs rerun.
    let first_unwritten = jobs.get(m.jobs_done as usize).map_or(u32::MAX, |j| j.index);
    m.failures.retain(|f| f.job < first_unwritten);
    m.code_version = code_version();
    Ok(m)
}

fn failed_job(index: u32, reason: String) -> JobResult {
    JobResult {
        index,
        environment: None,
        records: Vec::new(),
        failures: vec![JobFailure {
            state_id: None,
            task_id: None,
            reason,
        }],
        micros: 0,
    }
}

/// Runs (or resumes) a sweep to the end.
pub fn run_sweep(o: &SweepOptions) -> Result<SweepReport, SweepError> {
    let started = Instant::now();
    let jobs = partition_jobs(o.config.jobs(), o.partition);
    std::fs::create_dir_all(&o.out).map_err(|source| ShardError::Io {
        path: o.out.clone(),
        source,
    })?;
    let manifest = if o.resume {
        resume_manifest(o, &jobs)?
    } else {
        if o.out.join(MANIFEST_FILE).exists() {
            return Err(SweepError::Usage(format!(
                "{} already holds a sweep (manifest.json): pass --resume to continue it or choose another --out",
                o.out.display()
            )));
        }
        fresh_manifest(o, jobs.len())
    };
    let start_position = manifest.jobs_done as usize;
    let skip_first = manifest.partial_records;
    let mut writer = ShardWriter::new(
        &o.out,
        &shard_prefix(o.partition),
        o.config.shard_records,
        manifest,
    )?;
    writer.save()?;
    let records_before = writer.manifest.records;

    let total_states: u64 = jobs[start_position..]
        .iter()
        .map(|j| j.states.len() as u64)
        .sum();
    let bar = if o.progress {
        ProgressBar::new(total_states)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} states  {per_sec}  ETA {eta}  {msg}",
        )
        .expect("valid template"),
    );

    let mut stats = RunStats::default();
    let mut dispatcher = Dispatcher::new(start_position..jobs.len(), MAX_JOB_ATTEMPTS);
    let mut done: BTreeMap<usize, JobResult> = BTreeMap::new();
    let mut next_write = start_position;
    let workers = o.workers.clamp(1, (jobs.len() - start_position).max(1));
    let mut pool = if start_position == jobs.len() {
        None
    } else {
        Some(Pool::start(&o.worker_exe, workers)?)
    };
    while next_write < jobs.len() {
        let mut busy = false;
        if let Some(pool) = pool.as_mut() {
            let t = Instant::now();
            let mut labelling_s = 0.0;
            busy |= dispatcher.round(
                pool,
                |p| Request::Label(Box::new(jobs[p].clone())),
                |position, end| {
                    let index = jobs[position].index;
                    let result = match end {
                        JobEnd::Reply(Reply::Done(r)) => *r,
                        JobEnd::Reply(Reply::Rejected(reason)) => {
                            failed_job(index, format!("worker rejected the job: {reason}"))
                        }
                        JobEnd::Reply(Reply::Evaluated(_)) => failed_job(
                            index,
                            "worker answered a labelling job with an evaluation".into(),
                        ),
                        JobEnd::GaveUp { attempts, status } => failed_job(
                            index,
                            format!("its worker died {attempts} times ({status})"),
                        ),
                    };
                    labelling_s += result.micros as f64 / 1e6;
                    bar.inc(jobs[position].states.len() as u64);
                    done.insert(position, result);
                },
            )?;
            // Coordinator time spent on the pool: encoding, sending, receiving, decoding.
            if busy {
                stats.ipc_s += t.elapsed().as_secs_f64();
            }
            stats.labelling_s += labelling_s;
        }
        let t = Instant::now();
        while let Some(result) = done.remove(&next_write) {
            let skip = if next_write == start_position {
                skip_first
            } else {
                0
            };
            writer.append(next_write as u32, &jobs[next_write], result, skip)?;
            next_write += 1;
            busy = true;
            bar.set_message(format!(
                "{} records in {} shards",
                writer.manifest.records,
                writer.manifest.shards.len()
            ));
        }
        stats.writing_s += t.elapsed().as_secs_f64();
        if !busy {
            // Jobs take seconds: a millisecond of latency costs nothing, and polling less
            // leaves the cores to the workers.
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    let t = Instant::now();
    writer.finish()?;
    stats.writing_s += t.elapsed().as_secs_f64();
    stats.worker_restarts = pool.as_ref().map_or(0, |p| p.restarts);
    drop(pool);
    bar.finish_and_clear();
    stats.wall_s = started.elapsed().as_secs_f64();
    // This invocation's records only: a resumed run's rate is not inflated by earlier work.
    let records_run: u64 = writer.manifest.records - records_before;
    stats.records_per_s = if stats.wall_s > 0.0 {
        records_run as f64 / stats.wall_s
    } else {
        0.0
    };
    writer.manifest.stats = Some(stats);
    writer.save()?;
    Ok(SweepReport {
        manifest: writer.manifest.clone(),
        jobs_run: jobs.len() - start_position,
    })
}

/// The `foresight-worker` executable: `$FORESIGHT_WORKER`, else next to the running program.
pub fn default_worker_exe() -> PathBuf {
    if let Some(p) = std::env::var_os("FORESIGHT_WORKER") {
        return PathBuf::from(p);
    }
    std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_owned))
        .unwrap_or_default()
        .join("foresight-worker")
}

/// A whole sweep labelled on this thread, without worker processes or resume: the same jobs,
/// records and files as [`run_sweep`] writes (for tests of downstream readers, and debugging).
pub fn run_in_process(config: &SweepConfig, out: &Path) -> Result<Manifest, SweepError> {
    let o = SweepOptions {
        config: config.clone(),
        out: out.to_path_buf(),
        workers: 0,
        partition: Partition { index: 0, count: 1 },
        resume: false,
        worker_exe: PathBuf::new(),
        progress: false,
    };
    if out.join(MANIFEST_FILE).exists() {
        return Err(SweepError::Usage(format!(
            "{} already holds a sweep (manifest.json)",
            out.display()
        )));
    }
    let jobs = config.jobs();
    let mut writer = ShardWriter::new(
        out,
        &shard_prefix(o.partition),
        config.shard_records,
        fresh_manifest(&o, jobs.len()),
    )?;
    let mut labeler = foresight_labeler::Labeler::new();
    for (position, job) in jobs.iter().enumerate() {
        let result = labeler.run(job);
        writer.append(position as u32, job, result, 0)?;
    }
    writer.finish()?;
    writer.save()?;
    Ok(writer.manifest.clone())
}
