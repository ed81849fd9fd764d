//! Jobs and their results: the messages between the coordinator and a worker.
use foresight_schema::{Domain, Environment, Record};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Where a job's environment comes from. Generated environments are rebuilt from their seed
/// on the worker, so a job stays small and every worker builds the same environment.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum EnvSpec {
    /// A generated restaurant.
    Restaurant {
        /// Generator seed.
        seed: u64,
        /// Serving tables.
        serving_tables: u32,
        /// Copies of each scalable item kind.
        copies: u32,
        /// Extra movable categories.
        extra_categories: u32,
        /// Sample the layout from this file of the authors' layouts instead of procedurally.
        layouts: Option<PathBuf>,
    },
    /// A generated home.
    Home {
        /// Generator seed.
        seed: u64,
        /// Rooms (1–14); `None` draws it from the seed.
        rooms: Option<u32>,
    },
    /// An environment file written by `foresight env generate` or `import-procthor`.
    File {
        /// The file.
        path: PathBuf,
    },
    /// One house of a ProcTHOR file (`.json`, `.jsonl`, `.jsonl.gz`).
    Procthor {
        /// The file.
        path: PathBuf,
        /// The house's line in a `.jsonl` file (0 for `.json`).
        index: usize,
        /// Seed of the house's task distribution.
        task_seed: u64,
    },
}

impl EnvSpec {
    /// The domain, where the spec fixes it (files say so only once read).
    pub fn domain(&self) -> Option<Domain> {
        match self {
            EnvSpec::Restaurant { .. } => Some(Domain::Restaurant),
            EnvSpec::Home { .. } | EnvSpec::Procthor { .. } => Some(Domain::Home),
            EnvSpec::File { .. } => None,
        }
    }
}

/// How a job's states are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StatePolicy {
    /// Every state random from its seed (reference.md: items at random allowed containers,
    /// washable items dirty with p = 0.5).
    #[default]
    Random,
    /// State 0 of each environment is the tidy one (every object at home, clean), the rest
    /// random: the datasets then contain the state a robot is usually deployed in.
    HomeThenRandom,
}

/// Planner settings of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSettings {
    /// `wastar` (default, with `weight` 2), `astar` or `gbfs`. Measured on a default restaurant
    /// state (docs/BENCHMARKS.md): weighted A* + FF labels within 0.7% of A* + FF (the paper's
    /// Fast Downward `astar(ff())`) at 1/180 of the time; `astar` + `auto` gives proven optima.
    #[serde(default = "default_search")]
    pub search: String,
    /// `ff` (default; with preferred operators outside A*), `auto` (A*: the provably optimal
    /// portfolio, hmax then LM-cut under state-equation weights; others: FF), `lmcut`,
    /// `lmcut-seq`, `opcount`, `hmax`, `add`.
    #[serde(default = "default_heuristic")]
    pub heuristic: String,
    /// Weight of weighted A*.
    #[serde(default = "default_weight")]
    pub weight: f64,
    /// Time limit per task, seconds.
    #[serde(default = "default_timeout")]
    pub timeout_s: f64,
    /// Expansion limit per task.
    #[serde(default)]
    pub max_expansions: Option<u64>,
    /// Irrelevant-object pruning before each search (default on; it keeps optimal costs and
    /// solvability, docs/BENCHMARKS.md). Written only when off, so older configurations keep
    /// their hash.
    #[serde(default = "default_prune", skip_serializing_if = "is_default_prune")]
    pub prune_objects: bool,
    /// Lazy evaluation for `wastar` and `gbfs` (each state evaluated when taken from the
    /// queue, not when generated; docs/BENCHMARKS.md). Default off; written only when on, so
    /// older configurations keep their hash.
    #[serde(default, skip_serializing_if = "is_false")]
    pub lazy: bool,
    /// Home tasks that place one object (hand free) planned in closed form instead of
    /// searched: the optimal plan (`foresight_anticipate::Placements`), checked operator by
    /// operator, at a fraction of a search's time (docs/BENCHMARKS.md). The other tasks are
    /// searched as configured. Default off; written only when on, so older configurations
    /// keep their hash (and a resumed sweep its labels).
    #[serde(default, skip_serializing_if = "is_false")]
    pub closed_form: bool,
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn default_prune() -> bool {
    true
}
fn is_default_prune(v: &bool) -> bool {
    *v
}

fn default_search() -> String {
    "wastar".into()
}
fn default_heuristic() -> String {
    "ff".into()
}
fn default_weight() -> f64 {
    2.0
}
fn default_timeout() -> f64 {
    10.0
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            search: default_search(),
            heuristic: default_heuristic(),
            weight: default_weight(),
            timeout_s: default_timeout(),
            max_expansions: None,
            prune_objects: default_prune(),
            lazy: false,
            closed_form: false,
        }
    }
}

impl PlannerSettings {
    /// Checks the names and numbers; the message says which setting is wrong.
    pub fn validate(&self) -> Result<(), String> {
        if !matches!(self.search.as_str(), "astar" | "wastar" | "gbfs") {
            return Err(format!(
                "planner.search = {:?}: expected astar, wastar or gbfs",
                self.search
            ));
        }
        if !matches!(
            self.heuristic.as_str(),
            "auto" | "lmcut" | "lmcut-seq" | "opcount" | "hmax" | "ff" | "ff-balanced" | "add"
        ) {
            return Err(format!(
                "planner.heuristic = {:?}: expected auto, lmcut, lmcut-seq, opcount, hmax, ff, \
                 ff-balanced or add",
                self.heuristic
            ));
        }
        if !(self.weight.is_finite() && self.weight >= 1.0) {
            return Err(format!("planner.weight = {}: must be ≥ 1", self.weight));
        }
        if !(self.timeout_s.is_finite() && self.timeout_s > 0.0) {
            return Err(format!(
                "planner.timeout_s = {}: must be > 0",
                self.timeout_s
            ));
        }
        Ok(())
    }

    /// Whether these settings give optimal costs (the labels of reference.md).
    pub fn optimal(&self) -> bool {
        self.search == "astar"
            && matches!(
                self.heuristic.as_str(),
                "auto" | "lmcut" | "lmcut-seq" | "opcount" | "hmax"
            )
    }
}

/// One state of a job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StateSpec {
    /// Position among the environment's states.
    pub state_id: u32,
    /// Seed it is sampled from.
    pub seed: u64,
}

/// One unit of work: an environment and a batch of its states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// Position of the job in the sweep (jobs are written in this order).
    pub index: u32,
    /// The sweep's id, copied into every record.
    pub sweep_id: String,
    /// Position of the environment in the sweep.
    pub env_index: u32,
    /// The sweep's domain; an environment file of the other domain fails the job.
    pub domain: Domain,
    /// The environment.
    pub env: EnvSpec,
    /// The states to label.
    pub states: Vec<StateSpec>,
    /// How states are sampled.
    pub policy: StatePolicy,
    /// Most tasks a myopic robot does from the sampled state before it is labelled (0: label
    /// the sampled state itself); see [`crate::label::sample_state`].
    #[serde(default)]
    pub sequence_tasks: u32,
    /// Whether the diner consumes what each of those tasks served before the next
    /// ([`foresight_world::tasks::consume_served`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub consume_served: bool,
    /// Preparation run on each state (after its sequence tasks) before it is labelled; the
    /// record is the state the preparation's plan reaches. `None`: no preparation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prepare: Option<PrepareSpec>,
    /// How tasks are planned.
    pub planner: PlannerSettings,
}

/// A preparation before labelling ([`Job::prepare`]): simulated annealing on a trained
/// model's estimate, then the plan to the placements found, as in evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrepareSpec {
    /// The model directory whose estimate the annealing minimises.
    pub model: PathBuf,
    /// Annealing steps.
    pub steps: u32,
    /// SHA-256 of the model's weights when the sweep read its configuration: a worker that
    /// finds other weights there (the model was retrained meanwhile) fails the job rather
    /// than mix two models' states in one dataset.
    pub weights_sha256: String,
}

/// Something in a job that produced no record, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobFailure {
    /// The state, when one state failed (`None`: the whole job, e.g. a bad environment file).
    pub state_id: Option<u32>,
    /// The task, when planning one task failed.
    pub task_id: Option<String>,
    /// What went wrong.
    pub reason: String,
}

/// A worker's answer to a job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobResult {
    /// The job's index.
    pub index: u32,
    /// The environment (absent when it could not be built).
    pub environment: Option<Environment>,
    /// One record per state that was labelled, in the job's state order.
    pub records: Vec<Record>,
    /// States (or the whole job) that were not.
    pub failures: Vec<JobFailure>,
    /// Wall time the worker spent on the job, microseconds (statistics only; not in records).
    pub micros: u64,
}
