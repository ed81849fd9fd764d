//! `sweep`, `replay` and `manifest merge`: flags checked here, the work in foresight-sweep.
use crate::cli::SweepArgs;
use crate::commands::{fail, ExitCode, Outcome};
use anyhow::anyhow;
use foresight_shards::manifest::{merge as merge_manifests, MergeError, Partition};
use foresight_shards::ShardError;
use foresight_sweep::config::parse_partition;
use foresight_sweep::replay::{replay as replay_logs, ReplayError};
use foresight_sweep::{run_sweep, SweepConfig, SweepError, SweepOptions};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

fn shard_failure(e: ShardError) -> crate::commands::Failure {
    match e {
        ShardError::Corrupt { .. } => fail(ExitCode::BadInput, e),
        ShardError::Io { .. } => fail(ExitCode::Output, e),
    }
}

/// Runs `foresight sweep`.
pub fn sweep(a: SweepArgs) -> Outcome {
    let mut config = match &a.config {
        Some(path) => SweepConfig::read(path).map_err(|e| fail(ExitCode::BadInput, e))?,
        None => SweepConfig::embedded_default(),
    };
    if let Some(seed) = a.seed {
        config.seed = seed;
    }
    if let Some(id) = &a.sweep_id {
        if id.is_empty() || id.contains(['/', '\\']) {
            return Err(fail(
                ExitCode::Usage,
                anyhow!("--sweep-id {id:?}: give a non-empty name without slashes"),
            ));
        }
        config.sweep_id = id.clone();
    }
    let partition = match &a.partition {
        Some(p) => parse_partition(p).map_err(|e| fail(ExitCode::Usage, anyhow!(e)))?,
        None => Partition::WHOLE,
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&config.sweep_id));
    let worker_exe = crate::commands::worker_exe()?;
    let options = SweepOptions {
        workers: a.workers.unwrap_or(config.workers) as usize,
        config,
        out: out.clone(),
        partition,
        resume: a.resume,
        worker_exe,
        progress: std::io::stderr().is_terminal(),
    };
    let report = run_sweep(&options).map_err(|e| match e {
        SweepError::Usage(_) => fail(ExitCode::Usage, e),
        SweepError::Shard(s) => shard_failure(s),
        SweepError::Pool(_) => fail(ExitCode::Worker, e),
    })?;
    let m = &report.manifest;
    let stats = m.stats.clone().unwrap_or_default();
    let share = |s: f64| {
        if stats.wall_s > 0.0 {
            100.0 * s / stats.wall_s
        } else {
            0.0
        }
    };
    if a.json {
        let summary = serde_json::json!({
            "sweep_id": m.sweep_id, "out": out, "records": m.records, "shards": m.shards.len(),
            "jobs": m.jobs_total, "jobs_run": report.jobs_run, "failures": m.failures.len(),
            "complete": m.complete, "stats": stats,
        });
        println!("{summary}");
    } else {
        println!(
            "sweep {}: {} records in {} shards from {} jobs ({} run now), {} failures; {:.1} s, {:.1} records/s; IPC {:.2}%, writing {:.2}% of the wall time; {} worker restarts",
            m.sweep_id,
            m.records,
            m.shards.len(),
            m.jobs_total,
            report.jobs_run,
            m.failures.len(),
            stats.wall_s,
            stats.records_per_s,
            share(stats.ipc_s),
            share(stats.writing_s),
            stats.worker_restarts,
        );
        println!("manifest: {}", out.join("manifest.json").display());
    }
    if !m.failures.is_empty() {
        for f in m.failures.iter().take(10) {
            eprintln!(
                "failed: job {} env {} state {} task {}: {}",
                f.job,
                f.env_index,
                f.state_id.map_or("-".into(), |s| s.to_string()),
                f.task_id.as_deref().unwrap_or("-"),
                f.reason
            );
        }
        return Err(fail(
            ExitCode::PartialFailure,
            anyhow!(
                "{} jobs or states failed (all listed in {})",
                m.failures.len(),
                out.join("manifest.json").display()
            ),
        ));
    }
    Ok(())
}

/// Runs `foresight replay`.
pub fn replay(logs: &[PathBuf], validate: bool, to_parquet: Option<&Path>, json: bool) -> Outcome {
    let report = replay_logs(logs, validate, to_parquet).map_err(|e| match e {
        ReplayError::Shard(s) => shard_failure(s),
        ReplayError::NoLogs(_) => fail(ExitCode::BadInput, e),
    })?;
    if json {
        let summary = serde_json::json!({
            "logs": report.logs, "environments": report.environments, "records": report.records,
            "plans": report.plans, "label_min": report.label_min, "label_mean": report.label_mean,
            "label_max": report.label_max, "validated": report.validated,
            "discrepancies": report.discrepancies.len(), "shards_written": report.shards_written,
        });
        println!("{summary}");
    } else {
        println!(
            "{} logs: {} environments, {} records, {} plans; label min {:.1} mean {:.1} max {:.1}",
            report.logs,
            report.environments,
            report.records,
            report.plans,
            report.label_min,
            report.label_mean,
            report.label_max
        );
        if validate {
            println!(
                "validated {} plans: {} discrepancies",
                report.validated,
                report.discrepancies.len()
            );
        }
        for s in &report.shards_written {
            println!("wrote {}", s.display());
        }
    }
    if !report.discrepancies.is_empty() {
        for d in report.discrepancies.iter().take(20) {
            eprintln!(
                "{}: {} task {}: {}",
                d.log.display(),
                d.record,
                d.task_id.as_deref().unwrap_or("-"),
                d.problem
            );
        }
        return Err(fail(
            ExitCode::PartialFailure,
            anyhow!(
                "{} logged plans or labels do not check out",
                report.discrepancies.len()
            ),
        ));
    }
    Ok(())
}

/// Runs `foresight manifest merge`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Outcome {
    let m = merge_manifests(dirs, out).map_err(|e| match e {
        MergeError::Shard(s) => shard_failure(s),
        MergeError::Inconsistent(_) => fail(ExitCode::BadInput, e),
    })?;
    println!(
        "merged {} partitions: {} records in {} shards, {} failures → {}",
        m.partitions.len(),
        m.records,
        m.shards.len(),
        m.failures.len(),
        out.join("manifest.json").display()
    );
    Ok(())
}
