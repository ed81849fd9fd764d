//! Running an approach over a sequence of tasks: the unit of the evaluation. Every approach
//! sees the same environment, initial state and task sequence; each execution's cost is the
//! plan's cost, and preparation's cost (idle time) is reported beside it.
use crate::anticipatory::{self, AnticipatorySettings};
use crate::estimate::CostEstimator;
use crate::planning::{PlanError, Planning};
use crate::prepare::{prepare, PrepareSettings};
use foresight_schema::State;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The approaches compared (the paper's four plus the oracle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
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
#[derive(Debug, Clone, PartialEq)]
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
    /// Planning wall time, milliseconds (preparation included).
    pub planning_ms: f64,
    /// Augmented candidates generated (anticipatory approaches).
    pub candidates: usize,
    /// Candidates planned after the filter.
    pub planned: usize,
}

/// Settings of a sequence run.
#[derive(Debug, Clone, Default, PartialEq)]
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
        .map(|_| {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            for (i, p) in planning.probabilities.iter().enumerate() {
                acc += p;
                if u < acc {
                    return i;
                }
            }
            planning.probabilities.len() - 1
        })
        .collect()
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
    let mut oracle = crate::estimate::Oracle;
    let mut learned = learned;
    let mut state = initial.clone();
    let mut out = Vec::with_capacity(tasks.len());
    for (k, &task) in tasks.iter().enumerate() {
        let start = Instant::now();
        let mut prep_cost = 0;
        if matches!(approach, Approach::PrepMyopic | Approach::PrepAnticipatory) {
            let est = learned
                .as_deref_mut()
                .ok_or_else(|| PlanError::Estimator("preparation needs a model".into()))?;
            let mut ps = settings.prepare.clone();
            ps.seed ^= k as u64;
            let prep = prepare(planning, est, &state, &ps)?;
            prep_cost = prep.plan.cost;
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
            planning_ms: start.elapsed().as_secs_f64() * 1e3,
            candidates,
            planned,
        });
        state = plan.end;
    }
    Ok(out)
}
