//! Running an approach over a sequence of tasks: the unit of the evaluation. Every approach
//! sees the same environment, initial state and task sequence; each execution's cost is the
//! plan's cost, and preparation's cost (idle time) is reported beside it.
use crate::anticipatory::{self, AnticipatorySettings};
use crate::estimate::CostEstimator;
use crate::planning::{PlanError, Planning};
use crate::prepare::{prepare, Preparation, PrepareSettings};
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{SearchConfig, SearchKind};
use foresight_schema::{Environment, State, TaskType};
use rand::seq::SliceRandom;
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
    /// Preparation (before each task, or once before the sequence: [`PrepSchedule`]), then
    /// myopic.
    PrepMyopic,
    /// Preparation as for `PrepMyopic`, then anticipatory.
    PrepAnticipatory,
    /// Algorithm 1 with the exact V_AP.
    OracleAnticipatory,
    /// Preparation annealed on the exact V_AP, then myopic: the most preparation can gain
    /// with a perfect estimator (fast in homes, whose tasks the oracle costs in closed
    /// form; in restaurants every proposal plans the whole distribution).
    OraclePrepMyopic,
    /// Preparation as for `OraclePrepMyopic`, then Algorithm 1 with the exact V_AP.
    OraclePrepAnticipatory,
}

impl Approach {
    /// Every approach, in report order.
    pub const ALL: [Approach; 7] = [
        Approach::Myopic,
        Approach::Anticipatory,
        Approach::PrepMyopic,
        Approach::PrepAnticipatory,
        Approach::OracleAnticipatory,
        Approach::OraclePrepMyopic,
        Approach::OraclePrepAnticipatory,
    ];

    /// The name used on the command line and in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            Approach::Myopic => "myopic",
            Approach::Anticipatory => "anticipatory",
            Approach::PrepMyopic => "prep-myopic",
            Approach::PrepAnticipatory => "prep-anticipatory",
            Approach::OracleAnticipatory => "oracle-anticipatory",
            Approach::OraclePrepMyopic => "oracle-prep-myopic",
            Approach::OraclePrepAnticipatory => "oracle-prep-anticipatory",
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

    /// Whether it prepares before tasks.
    pub fn prepares(self) -> bool {
        matches!(
            self,
            Approach::PrepMyopic
                | Approach::PrepAnticipatory
                | Approach::OraclePrepMyopic
                | Approach::OraclePrepAnticipatory
        )
    }

    /// Whether its estimator is the exact V_AP.
    pub fn uses_oracle(self) -> bool {
        matches!(
            self,
            Approach::OracleAnticipatory
                | Approach::OraclePrepMyopic
                | Approach::OraclePrepAnticipatory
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

/// When the preparation approaches prepare.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum PrepSchedule {
    /// Before every task of the sequence (reference.md: "with time before any task", idle
    /// time between tasks).
    #[default]
    EveryTask,
    /// Once, before the first task, then the whole sequence is planned without preparing
    /// again: the authors' restaurant evaluation, which anneals one prepared state per
    /// environment (5,000 steps) and starts every sequence of the preparation approaches
    /// from it (`generate_prepared_state.py`, `evaluate_anticipation.py`).
    BeforeSequence,
}

impl PrepSchedule {
    /// The name used on the command line and in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            PrepSchedule::EveryTask => "every-task",
            PrepSchedule::BeforeSequence => "before-sequence",
        }
    }

    /// Whether a preparation comes before the task at `index` of the sequence.
    pub fn prepares_before(self, index: usize) -> bool {
        match self {
            PrepSchedule::EveryTask => true,
            PrepSchedule::BeforeSequence => index == 0,
        }
    }
}

/// Settings of a sequence run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
// An unknown field is an error, so that a stale worker binary refuses a job it cannot carry
// out instead of dropping a setting.
#[serde(deny_unknown_fields)]
pub struct SequenceSettings {
    /// Algorithm 1's knobs.
    pub anticipatory: AnticipatorySettings,
    /// Preparation's knobs.
    pub prepare: PrepareSettings,
    /// When the preparation approaches prepare.
    #[serde(default)]
    pub prep_schedule: PrepSchedule,
    /// How the task sequence is drawn.
    #[serde(default)]
    pub sequence_mix: SequenceMix,
    /// Probability that a restaurant jar is full of water in the initial state
    /// ([`foresight_world::states::random_state_with`]; the same placements and dirt at any
    /// value below 1).
    #[serde(default = "default_initial_jar_full_probability")]
    pub initial_jar_full_probability: f64,
}

fn default_initial_jar_full_probability() -> f64 {
    foresight_world::states::JAR_FULL_PROBABILITY
}

impl Default for SequenceSettings {
    fn default() -> Self {
        SequenceSettings {
            anticipatory: AnticipatorySettings::default(),
            prepare: PrepareSettings::default(),
            prep_schedule: PrepSchedule::default(),
            sequence_mix: SequenceMix::default(),
            initial_jar_full_probability: default_initial_jar_full_probability(),
        }
    }
}

/// `len` task indices drawn from the environment's distribution P(τ) with `seed`.
pub fn task_sequence(planning: &Planning, len: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..len)
        .map(|_| draw_task(&planning.probabilities, rng.random()))
        .collect()
}

/// How an evaluation's task sequences are drawn.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum SequenceMix {
    /// Each task drawn independently from P(τ) (the label weights).
    #[default]
    Distribution,
    /// The authors' restaurant evaluation (`evaluate_anticipation.py`): every block of 40
    /// tasks holds 20 service tasks (serve water or coffee, drawn with replacement), 3
    /// solid service tasks (fruit bowl, sandwich), 5 cleaning, 3 clearing and 9 organizing
    /// tasks (put an item back), each of those drawn without replacement, in shuffled order.
    Authors,
}

impl SequenceMix {
    /// The name used on the command line and in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            SequenceMix::Distribution => "distribution",
            SequenceMix::Authors => "authors",
        }
    }
}

/// The authors' block of 40 tasks: (task types, how many, drawn with replacement).
const AUTHORS_BLOCK: [(&[TaskType], usize, bool); 5] = [
    (&[TaskType::ServeWater, TaskType::ServeCoffee], 20, true),
    (
        &[TaskType::ServeFruitBowl, TaskType::ServeSandwich],
        3,
        false,
    ),
    (&[TaskType::Clean], 5, false),
    (&[TaskType::ClearSurface], 3, false),
    (&[TaskType::PutBack], 9, false),
];

/// `len` task indices drawn with `seed` as `mix` says. For [`SequenceMix::Authors`] the
/// sequence is as many shuffled blocks as it takes, cut at `len`; a group with fewer tasks
/// than its count gives all of them and repeats the rest, and an empty group's places are
/// drawn from P(τ). Errors when the environment has no service task (homes).
pub fn task_sequence_mixed(
    planning: &Planning,
    len: usize,
    seed: u64,
    mix: SequenceMix,
) -> Result<Vec<usize>, PlanError> {
    if mix == SequenceMix::Distribution {
        return Ok(task_sequence(planning, len, seed));
    }
    let tasks = &planning.env.tasks.tasks;
    let groups: Vec<Vec<usize>> = AUTHORS_BLOCK
        .iter()
        .map(|(types, _, _)| {
            (0..tasks.len())
                .filter(|&i| types.contains(&tasks[i].task.task_type))
                .collect()
        })
        .collect();
    if groups[0].is_empty() {
        return Err(PlanError::Setup(format!(
            "the authors' sequence mix needs serve-water or serve-coffee tasks; {} has none",
            planning.env.id
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(len);
    while out.len() < len {
        let mut block = Vec::with_capacity(40);
        for ((_, count, with_replacement), group) in AUTHORS_BLOCK.iter().zip(&groups) {
            if group.is_empty() {
                block.extend((0..*count).map(|_| draw_task(&planning.probabilities, rng.random())));
            } else if *with_replacement {
                block.extend((0..*count).map(|_| group[rng.random_range(0..group.len())]));
            } else {
                let mut pool = group.clone();
                pool.shuffle(&mut rng);
                block.extend(pool.iter().cycle().take(*count));
            }
        }
        block.shuffle(&mut rng);
        out.extend(block);
    }
    out.truncate(len);
    Ok(out)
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
// An unknown field is an error, so that a stale worker binary refuses a job it cannot carry
// out instead of dropping a setting.
#[serde(deny_unknown_fields)]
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
    /// Plan the goals that only place objects in closed form in homes
    /// ([`Planning::closed_form_placements`]; [`default_closed_form`]).
    #[serde(default)]
    pub closed_form: bool,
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

/// Whether a domain's evaluations plan the goals that only place objects in closed form
/// ([`Planning::closed_form_placements`]): homes, where every task and anticipatory
/// candidate is such a goal (docs/BENCHMARKS.md); restaurants have none.
pub fn default_closed_form(domain: foresight_schema::Domain) -> bool {
    domain == foresight_schema::Domain::Home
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
    let initial = foresight_world::states::random_state_with(
        &job.env,
        job.state_seed,
        job.settings.initial_jar_full_probability,
    )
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
    .balancing_goals(job.balanced_ff)
    .closed_form_placements(job.closed_form);
    let tasks = task_sequence_mixed(
        &planning,
        job.seq_len,
        job.tasks_seed,
        job.settings.sequence_mix,
    )
    .map_err(|e| e.to_string())?;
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
    /// (estimator is the oracle, sequence index, state) → the preparation and its time.
    done: HashMap<(bool, usize, State), (Preparation, f64)>,
    reused: usize,
}

impl PreparationMemo {
    /// Preparations looked up instead of made so far.
    pub fn reused(&self) -> usize {
        self.reused
    }
}

/// The estimator `approach` uses: the oracle, or the learned one (an error naming `purpose`
/// when there is none).
fn estimator<'a, 'b: 'a>(
    approach: Approach,
    oracle: &'a mut crate::estimate::Oracle,
    learned: &'a mut Option<&'b mut (dyn CostEstimator + 'b)>,
    purpose: &str,
) -> Result<&'a mut (dyn CostEstimator + 'b), PlanError> {
    if approach.uses_oracle() {
        return Ok(oracle);
    }
    learned
        .as_deref_mut()
        .ok_or_else(|| PlanError::Estimator(format!("{purpose} needs a model")))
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
    let mut oracle = crate::estimate::Oracle::default();
    let mut learned = learned;
    let mut state = initial.clone();
    let mut out = Vec::with_capacity(tasks.len());
    for (k, &task) in tasks.iter().enumerate() {
        let start = Instant::now();
        let mut prep_cost = 0;
        let mut prep_complete = None;
        let mut prep_declined = None;
        let mut reused_ms = 0.0;
        if approach.prepares() && settings.prep_schedule.prepares_before(k) {
            let est = estimator(approach, &mut oracle, &mut learned, "preparation")?;
            let key = (approach.uses_oracle(), k, state.clone());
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
            Approach::Myopic | Approach::PrepMyopic | Approach::OraclePrepMyopic => {
                (planning.plan_task(&state, task)?, 0, 0)
            }
            Approach::Anticipatory
            | Approach::PrepAnticipatory
            | Approach::OracleAnticipatory
            | Approach::OraclePrepAnticipatory => {
                let est = estimator(approach, &mut oracle, &mut learned, "anticipation")?;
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
        if settings.anticipatory.consume_served {
            foresight_world::tasks::consume_served(
                &planning.env,
                &planning.env.tasks.tasks[task].task,
                &mut state,
            );
        }
    }
    Ok(out)
}
