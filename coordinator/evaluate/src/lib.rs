//! The evaluation protocol (reference.md): environments drawn with a seed, one random initial
//! state and one task sequence drawn from P(τ) per environment, every approach run over the
//! same ones; the outputs are `executions.parquet`, `summary.json`, `summary.md` and
//! `cost_by_index.png` (average cost per task against its index in the sequence).
//!
//! Each environment is one job (grounded once, every approach run in it): on the pipeline's
//! planner worker processes (`foresight-worker` over iceoryx2, restarted when they die) when
//! a worker executable is given, else on a thread pool in this process. The results depend
//! on neither the worker count nor where the jobs ran.
#![deny(missing_docs)]

pub mod outputs;
pub mod summary;

pub mod workers;

use foresight_anticipate::evaluate::{
    run_environment, Approach, EnvironmentJob, Execution, SequenceSettings,
};
use foresight_schema::{Domain, Environment};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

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
    /// The worker processes could not be started or kept running.
    #[error("workers: {0}")]
    Workers(String),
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
    /// The planner worker executable (`foresight-worker`): jobs run on that many worker
    /// processes; `None` runs them on threads of this process.
    pub worker_exe: Option<PathBuf>,
    /// Algorithm 1 and preparation knobs.
    pub sequence: SequenceSettings,
    /// Planner time limit per task, seconds.
    pub timeout_s: f64,
    /// Lazy evaluation in every plan ([`foresight_anticipate::evaluate::evaluation_search`]).
    pub lazy: bool,
    /// The balanced FF for goals beyond a task
    /// ([`foresight_anticipate::planning::Planning::balancing_goals`]).
    pub balanced_ff: bool,
    /// Predicates FF's relaxation leaves out in every plan
    /// ([`foresight_anticipate::evaluate::default_relaxation_ignores`]).
    pub relaxation_ignores: Vec<String>,
    /// Home placements in closed form
    /// ([`foresight_anticipate::evaluate::default_closed_form`]).
    pub closed_form: bool,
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.workers.max(1))
        .build()
        .map_err(|e| EvalError::Input(e.to_string()))?;
    // Environments are built here (in parallel: generation costs tens of milliseconds each),
    // so that an environment that cannot be built fails before any job is sent.
    let jobs: Vec<Result<EnvironmentJob, String>> = pool.install(|| {
        (0..o.envs)
            .into_par_iter()
            .map(|i| {
                let mut settings = o.sequence.clone();
                settings.anticipatory.seed = derive(o.seed, "anticipate", i);
                settings.prepare.seed = derive(o.seed, "prepare", i);
                environment(o, i, &houses).map(|env| EnvironmentJob {
                    index: i,
                    env,
                    state_seed: derive(o.seed, "state", i),
                    tasks_seed: derive(o.seed, "tasks", i),
                    seq_len: o.seq_len,
                    approaches: o.approaches.clone(),
                    settings,
                    timeout_s: o.timeout_s,
                    lazy: o.lazy,
                    balanced_ff: o.balanced_ff,
                    relaxation_ignores: o.relaxation_ignores.clone(),
                    closed_form: o.closed_form,
                    // Absolute: worker processes need not share this one's directory.
                    model: o
                        .model
                        .as_ref()
                        .map(|m| m.canonicalize().unwrap_or(m.clone())),
                })
            })
            .collect()
    });
    let runnable: Vec<EnvironmentJob> = jobs.iter().filter_map(|j| j.clone().ok()).collect();
    let mut outcomes: Vec<Result<Vec<Execution>, String>> = match &o.worker_exe {
        Some(exe) => workers::run_jobs(exe, o.workers, &runnable, |_| {
            bar.inc(o.approaches.len() as u64)
        })?,
        None => pool.install(|| {
            runnable
                .par_iter()
                .map(|job| run_environment(job, model.as_ref(), || bar.inc(1)))
                .collect()
        }),
    }
    .into_iter()
    .rev()
    .collect();
    let results: Vec<EnvResult> = jobs
        .into_iter()
        .enumerate()
        .map(|(i, job)| match job {
            Ok(job) => EnvResult {
                env_index: i,
                env_id: job.env.id.clone(),
                executions: outcomes.pop().expect("one outcome per runnable job"),
            },
            Err(reason) => EnvResult {
                env_index: i,
                env_id: format!("#{i}"),
                executions: Err(reason),
            },
        })
        .collect();
    bar.finish_and_clear();
    let summary = summary::summarise(o, &results);
    outputs::write_all(&o.out, &results, &summary)?;
    Ok(summary)
}

/// The default output directory name for a domain.
pub fn default_out(domain: Domain) -> PathBuf {
    Path::new("runs").join(format!("eval-{}", domain.as_str()))
}
