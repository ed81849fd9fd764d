//! Replaying MCAP logs: a summary, re-validation of every logged plan on its logged state with
//! the independent plan validator, and regeneration of the Parquet shards.
use foresight_planner::problem::{domain_of, problem_ast};
use foresight_planner::validate::{parse_plan, validate};
use foresight_schema::{anticipatory_label, Environment};
use foresight_shards::mcap::read_log;
use foresight_shards::ShardError;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A replay problem.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A log could not be read.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// A path is neither an MCAP file nor a directory holding some.
    #[error("{0}: no MCAP logs there")]
    NoLogs(PathBuf),
}

/// One logged plan that does not check out.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrepancy {
    /// The log.
    pub log: PathBuf,
    /// The record.
    pub record: String,
    /// The task, when one plan is at fault.
    pub task_id: Option<String>,
    /// What is wrong.
    pub problem: String,
}

/// What a replay found.
#[derive(Debug, Clone, Default)]
pub struct ReplayReport {
    /// Logs read.
    pub logs: usize,
    /// Environment messages.
    pub environments: usize,
    /// Records.
    pub records: usize,
    /// Plans.
    pub plans: usize,
    /// Smallest, mean and largest label.
    pub label_min: f64,
    /// Mean label.
    pub label_mean: f64,
    /// Largest label.
    pub label_max: f64,
    /// Plans validated (with `--validate`).
    pub validated: usize,
    /// Problems found by validation.
    pub discrepancies: Vec<Discrepancy>,
    /// Parquet shards written (with `--to-parquet`).
    pub shards_written: Vec<PathBuf>,
}

/// The MCAP files a path names: the file itself, or the `.mcap` files of a directory (or of
/// its `logs/` subdirectory, for a run directory), sorted by name.
pub fn log_files(path: &Path) -> Result<Vec<PathBuf>, ReplayError> {
    if path.is_file() {
        return Ok(vec![path.to_owned()]);
    }
    let dir = if path.join(crate::writer::LOGS_DIR).is_dir() {
        path.join(crate::writer::LOGS_DIR)
    } else {
        path.to_owned()
    };
    let entries = std::fs::read_dir(&dir).map_err(|source| ShardError::Io {
        path: dir.clone(),
        source,
    })?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(ReplayError::NoLogs(path.to_owned()));
    }
    Ok(files)
}

/// Replays the logs at `paths`.
pub fn replay(
    paths: &[PathBuf],
    check: bool,
    to_parquet: Option<&Path>,
) -> Result<ReplayReport, ReplayError> {
    let mut files = Vec::new();
    for p in paths {
        files.extend(log_files(p)?);
    }
    let mut report = ReplayReport {
        label_min: f64::INFINITY,
        label_max: f64::NEG_INFINITY,
        ..ReplayReport::default()
    };
    let mut label_sum = 0.0;
    if let Some(dir) = to_parquet {
        std::fs::create_dir_all(dir).map_err(|source| ShardError::Io {
            path: dir.to_owned(),
            source,
        })?;
    }
    for file in &files {
        let log = read_log(file)?;
        report.logs += 1;
        report.environments += log.environments.len();
        report.records += log.records.len();
        for r in &log.records {
            report.plans += r.tasks.len();
            report.label_min = report.label_min.min(r.label);
            report.label_max = report.label_max.max(r.label);
            label_sum += r.label;
        }
        if check {
            let envs: HashMap<&str, &Environment> = log
                .environments
                .iter()
                .map(|e| (e.id.as_str(), e))
                .collect();
            for r in &log.records {
                validate_record(file, &envs, r, &mut report);
            }
        }
        if let Some(dir) = to_parquet {
            let name = file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "log".into());
            let out = dir.join(format!("{name}.parquet"));
            foresight_shards::parquet::write_shard(&out, &log.records)?;
            report.shards_written.push(out);
        }
    }
    report.label_mean = if report.records > 0 {
        label_sum / report.records as f64
    } else {
        0.0
    };
    if report.records == 0 {
        report.label_min = 0.0;
        report.label_max = 0.0;
    }
    Ok(report)
}

fn validate_record(
    file: &Path,
    envs: &HashMap<&str, &Environment>,
    r: &foresight_schema::Record,
    report: &mut ReplayReport,
) {
    let mut problem = |task_id: Option<&str>, what: String| {
        report.discrepancies.push(Discrepancy {
            log: file.to_owned(),
            record: r.id.to_string(),
            task_id: task_id.map(str::to_owned),
            problem: what,
        })
    };
    let Some(env) = envs.get(r.id.env_id.as_str()) else {
        problem(
            None,
            format!("environment {} is not in the log", r.id.env_id),
        );
        return;
    };
    if let Err(e) = r.state.validate(env) {
        problem(
            None,
            format!("the logged state is not a state of the environment: {e}"),
        );
        return;
    }
    if foresight_world::scene_graph::scene_graph(env, &r.state) != r.scene_graph {
        problem(
            None,
            "the logged scene graph is not the state's scene graph".into(),
        );
    }
    let label = anticipatory_label(&r.tasks);
    if (label - r.label).abs() > 1e-9 * label.abs().max(1.0) {
        problem(
            None,
            format!("label {} but the task costs give {label}", r.label),
        );
    }
    let domain = match domain_of(env.domain) {
        Ok(d) => d,
        Err(e) => {
            problem(None, format!("domain: {e}"));
            return;
        }
    };
    for t in &r.tasks {
        let Some(task) = env.tasks.get(&t.task_id) else {
            problem(Some(&t.task_id), "no such task in the environment".into());
            continue;
        };
        let pddl = problem_ast(env, Some(&r.state), &t.task_id, Some(&task.task.goal));
        let text: String = t.plan.iter().map(|s| format!("{s}\n")).collect();
        let outcome = parse_plan(&text)
            .map_err(|e| e.to_string())
            .and_then(|steps| validate(&domain, &pddl, &steps).map_err(|e| e.to_string()));
        report.validated += 1;
        match outcome {
            Ok(cost) if cost == t.cost => {}
            Ok(cost) => problem(
                Some(&t.task_id),
                format!("logged cost {} but the plan costs {cost}", t.cost),
            ),
            Err(e) => problem(Some(&t.task_id), format!("invalid plan: {e}")),
        }
    }
}
