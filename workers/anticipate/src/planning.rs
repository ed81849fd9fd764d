//! One environment ready to plan in: grounded once, every task goal compiled once; plans
//! come back with their end state as a world [`State`].
use foresight_planner::ground::GoalSpec;
use foresight_planner::search::{
    optimal_portfolio, satisficing_falling_back_after, Outcome, SearchConfig,
    FF_FALLBACK_EXPANSIONS,
};
use foresight_planner::world::EnvPlanner;
use foresight_schema::{Environment, Goal, Location, State};
use std::borrow::Cow;

/// Why a plan could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The environment cannot be grounded, or a goal compiled.
    #[error("{0}")]
    Setup(String),
    /// The goal cannot be reached from the state.
    #[error("{goal}: unsolvable")]
    Unsolvable {
        /// What was planned.
        goal: String,
    },
    /// A limit (time, expansions, memory) was reached.
    #[error("{goal}: {reason}")]
    Limit {
        /// What was planned.
        goal: String,
        /// Which limit.
        reason: String,
    },
    /// The estimator failed.
    #[error("estimator: {0}")]
    Estimator(String),
}

/// A plan with its cost and the state it leaves.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Grounded operator indices, in order.
    pub ops: Vec<u32>,
    /// Sum of the operators' costs.
    pub cost: u64,
    /// The state after the plan.
    pub end: State,
    /// The robot's locations in order: where it starts, then after every move.
    pub route: Vec<Location>,
    /// Search effort: states expanded.
    pub expanded: u64,
}

/// An environment with its grounded task and compiled task goals.
pub struct Planning {
    /// The environment.
    pub env: Environment,
    planner: EnvPlanner,
    task_goals: Vec<GoalSpec>,
    /// P(τ) of each task of the distribution, in order.
    pub probabilities: Vec<f64>,
    config: SearchConfig,
    portfolio: bool,
    robot_atoms: Vec<(Location, Option<u32>)>,
}

impl Planning {
    /// Grounds `env`; plans with `config` (`portfolio`: the optimal hmax-then-LM-cut portfolio).
    /// Give `config` a time or memory limit: conjunctive goals (augmented tasks, prepared
    /// states) can be far harder than the distribution's tasks.
    pub fn new(env: Environment, config: SearchConfig, portfolio: bool) -> Result<Self, PlanError> {
        let mut planner = EnvPlanner::new(&env).map_err(|e| PlanError::Setup(e.to_string()))?;
        let task_goals = env
            .tasks
            .tasks
            .iter()
            .map(|t| planner.goal(&env, &t.task.goal))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| PlanError::Setup(e.to_string()))?;
        let probabilities = (0..env.tasks.tasks.len())
            .map(|i| env.tasks.probability(i))
            .collect();
        let robot_atoms = std::iter::once(Location::Start)
            .chain((0..env.containers.len()).map(Location::Container))
            .map(|l| {
                let id = env.location_id(l).to_string();
                (l, planner.fact_atom_of("robot-at", &[&id]))
            })
            .collect();
        Ok(Planning {
            env,
            planner,
            task_goals,
            probabilities,
            config,
            portfolio,
            robot_atoms,
        })
    }

    /// Number of tasks in the distribution.
    pub fn tasks(&self) -> usize {
        self.task_goals.len()
    }

    /// Plans task `index` of the distribution from `state`.
    pub fn plan_task(&mut self, state: &State, index: usize) -> Result<Plan, PlanError> {
        let spec = self.task_goals[index].clone();
        let name = self.env.tasks.tasks[index].task.id.clone();
        self.plan_spec(state, &spec, &name)
    }

    /// Plans an arbitrary goal from `state` (`name` for messages).
    pub fn plan_goal(&mut self, state: &State, goal: &Goal, name: &str) -> Result<Plan, PlanError> {
        let spec = self
            .planner
            .goal(&self.env, goal)
            .map_err(|e| PlanError::Setup(format!("{name}: {e}")))?;
        self.plan_spec(state, &spec, name)
    }

    /// Plans a goal within `expansions` expanded states (besides the configuration's limits),
    /// for optional goals whose failure only means they are not taken (anticipatory
    /// candidates, a whole preparation at once). Weighted A* + FF gets half of them before
    /// h_add takes over ([`satisficing_falling_back_after`]). A budget of expansions, not
    /// time: which candidates survive must not depend on the machine or its load.
    pub fn plan_goal_within(
        &mut self,
        state: &State,
        goal: &Goal,
        name: &str,
        expansions: u64,
    ) -> Result<Plan, PlanError> {
        let spec = self
            .planner
            .goal(&self.env, goal)
            .map_err(|e| PlanError::Setup(format!("{name}: {e}")))?;
        self.plan_spec_within(state, &spec, name, Some(expansions))
    }

    fn plan_spec(&mut self, state: &State, goal: &GoalSpec, name: &str) -> Result<Plan, PlanError> {
        self.plan_spec_within(state, goal, name, None)
    }

    fn plan_spec_within(
        &mut self,
        state: &State,
        goal: &GoalSpec,
        name: &str,
        expansions: Option<u64>,
    ) -> Result<Plan, PlanError> {
        let init = self.planner.search_state(&self.env, state);
        let task = &self.planner.task;
        // A budget tightens the expansion limit and gives FF half of it (else FF's usual share).
        let (config, ff_expansions) = match expansions {
            None => (Cow::Borrowed(&self.config), FF_FALLBACK_EXPANSIONS),
            Some(budget) => {
                let limit = self
                    .config
                    .expansion_limit
                    .map_or(budget, |l| l.min(budget));
                let config = SearchConfig {
                    expansion_limit: Some(limit),
                    ..self.config.clone()
                };
                (Cow::Owned(config), budget / 2)
            }
        };
        let (outcome, stats) = if self.portfolio {
            optimal_portfolio(task, &init, goal, &config)
        } else {
            satisficing_falling_back_after(task, &init, goal, &config, ff_expansions)
        };
        match outcome {
            Outcome::Solved { plan, cost } => {
                let mut bits = init.clone();
                let mut route = vec![state.robot];
                for &o in &plan {
                    bits = self.planner.apply(&bits, &[o]);
                    if self.planner.task.operators[o as usize].action == "move" {
                        route.push(self.robot_location(&bits));
                    }
                }
                Ok(Plan {
                    end: self.planner.decode(&self.env, &bits),
                    ops: plan,
                    cost,
                    route,
                    expanded: stats.expanded,
                })
            }
            Outcome::Unsolvable => Err(PlanError::Unsolvable {
                goal: name.to_string(),
            }),
            other => Err(PlanError::Limit {
                goal: name.to_string(),
                reason: format!("{other:?}"),
            }),
        }
    }

    fn robot_location(&self, bits: &[u64]) -> Location {
        self.robot_atoms
            .iter()
            .find(|(_, a)| {
                a.is_some_and(|a| {
                    (a as usize) < bits.len() * 64 && foresight_planner::ground::test(bits, a)
                })
            })
            .map_or(Location::Start, |(l, _)| *l)
    }

    /// The exact V_AP(s) = Σ P(τ) V_τ(s): every task of the distribution planned from `state`.
    pub fn exact_value(&mut self, state: &State) -> Result<f64, PlanError> {
        let mut total = 0.0;
        for i in 0..self.tasks() {
            total += self.probabilities[i] * self.plan_task(state, i)?.cost as f64;
        }
        Ok(total)
    }

    /// The text of a plan's steps, `(action arg ...)`.
    pub fn steps(&self, plan: &Plan) -> Vec<String> {
        plan.ops
            .iter()
            .map(|&o| {
                self.planner
                    .task
                    .operator_text(&self.planner.task.operators[o as usize])
            })
            .collect()
    }
}
