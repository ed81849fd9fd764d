//! Running an approach over a sequence of tasks: the unit of the evaluation. Every approach
//! sees the same environment, initial state and task sequence; each execution's cost is the
//! plan's cost, and preparation's cost (idle time) is reported beside it.
use crate::anticipatory::{self, AnticipatorySettings};
use crate::estimate::CostEstimator;
use crate::planning::{PlanError, Planning};
use crate::prepare::{prepare, Preparation, PrepareSettings};
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{SearchConfig, SearchKind};
use foresight_schema::{Environment, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::time::Instant;

/// The approaches compared (the paper's four plus the oracle).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Approach {
    /// The plan of the current task only.
    Myopic,
    /// Algorithm 1 with the learned estimator.
    Anticipatory,
    /// Preparation before each task, then myopic.
    PrepMyopic,
    /// Preparation before each task, then anticipatory.
    PrepAnticipatory,
    /// Algorithm 1 with the exact V_AP.
    OracleAnticipatory,
}

impl Approach {
    /// Every approach, in report order.
    pub const ALL: [Approach; 5] = [
        Approach::Myopic,
        Approach::Anticipatory,
        Approach::PrepMyopic,
        Approach::PrepAnticipatory,
        Approach::OracleAnticipatory,
    ];

    /// The name used on the command line and in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            Approach::Myopic => "myopic",
            Approach::Anticipatory => "anticipatory",
            Approach::PrepMyopic => "prep-myopic",
            Approach::PrepAnticipatory => "prep-anticipatory",
            Approach::OracleAnticipatory => "oracle-anticipatory",
        }
    }

    /// The approach named `s`.
    pub fn parse(s: &str) -> Option<Approach> {
        Approach::ALL.into_iter().find(|a| a.as_str() == s)
    }

    /// Whether it needs the learned estimator.
    pub fn needs_model(self) -> bool {
        matches!(
            self,
            Approach::Anticipatory | Approach::PrepMyopic | Approach::PrepAnticipatory
        )
    }
}

/// One task execution.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Execution {
    /// The approach.
    pub approach: Approach,
    /// Position of the task in its sequence (0-based).
    pub sequence_index: usize,
    /// The task's id.
    pub task_id: String,
    /// Cost of the plan that did the task.
    pub cost: u64,
    /// Cost of the preparation before it (0 without preparation).
    pub prep_cost: u64,
    /// Whether that preparation reached the whole annealed placement (`None` without
    /// preparation; `Some(false)` when planning it stopped after a prefix, see
    /// [`crate::prepare::plan_to_placements`]).
    #[serde(default)]
    pub prep_complete: Option<bool>,
    /// Whether that preparation was declined, its estimated gain under
    /// [`crate::prepare::PrepareSettings::min_gain`] (`None` without preparation).
    #[serde(default)]
    pub prep_declined: Option<bool>,
    /// Planning wall time, milliseconds (preparation included).
    pub planning_ms: f64,
    /// Augmented candidates generated (anticipatory approaches).
    pub candidates: usize,
    /// Candidates planned after the filter.
    pub planned: usize,
}

/// Settings of a sequence run.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SequenceSettings {
    /// Algorithm 1's knobs.
    pub anticipatory: AnticipatorySettings,
    /// Preparation's knobs.
    pub prepare: PrepareSettings,
}

/// `len` task indices drawn from the environment's distribution P(τ) with `seed`.
pub fn task_sequence(planning: &Planning, len: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..len)
        .map(|_| draw_task(&planning.probabilities, rng.random()))
        .collect()
}

/// The task a uniform draw `u` in [0, 1) picks from P(τ) (`probabilities`, in task order):
/// the first whose cumulative probability exceeds `u`, the last when rounding leaves a gap.
pub fn draw_task(probabilities: &[f64], u: f64) -> usize {
    let mut acc = 0.0;
    for (i, p) in probabilities.iter().enumerate() {
        acc += p;
        if u < acc {
            return i;
        }
    }
    probabilities.len() - 1
}

/// One environment's share of an evaluation, the unit of work a worker process runs: every
/// approach over the same initial state and task sequence (both drawn here from the seeds).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvironmentJob {
    /// Position of the environment in the evaluation.
    pub index: usize,
    /// The environment.
    pub env: Environment,
    /// Seed of the random initial state.
    pub state_seed: u64,
    /// Seed of the task sequence.
    pub tasks_seed: u64,
    /// Tasks per sequence.
    pub seq_len: usize,
    /// The approaches, in order.
    pub approaches: Vec<Approach>,
    /// Algorithm 1 and preparation knobs (their seeds included).
    pub settings: SequenceSettings,
    /// Planner time limit per task, seconds.
    pub timeout_s: f64,
    /// Lazy evaluation in every plan (see [`evaluation_search`]).
    #[serde(default)]
    pub lazy: bool,
    /// Plan the goals that are not the distribution's tasks (anticipatory candidates,
    /// preparations) with the balanced FF ([`Planning::balancing_goals`]).
    #[serde(default)]
    pub balanced_ff: bool,
    /// Predicates FF's relaxation leaves out in every plan
    /// ([`foresight_planner::search::SearchConfig::relaxation_ignores`];
    /// [`default_relaxation_ignores`]).
    #[serde(default)]
    pub relaxation_ignores: Vec<String>,
    /// The trained model's directory (the learned approaches need it).
    pub model: Option<std::path::PathBuf>,
}

/// The planner every approach uses: weighted A* (w = 2) + FF with preferred operators, the
/// labels' configuration, with a time limit per task and a 2 GiB state-memory cap; `lazy`
/// evaluates each state when it is taken from the queue instead of when it is generated.
pub fn evaluation_search(timeout_s: f64, lazy: bool) -> SearchConfig {
    SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        time_limit: Some(std::time::Duration::from_secs_f64(timeout_s)),
        memory_limit: Some(2 << 30),
        lazy,
        ..Default::default()
    }
}

/// The predicates FF's relaxation leaves out in a domain's evaluations: homes' container
/// load counters (`load`), which make each pick and place seven relaxed operators and only
/// matter at full containers: anticipatory planning 1.95x and preparation 1.4x faster with
/// the same task costs on houses 10-13 (docs/BENCHMARKS.md). Restaurants: none.
pub fn default_relaxation_ignores(domain: foresight_schema::Domain) -> Vec<String> {
    match domain {
        foresight_schema::Domain::Home => vec!["load".to_string()],
        foresight_schema::Domain::Restaurant => Vec::new(),
    }
}

/// Whether a domain's evaluations plan the goals beyond a task with the balanced FF
/// ([`Planning::balancing_goals`]): restaurants, where candidates ask for jars left full and
/// tables cleared (evaluations 1.16-1.20x faster, anticipatory rows cheaper, the myopic row
/// the same); not homes, whose candidates FF plans at the same costs and 1.2x faster
/// (docs/BENCHMARKS.md).
pub fn default_goal_balancing(domain: foresight_schema::Domain) -> bool {
    domain == foresight_schema::Domain::Restaurant
}

/// Runs an environment job with `model` (loaded from `job.model` by the caller, who may keep
/// it for the next job); `after_each` is called once per approach finished (progress). The
/// error names the approach that failed.
pub fn run_environment(
    job: &EnvironmentJob,
    model: Option<&foresight_gnn::Estimator>,
    mut after_each: impl FnMut(),
) -> Result<Vec<Execution>, String> {
    let initial = foresight_world::states::random_state(&job.env, job.state_seed)
        .map_err(|e| e.to_string())?;
    let mut planning = Planning::new(
        job.env.clone(),
        SearchConfig {
            relaxation_ignores: job.relaxation_ignores.clone(),
            ..evaluation_search(job.timeout_s, job.lazy)
        },
        false,
    )
    .map_err(|e| e.to_string())?
    .balancing_goals(job.balanced_ff);
    let tasks = task_sequence(&planning, job.seq_len, job.tasks_seed);
    let mut learned = model.cloned().map(crate::Learned::new);
    let mut memo = PreparationMemo::default();
    let mut all = Vec::new();
    for &a in &job.approaches {
        let est = learned.as_mut().map(|l| l as &mut dyn CostEstimator);
        all.extend(
            run_sequence_sharing(
                &mut planning,
                est,
                a,
                &initial,
                &tasks,
                &job.settings,
                &mut memo,
            )
            .map_err(|e| format!("{}: {e}", a.as_str()))?,
        );
        after_each();
    }
    Ok(all)
}

/// Runs `approach` over `tasks` from `initial`; `learned` is the trained estimator (needed
/// by the approaches that use it).
pub fn run_sequence(
    planning: &mut Planning,
    learned: Option<&mut dyn CostEstimator>,
    approach: Approach,
    initial: &State,
    tasks: &[usize],
    settings: &SequenceSettings,
) -> Result<Vec<Execution>, PlanError> {
    let mut memo = PreparationMemo::default();
    run_sequence_sharing(
        planning, learned, approach, initial, tasks, settings, &mut memo,
    )
}

/// Preparations already made in one environment, by sequence index and state. The two
/// preparation approaches prepare the same state at the same index for as long as their
/// sequences agree (anticipation often keeps the myopic plan: in the homes evaluation their
/// costs differ by 0.03%), and a preparation is determined by the two (its seed is the
/// index's, the estimator is deterministic), so the second approach looks it up.
#[derive(Debug, Default)]
pub struct PreparationMemo {
    done: HashMap<(usize, State), (Preparation, f64)>,
    reused: usize,
}

impl PreparationMemo {
    /// Preparations looked up instead of made so far.
    pub fn reused(&self) -> usize {
        self.reused
    }
}

/// [`run_sequence`] with preparations shared through `memo` (one per environment and
/// estimator). A reused preparation's time is counted in the execution's `planning_ms` as
/// when it was made, so that each approach's planning time stays its own.
pub fn run_sequence_sharing(
    planning: &mut Planning,
    learned: Option<&mut dyn CostEstimator>,
    approach: Approach,
    initial: &State,
    tasks: &[usize],
    settings: &SequenceSettings,
    memo: &mut PreparationMemo,
) -> Result<Vec<Execution>, PlanError> {
    let mut oracle = crate::estimate::Oracle;
    let mut learned = learned;
    let mut state = initial.clone();
    let mut out = Vec::with_capacity(tasks.len());
    for (k, &task) in tasks.iter().enumerate() {
        let start = Instant::now();
        let mut prep_cost = 0;
        let mut prep_complete = None;
        let mut prep_declined = None;
        let mut reused_ms = 0.0;
        if matches!(approach, Approach::PrepMyopic | Approach::PrepAnticipatory) {
            let est = learned
                .as_deref_mut()
                .ok_or_else(|| PlanError::Estimator("preparation needs a model".into()))?;
            let key = (k, state.clone());
            let prep = match memo.done.get(&key) {
                Some((prep, ms)) => {
                    memo.reused += 1;
                    reused_ms = *ms;
                    prep.clone()
                }
                None => {
                    let mut ps = settings.prepare.clone();
                    ps.seed ^= k as u64;
                    let prep = prepare(planning, est, &state, &ps)?;
                    let ms = start.elapsed().as_secs_f64() * 1e3;
                    memo.done.insert(key, (prep.clone(), ms));
                    prep
                }
            };
            prep_cost = prep.plan.cost;
            prep_complete = Some(prep.complete);
            prep_declined = Some(prep.declined);
            state = prep.plan.end;
        }
        let (plan, candidates, planned) = match approach {
            Approach::Myopic | Approach::PrepMyopic => (planning.plan_task(&state, task)?, 0, 0),
            Approach::Anticipatory | Approach::PrepAnticipatory | Approach::OracleAnticipatory => {
                let est: &mut dyn CostEstimator = if approach == Approach::OracleAnticipatory {
                    &mut oracle
                } else {
                    learned
                        .as_deref_mut()
                        .ok_or_else(|| PlanError::Estimator("anticipation needs a model".into()))?
                };
                let mut s = settings.anticipatory.clone();
                s.seed ^= (k as u64) << 32;
                let d = anticipatory::plan(planning, est, &state, task, &s)?;
                (d.plan, d.candidates, d.planned)
            }
        };
        out.push(Execution {
            approach,
            sequence_index: k,
            task_id: planning.env.tasks.tasks[task].task.id.clone(),
            cost: plan.cost,
            prep_cost,
            prep_complete,
            prep_declined,
            planning_ms: start.elapsed().as_secs_f64() * 1e3 + reused_ms,
            candidates,
            planned,
        });
        state = plan.end;
    }
    Ok(out)
}
