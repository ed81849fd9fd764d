//! The evaluation protocol (reference.md): environments drawn with a seed, one random initial
//! state and one task sequence drawn from P(τ) per environment, every approach run over the
//! same ones; the outputs are `executions.parquet`, `summary.json`, `summary.md` and
//! `cost_by_index.png` (average cost per task against its index in the sequence).
//!
//! Environments run in parallel on a thread pool of `workers` threads (each environment is
//! grounded once and runs every approach); the results do not depend on the worker count.
#![deny(missing_docs)]

pub mod outputs;
pub mod summary;

use foresight_anticipate::evaluate::{
    run_sequence, task_sequence, Approach, Execution, SequenceSettings,
};
use foresight_anticipate::{Learned, Planning};
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{SearchConfig, SearchKind};
use foresight_schema::{Domain, Environment};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A flag or input file is unusable.
    #[error("{0}")]
    Input(String),
    /// An output could not be written.
    #[error("{path}: {message}")]
    Output {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

/// Where environments come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Generated restaurants (procedural floor plans).
    Restaurants,
    /// Restaurants on the authors' layouts (a layouts.json).
    Layouts(PathBuf),
    /// Generated ProcTHOR-like homes.
    Homes,
    /// ProcTHOR house files in a directory (each file's first house).
    Procthor(PathBuf),
}

/// A validated evaluation.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// Home or restaurant.
    pub domain: Domain,
    /// The trained model (needed by the learned approaches).
    pub model: Option<PathBuf>,
    /// Number of environments.
    pub envs: usize,
    /// Tasks per sequence.
    pub seq_len: usize,
    /// Approaches to run, in report order.
    pub approaches: Vec<Approach>,
    /// Seed of environments, states and sequences.
    pub seed: u64,
    /// Threads.
    pub workers: usize,
    /// Environment source.
    pub source: Source,
    /// Output directory.
    pub out: PathBuf,
    /// Algorithm 1 and preparation knobs.
    pub sequence: SequenceSettings,
    /// Planner time limit per task, seconds.
    pub timeout_s: f64,
    /// Draw a progress bar.
    pub progress: bool,
}

/// One environment's executions.
#[derive(Debug, Clone)]
pub struct EnvResult {
    /// Index of the environment in the evaluation.
    pub env_index: usize,
    /// Its id.
    pub env_id: String,
    /// Executions of every approach (or the reason it failed).
    pub executions: Result<Vec<Execution>, String>,
}

fn derive(seed: u64, stream: &str, i: usize) -> u64 {
    use rand::RngCore;
    foresight_world::rng::derived_rng(seed, &["eval", stream, &i.to_string()]).next_u64()
}

fn environment(o: &EvalOptions, i: usize, houses: &[PathBuf]) -> Result<Environment, String> {
    use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
    let seed = derive(o.seed, "env", i);
    let r = match &o.source {
        Source::Restaurants => restaurant::generate(
            seed,
            RestaurantSettings::default(),
            LayoutSource::Procedural,
        ),
        Source::Layouts(path) => {
            let layouts = restaurant::load_layouts(path).map_err(|e| e.to_string())?;
            let shown = path.display().to_string();
            restaurant::generate(
                seed,
                RestaurantSettings::default(),
                LayoutSource::File {
                    path: &shown,
                    layouts: &layouts,
                },
            )
        }
        Source::Homes => foresight_world::home::generate(
            seed,
            foresight_world::home::HomeSettings { rooms: None },
        ),
        Source::Procthor(_) => {
            let path = &houses[i % houses.len()];
            foresight_world::procthor::import(path, 0, seed).map(|(e, _)| e)
        }
    };
    r.map_err(|e| e.to_string())
}

/// Runs the evaluation and writes its outputs; returns the summary.
pub fn run(o: &EvalOptions) -> Result<summary::Summary, EvalError> {
    if o.envs == 0 || o.seq_len == 0 || o.approaches.is_empty() {
        return Err(EvalError::Input(
            "--envs, --seq-len and --approaches must be non-empty".into(),
        ));
    }
    let model = match &o.model {
        Some(dir) => {
            Some(foresight_gnn::Estimator::load(dir).map_err(|e| EvalError::Input(e.to_string()))?)
        }
        None if o.approaches.iter().any(|a| a.needs_model()) => {
            return Err(EvalError::Input(
                "--model is needed by anticipatory and preparation approaches".into(),
            ))
        }
        None => None,
    };
    if let Some(m) = &model {
        if m.spec().features.domain != o.domain {
            return Err(EvalError::Input(format!(
                "the model is for {} graphs, the evaluation is on {}",
                m.spec().features.domain.as_str(),
                o.domain.as_str()
            )));
        }
    }
    let houses: Vec<PathBuf> = match &o.source {
        Source::Procthor(dir) => {
            let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| EvalError::Input(format!("{}: {e}", dir.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect();
            v.sort();
            if v.is_empty() {
                return Err(EvalError::Input(format!(
                    "{}: no house .json files",
                    dir.display()
                )));
            }
            v
        }
        _ => Vec::new(),
    };
    if let Source::Layouts(p) = &o.source {
        foresight_world::restaurant::load_layouts(p)
            .map_err(|e| EvalError::Input(e.to_string()))?;
    }
    std::fs::create_dir_all(&o.out).map_err(|e| EvalError::Output {
        path: o.out.clone(),
        message: e.to_string(),
    })?;
    let bar = if o.progress {
        indicatif::ProgressBar::new((o.envs * o.approaches.len()) as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "[{elapsed_precise}] {bar:30} {pos}/{len} sequences  ETA {eta}",
        )
        .expect("valid template"),
    );
    let config = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        time_limit: Some(Duration::from_secs_f64(o.timeout_s)),
        memory_limit: Some(2 << 30),
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.workers.max(1))
        .build()
        .map_err(|e| EvalError::Input(e.to_string()))?;
    let results: Vec<EnvResult> = pool.install(|| {
        (0..o.envs)
            .into_par_iter()
            .map(|i| {
                let env = match environment(o, i, &houses) {
                    Ok(e) => e,
                    Err(reason) => {
                        return EnvResult {
                            env_index: i,
                            env_id: format!("#{i}"),
                            executions: Err(reason),
                        }
                    }
                };
                let env_id = env.id.clone();
                let run = || -> Result<Vec<Execution>, String> {
                    let initial =
                        foresight_world::states::random_state(&env, derive(o.seed, "state", i))
                            .map_err(|e| e.to_string())?;
                    let mut planning = Planning::new(env.clone(), config.clone(), false)
                        .map_err(|e| e.to_string())?;
                    let tasks = task_sequence(&planning, o.seq_len, derive(o.seed, "tasks", i));
                    let mut learned = model.clone().map(Learned::new);
                    let mut all = Vec::new();
                    for &a in &o.approaches {
                        let est = learned
                            .as_mut()
                            .map(|l| l as &mut dyn foresight_anticipate::CostEstimator);
                        let mut settings = o.sequence.clone();
                        settings.anticipatory.seed = derive(o.seed, "anticipate", i);
                        settings.prepare.seed = derive(o.seed, "prepare", i);
                        all.extend(
                            run_sequence(&mut planning, est, a, &initial, &tasks, &settings)
                                .map_err(|e| format!("{}: {e}", a.as_str()))?,
                        );
                        bar.inc(1);
                    }
                    Ok(all)
                };
                EnvResult {
                    env_index: i,
                    env_id,
                    executions: run(),
                }
            })
            .collect()
    });
    bar.finish_and_clear();
    let summary = summary::summarise(o, &results);
    outputs::write_all(&o.out, &results, &summary)?;
    Ok(summary)
}

/// The default output directory name for a domain.
pub fn default_out(domain: Domain) -> PathBuf {
    Path::new("runs").join(format!("eval-{}", domain.as_str()))
}
