//! One environment ready to plan in: grounded once, every task goal compiled once; plans
//! come back with their end state as a world [`State`].
use crate::placements::{ground, Placements};
use foresight_planner::ground::GoalSpec;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{
    optimal_portfolio, satisficing_falling_back_after, Outcome, SearchConfig,
    FF_FALLBACK_EXPANSIONS,
};
use foresight_planner::world::EnvPlanner;
use foresight_schema::{Atom, Domain, Environment, Goal, Location, State};
use std::borrow::Cow;
use std::collections::HashMap;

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

impl Plan {
    /// The plan that does nothing from `state`.
    pub fn empty_at(state: &State) -> Plan {
        Plan {
            ops: Vec::new(),
            cost: 0,
            end: state.clone(),
            route: vec![state.robot],
            expanded: 0,
        }
    }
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
    /// Plan goals other than the distribution's tasks with the balanced FF
    /// ([`Planning::balancing_goals`]).
    balanced_goals: bool,
    robot_atoms: Vec<(Location, Option<u32>)>,
    /// Each container's object in the grounded task.
    container_objects: Vec<Option<u32>>,
    /// Task costs [`Planning::exact_value`] planned already.
    exact: ExactCosts,
    /// A home's placements, when goals that only place objects are planned in closed form
    /// ([`Planning::closed_form_placements`]).
    closed_form: Option<Placements>,
}

/// The oracle's task costs by what decides them. A search for a task sees only the atoms
/// its operators (those irrelevant-object pruning keeps from that state) and its goal
/// mention; every other atom stays as it was and no estimate, successor or goal test reads
/// it. So two states that agree on those atoms and keep the same operators get the same
/// search and the same cost. The oracle's candidate states differ from one another in an
/// object or two that most of the distribution's tasks never touch.
#[derive(Default)]
struct ExactCosts {
    /// Per task, each kept-operator set met: its number and the mask (state words) of the
    /// atoms its operators and the goal mention.
    kept_sets: Vec<HashMap<Vec<u32>, KeptSet>>,
    /// What decided each cost planned → the plan's cost.
    costs: HashMap<SearchView, u64>,
}

/// A kept-operator set's number and the mask (state words) of the atoms its operators and
/// the task's goal mention.
type KeptSet = (u32, Vec<u64>);

/// (task, kept set's number, the state under its mask, containers spared from the
/// relaxation): everything a task's search depends on.
type SearchView = (u32, u32, Vec<u64>, Vec<u32>);

/// What a search plans for: a task of the distribution (with the configured planner, as
/// its labels were), or a goal beyond one (anticipatory candidates, preparations: the
/// balanced FF where [`Planning::balancing_goals`] says so), within an optional budget of
/// expansions.
#[derive(Debug, Clone, Copy)]
enum Purpose {
    Task,
    Beyond { expansions: Option<u64> },
}

/// Costs kept before the cache starts over (about 30 MB in a restaurant).
const EXACT_COSTS_KEPT: usize = 100_000;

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
        let container_objects = env
            .containers
            .iter()
            .map(|c| planner.object_of(&c.id))
            .collect();
        Ok(Planning {
            env,
            planner,
            task_goals,
            probabilities,
            config,
            portfolio,
            balanced_goals: false,
            robot_atoms,
            container_objects,
            exact: ExactCosts::default(),
            closed_form: None,
        })
    }

    /// This environment planning the goals that are not the distribution's tasks
    /// (anticipatory candidates, preparations: [`Planning::plan_goal`],
    /// [`Planning::plan_goal_within`]) with the balanced FF
    /// ([`HeuristicKind::FfBalanced`]) where its configuration plans with FF. Those goals
    /// add placements, a jar left full, a cleared surface to a task, where FF's relaxation
    /// reuses what an operator used up and weighted A* wanders its plateaus; the
    /// distribution's tasks stay with the configuration's heuristic, as their labels were.
    pub fn balancing_goals(mut self, on: bool) -> Self {
        self.balanced_goals = on;
        self
    }

    /// This environment planning the goals that only place objects (a home's tasks,
    /// anticipatory candidates, preparation's steps) in closed form where
    /// [`Placements::plan_all`] has a plan (hand free), searching the others: a task's plan
    /// is then optimal, a candidate's carries each object once in the cheapest order, a
    /// preparation's in nearest-first order, and none costs a search. No effect outside
    /// homes.
    pub fn closed_form_placements(mut self, on: bool) -> Self {
        self.closed_form =
            (on && self.env.domain == Domain::Home).then(|| Placements::new(&self.env));
        self
    }

    /// `goal` planned from `state` in closed form, when that is on and the goal only places
    /// objects (and frees the hand).
    fn closed_form_plan(&mut self, state: &State, goal: &Goal) -> Option<Plan> {
        let placements = self.closed_form.as_ref()?;
        let mut pairs = Vec::new();
        placement_pairs(&self.env, goal, &mut pairs)?;
        let at = placements.objects_at(state);
        let (cost, steps) = placements.plan_all(state, &at, &pairs)?;
        let init = self.planner.search_state(&self.env, state);
        let (cost, ops) = ground(&self.env, &mut self.planner, &init, &steps, cost)?;
        Some(self.finished(state, init, ops, cost, 0))
    }

    /// The plan of operators `ops` (cost `cost`, found expanding `expanded` states) from
    /// `state`, grounded as `init`: its route and end state.
    fn finished(
        &mut self,
        state: &State,
        init: Vec<u64>,
        ops: Vec<u32>,
        cost: u64,
        expanded: u64,
    ) -> Plan {
        let mut bits = init;
        let mut route = vec![state.robot];
        for &o in &ops {
            bits = self.planner.apply(&bits, &[o]);
            if self.planner.task.operators[o as usize].action.as_ref() == "move" {
                route.push(self.robot_location(&bits));
            }
        }
        Plan {
            end: self.planner.decode(&self.env, &bits),
            ops,
            cost,
            route,
            expanded,
        }
    }

    /// Number of tasks in the distribution.
    pub fn tasks(&self) -> usize {
        self.task_goals.len()
    }

    /// Plans task `index` of the distribution from `state`.
    pub fn plan_task(&mut self, state: &State, index: usize) -> Result<Plan, PlanError> {
        if self.closed_form.is_some() {
            let goal = self.env.tasks.tasks[index].task.goal.clone();
            if let Some(plan) = self.closed_form_plan(state, &goal) {
                return Ok(plan);
            }
        }
        let spec = self.task_goals[index].clone();
        let name = self.env.tasks.tasks[index].task.id.clone();
        self.plan_spec_for(state, &spec, &name, Purpose::Task)
    }

    /// Plans an arbitrary goal from `state` (`name` for messages).
    pub fn plan_goal(&mut self, state: &State, goal: &Goal, name: &str) -> Result<Plan, PlanError> {
        if let Some(plan) = self.closed_form_plan(state, goal) {
            return Ok(plan);
        }
        let spec = self
            .planner
            .goal(&self.env, goal)
            .map_err(|e| PlanError::Setup(format!("{name}: {e}")))?;
        self.plan_spec_for(state, &spec, name, Purpose::Beyond { expansions: None })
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
        if let Some(plan) = self.closed_form_plan(state, goal) {
            return Ok(plan);
        }
        let spec = self
            .planner
            .goal(&self.env, goal)
            .map_err(|e| PlanError::Setup(format!("{name}: {e}")))?;
        let purpose = Purpose::Beyond {
            expansions: Some(expansions),
        };
        self.plan_spec_for(state, &spec, name, purpose)
    }

    /// Plans a compiled goal from `state` for `purpose`.
    fn plan_spec_for(
        &mut self,
        state: &State,
        goal: &GoalSpec,
        name: &str,
        purpose: Purpose,
    ) -> Result<Plan, PlanError> {
        let init = self.planner.search_state(&self.env, state);
        let spares = self.full_containers_of(state, goal);
        self.search_from(state, init, spares, goal, name, purpose)
    }

    /// [`Planning::plan_spec_for`] from `state` already grounded (`init`), with the
    /// containers `spares` kept in FF's relaxation, for `purpose`.
    fn search_from(
        &mut self,
        state: &State,
        init: Vec<u64>,
        spares: Vec<u32>,
        goal: &GoalSpec,
        name: &str,
        purpose: Purpose,
    ) -> Result<Plan, PlanError> {
        let task = &self.planner.task;
        let (expansions, balanced) = match purpose {
            Purpose::Task => (None, false),
            Purpose::Beyond { expansions } => (expansions, self.balanced_goals),
        };
        // A budget tightens the expansion limit and gives FF half of it (else FF's usual share).
        let (mut config, ff_expansions) = match expansions {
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
        if !spares.is_empty() {
            config.to_mut().relaxation_spares = spares;
        }
        if balanced && config.heuristic == HeuristicKind::Ff {
            config.to_mut().heuristic = HeuristicKind::FfBalanced;
        }
        let (outcome, stats) = if self.portfolio {
            optimal_portfolio(task, &init, goal, &config)
        } else {
            satisficing_falling_back_after(task, &init, goal, &config, ff_expansions)
        };
        match outcome {
            Outcome::Solved { plan, cost } => {
                Ok(self.finished(state, init, plan, cost, stats.expanded))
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

    /// The task objects of the containers `goal` names that are full in `state`, ascending,
    /// when FF's relaxation leaves predicates out (homes' load counters): without their
    /// counters FF cannot see that such a container must be emptied before anything goes in.
    fn full_containers_of(&self, state: &State, goal: &GoalSpec) -> Vec<u32> {
        if self.config.relaxation_ignores.is_empty() {
            return Vec::new();
        }
        // Every search asks: count the loads in one pass over the objects, and read the
        // goal's objects only when some container is full.
        let mut load = vec![0usize; self.env.containers.len()];
        for o in &state.objects {
            if let foresight_schema::ObjectLocation::In(c) = o.location {
                load[c] += 1;
            }
        }
        let mut full: Vec<u32> = self
            .env
            .containers
            .iter()
            .zip(&load)
            .zip(&self.container_objects)
            .filter(|((container, &n), _)| container.capacity.is_some_and(|cap| n >= cap as usize))
            .filter_map(|(_, &object)| object)
            .collect();
        if full.is_empty() {
            return full;
        }
        let named = goal.objects(&self.planner.task);
        full.retain(|o| named.binary_search(o).is_ok());
        full.sort_unstable();
        full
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

    /// The exact V_AP(s) = Σ P(τ) V_τ(s): every task of the distribution planned from `state`
    /// (a task's cost is looked up when an earlier state gave its search the same view,
    /// [`ExactCosts`]).
    pub fn exact_value(&mut self, state: &State) -> Result<f64, PlanError> {
        let mut total = 0.0;
        for i in 0..self.tasks() {
            total += self.probabilities[i] * self.task_cost(state, i)? as f64;
        }
        Ok(total)
    }

    /// The cost of task `index` planned from `state`, looked up when known.
    pub fn task_cost(&mut self, state: &State, index: usize) -> Result<u64, PlanError> {
        let init = self.planner.search_state(&self.env, state);
        let spares = self.full_containers_of(state, &self.task_goals[index]);
        let task = &self.planner.task;
        let goal = &self.task_goals[index];
        let kept = if self.config.prune_objects {
            foresight_planner::prune::relevant_operators(task, &init, goal).kept
        } else {
            (0..task.operators.len() as u32).collect()
        };
        if self.exact.kept_sets.len() < self.task_goals.len() {
            self.exact
                .kept_sets
                .resize_with(self.task_goals.len(), HashMap::new);
        }
        let sets = &mut self.exact.kept_sets[index];
        let next = sets.len() as u32;
        let (id, mask) = sets.entry(kept).or_insert_with_key(|kept| {
            let mut mask = vec![0u64; init.len()];
            let mut mark = |a: u32| mask[a as usize / 64] |= 1 << (a % 64);
            for &o in kept {
                let op = &task.operators[o as usize];
                op.pre_pos()
                    .iter()
                    .chain(op.pre_neg())
                    .chain(op.add())
                    .chain(op.del())
                    .for_each(|&a| mark(a));
            }
            for (pos, neg) in &goal.clauses {
                pos.iter().chain(neg).for_each(|&a| mark(a));
            }
            (next, mask)
        });
        let seen: Vec<u64> = init.iter().zip(mask.iter()).map(|(w, m)| w & m).collect();
        let key = (index as u32, *id, seen, spares);
        if let Some(&cost) = self.exact.costs.get(&key) {
            return Ok(cost);
        }
        let goal = self.task_goals[index].clone();
        let name = self.env.tasks.tasks[index].task.id.clone();
        let cost = self
            .search_from(state, init, key.3.clone(), &goal, &name, Purpose::Task)?
            .cost;
        if self.exact.costs.len() >= EXACT_COSTS_KEPT {
            self.exact.costs.clear();
        }
        self.exact.costs.insert(key, cost);
        Ok(cost)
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

/// Appends the (object, container) pairs of `goal` to `out` when it only places objects
/// (its atoms are `at` and `hand-free`, in conjunctions); `None` otherwise.
fn placement_pairs(env: &Environment, goal: &Goal, out: &mut Vec<(usize, usize)>) -> Option<()> {
    match goal {
        Goal::And(parts) => parts.iter().try_for_each(|g| placement_pairs(env, g, out)),
        Goal::Atom(Atom::HandFree) => Some(()),
        Goal::Atom(Atom::At { object, container }) => {
            out.push((env.object_index(object)?, env.container_index(container)?));
            Some(())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_schema::{Atom, ObjectLocation};

    /// The oracle's looked-up task costs are the costs of planning each task afresh, over
    /// states that differ from one another in an object or two, and some are looked up.
    #[test]
    fn exact_values_looked_up_equal_planning_every_task() {
        let env = foresight_world::restaurant::generate(
            2,
            Default::default(),
            foresight_world::restaurant::LayoutSource::Procedural,
        )
        .unwrap();
        let config = crate::evaluate::evaluation_search(10.0, false);
        let mut planning = Planning::new(env.clone(), config, false).unwrap();
        let start = foresight_world::states::random_state(&env, 3).unwrap();
        let mut states = vec![start.clone()];
        for (o, object) in env.objects.iter().enumerate().take(6) {
            for &c in object.allowed_containers.iter().take(2) {
                let mut s = start.clone();
                s.objects[o].location = ObjectLocation::In(c);
                if s.holding == Some(o) {
                    s.holding = None;
                }
                states.push(s);
            }
        }
        for s in &states {
            let looked_up = planning.exact_value(s).unwrap();
            let fresh: f64 = (0..planning.tasks())
                .map(|i| planning.probabilities[i] * planning.plan_task(s, i).unwrap().cost as f64)
                .sum();
            assert_eq!(looked_up, fresh);
        }
        let planned = planning.exact.costs.len();
        let asked = states.len() * planning.tasks();
        assert!(planned < asked, "{planned} of {asked} costs planned");
    }

    /// A full container the goal names is spared when FF leaves the load counters out; an
    /// empty one, a goal without it, or the full relaxation spare nothing.
    #[test]
    fn full_goal_containers_are_spared() {
        let env = foresight_world::home::generate(
            3,
            foresight_world::home::HomeSettings { rooms: Some(4) },
        )
        .unwrap();
        let mut state = foresight_world::states::random_state(&env, 1).unwrap();
        // A container that more objects may go to than it holds.
        let (c, cap) = (0..env.containers.len())
            .filter_map(|c| env.containers[c].capacity.map(|cap| (c, cap as usize)))
            .find(|&(c, cap)| {
                env.objects
                    .iter()
                    .filter(|o| o.allowed_containers.contains(&c))
                    .count()
                    > cap
            })
            .expect("a container more objects may go to than it holds");
        let allowed: Vec<usize> = (0..env.objects.len())
            .filter(|&o| env.objects[o].allowed_containers.contains(&c))
            .collect();
        // Exactly `cap` objects in c: the first `cap` it allows; the rest somewhere else.
        for (k, &o) in allowed.iter().enumerate() {
            let elsewhere = env.objects[o].allowed_containers.iter().find(|&&d| d != c);
            state.objects[o].location = match (k < cap, elsewhere) {
                (true, _) => ObjectLocation::In(c),
                (false, Some(&d)) => ObjectLocation::In(d),
                (false, None) => continue,
            };
        }
        assert_eq!(state.load_of(c), cap);
        let outsider = allowed[cap];
        let config = |ignores: Vec<String>| SearchConfig {
            relaxation_ignores: ignores,
            ..SearchConfig::default()
        };
        let mut planning = Planning::new(env.clone(), config(vec!["load".into()]), false).unwrap();
        let to = |o: usize, d: usize| {
            Goal::Atom(Atom::At {
                object: env.objects[o].id.clone(),
                container: env.containers[d].id.clone(),
            })
        };
        let into_c = planning.planner.goal(&env, &to(outsider, c)).unwrap();
        let spared = planning.full_containers_of(&state, &into_c);
        assert_eq!(spared, vec![planning.container_objects[c].unwrap()]);
        // Not full any more: nothing spared.
        let mut roomy = state.clone();
        roomy.objects[allowed[0]].location = ObjectLocation::Held;
        roomy.holding = Some(allowed[0]);
        assert!(planning.full_containers_of(&roomy, &into_c).is_empty());
        // A goal elsewhere, or the full relaxation: nothing spared.
        let d = *env.objects[outsider]
            .allowed_containers
            .iter()
            .find(|&&d| d != c)
            .unwrap();
        let elsewhere = planning.planner.goal(&env, &to(outsider, d)).unwrap();
        assert!(
            planning.full_containers_of(&state, &elsewhere).is_empty() || {
                // (unless that container is full too)
                state.load_of(d) >= env.containers[d].capacity.unwrap_or(u32::MAX) as usize
            }
        );
        let full = Planning::new(env.clone(), config(Vec::new()), false).unwrap();
        assert!(full.full_containers_of(&state, &into_c).is_empty());
    }
}
