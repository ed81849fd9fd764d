//! Planning in foresight environments without any PDDL text: ground the environment's domain
//! once (objects and static facts come from the environment), then compile each state and
//! task goal straight into the grounded task and search.
use crate::ground::{set, GoalSpec, GroundError, GroundTask, State as Bits};
use crate::pddl::{Domain, ParseError};
use crate::problem::{domain_of, fluent_facts, goal_condition, names_of, problem_ast, Names};
use crate::search::{search, Outcome, SearchConfig, SearchStats};
use foresight_schema::{Environment, Goal, State};
use std::collections::HashMap;

/// Planning in one environment failed before search.
#[derive(Debug, thiserror::Error)]
pub enum PlanningError {
    /// The embedded domain file does not parse (a build defect).
    #[error(transparent)]
    Domain(#[from] ParseError),
    /// Grounding failed.
    #[error(transparent)]
    Ground(#[from] GroundError),
}

/// Operators by schema and first two arguments (`u32::MAX` for a missing one).
type OperatorsByHead = HashMap<(std::sync::Arc<str>, [u32; 2]), Vec<u32>>;

/// One environment's grounded task, reused for every state and goal in it.
pub struct EnvPlanner {
    /// The domain.
    pub domain: Domain,
    /// The grounded task.
    pub task: GroundTask,
    names: Names,
    object_index: HashMap<String, u32>,
    /// Operators by schema and first two arguments, built on first use
    /// ([`EnvPlanner::applicable_operator`]).
    by_head: std::sync::OnceLock<OperatorsByHead>,
}

impl EnvPlanner {
    /// Grounds the environment's domain over its objects and static facts.
    pub fn new(env: &Environment) -> Result<Self, PlanningError> {
        let domain = domain_of(env.domain)?;
        let problem = problem_ast(env, None, &env.id, None);
        let task = GroundTask::new(&domain, &problem)?;
        let object_index = task
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.clone(), i as u32))
            .collect();
        Ok(Self {
            domain,
            task,
            names: names_of(env),
            object_index,
            by_head: std::sync::OnceLock::new(),
        })
    }

    /// The grounded state of `state` (no text involved).
    pub fn state(&mut self, env: &Environment, state: &State) -> Bits {
        let facts = fluent_facts(env, state, &mut self.names);
        let ids: Vec<u32> = facts
            .into_iter()
            .map(|(p, args)| {
                let args = args.iter().map(|a| self.object_index[a]).collect();
                self.task.intern(&p, args)
            })
            .collect();
        let mut bits = vec![0u64; self.task.state_words()];
        for id in ids {
            set(&mut bits, id);
        }
        bits
    }

    /// The grounded state of `state`, sized for every atom interned so far (goals included),
    /// ready to search from.
    pub fn search_state(&mut self, env: &Environment, state: &State) -> Bits {
        let mut bits = self.state(env, state);
        self.task.fit(&mut bits);
        bits
    }

    /// The grounded goal of a task.
    pub fn goal(&mut self, env: &Environment, goal: &Goal) -> Result<GoalSpec, PlanningError> {
        let condition = goal_condition(env, &mut self.names, goal);
        Ok(self.task.goal(&condition)?)
    }

    /// The task's index of the object an environment id names.
    pub fn object_of(&mut self, id: &str) -> Option<u32> {
        let name = self.names.name(id);
        self.object_index.get(&name).copied()
    }

    /// The atom of a fluent fact such as `robot-at` of a location id, if grounding produced
    /// it (arguments are environment ids).
    pub fn fact_atom_of(&mut self, predicate: &str, ids: &[&str]) -> Option<crate::ground::AtomId> {
        self.fact_atom(predicate, ids)
    }

    fn fact_atom(&mut self, predicate: &str, ids: &[&str]) -> Option<crate::ground::AtomId> {
        let args: Option<Vec<u32>> = ids
            .iter()
            .map(|id| {
                let name = self.names.name(id);
                self.object_index.get(&name).copied()
            })
            .collect();
        self.task.atom_id(predicate, &args?)
    }

    /// The world state a grounded state stands for: the inverse of [`EnvPlanner::state`]
    /// (derived facts such as home container loads are recomputed from the placements).
    pub fn decode(&mut self, env: &Environment, bits: &[u64]) -> State {
        use foresight_schema::{Contents, Location, ObjectLocation, ObjectState};
        let on = |atom: Option<crate::ground::AtomId>| {
            atom.is_some_and(|a| (a as usize) < bits.len() * 64 && crate::ground::test(bits, a))
        };
        let mut robot = Location::Start;
        for (ci, c) in env.containers.iter().enumerate() {
            if on(self.fact_atom("robot-at", &[&c.id])) {
                robot = Location::Container(ci);
            }
        }
        let mut holding = None;
        let mut objects = Vec::with_capacity(env.objects.len());
        for (oi, o) in env.objects.iter().enumerate() {
            if on(self.fact_atom("holding", &[&o.id])) {
                holding = Some(oi);
            }
            let mut location = ObjectLocation::Held;
            for (ci, c) in env.containers.iter().enumerate() {
                if on(self.fact_atom("at", &[&o.id, &c.id])) {
                    location = ObjectLocation::In(ci);
                }
            }
            let dirty = on(self.fact_atom("dirty", &[&o.id]));
            let mut filled_with = None;
            for x in [
                Contents::Water,
                Contents::Coffee,
                Contents::Fruit,
                Contents::Spread,
            ] {
                if on(self.fact_atom("filled", &[&o.id, x.as_str()])) {
                    filled_with = Some(x);
                }
            }
            objects.push(ObjectState {
                location,
                dirty,
                filled_with,
            });
        }
        State {
            schema_version: foresight_schema::SCHEMA_VERSION,
            env_id: env.id.clone(),
            objects,
            robot,
            holding,
        }
    }

    /// The grounded state after applying `plan` (operator indices) to `bits`, unchecked:
    /// plans come from the search, which checked every precondition.
    pub fn apply(&self, bits: &[u64], plan: &[u32]) -> Bits {
        let mut s = bits.to_vec();
        self.task.fit(&mut s);
        for &o in plan {
            let op = &self.task.operators[o as usize];
            for &d in op.del() {
                crate::ground::clear(&mut s, d);
            }
            for &a in op.add() {
                set(&mut s, a);
            }
        }
        s
    }

    /// The operator of schema `action` whose first arguments are `args` (one or two object
    /// indices) that applies in `bits`, if any: a plan made outside the search (a home
    /// placement in closed form) turned into the task's operators, e.g. the one `pick` of
    /// an item at a container whose load counters match.
    pub fn applicable_operator(&self, bits: &[u64], action: &str, args: &[u32]) -> Option<u32> {
        let head =
            |a: &[u32]| [a.first().copied(), a.get(1).copied()].map(|x| x.unwrap_or(u32::MAX));
        let by_head = self.by_head.get_or_init(|| {
            let mut map = OperatorsByHead::new();
            for (i, op) in self.task.operators.iter().enumerate() {
                map.entry((op.action.clone(), head(op.args())))
                    .or_default()
                    .push(i as u32);
            }
            map
        });
        // A state sized before later atoms were interned has them false.
        let fitted;
        let bits = if bits.len() < self.task.state_words() {
            let mut s = bits.to_vec();
            self.task.fit(&mut s);
            fitted = s;
            &fitted
        } else {
            bits
        };
        by_head
            .get(&(std::sync::Arc::from(action), head(args)))?
            .iter()
            .copied()
            .find(|&o| crate::search::applicable(&self.task.operators[o as usize], bits))
    }

    /// Plans `goal` from `state`.
    pub fn solve(
        &mut self,
        env: &Environment,
        state: &State,
        goal: &Goal,
        config: &SearchConfig,
    ) -> Result<(Outcome, SearchStats), PlanningError> {
        let goal = self.goal(env, goal)?;
        let init = self.search_state(env, state);
        Ok(search(&self.task, &init, &goal, config))
    }
}

/// Test support shared by the crate's unit tests.
#[cfg(test)]
pub(crate) mod testing {
    use super::EnvPlanner;
    use crate::ground::{GoalSpec, State};
    use foresight_schema::Environment;

    /// `env` grounded, its random state `state_seed` and the goals of its tasks.
    pub(crate) fn grounded(
        env: &Environment,
        state_seed: u64,
    ) -> (EnvPlanner, State, Vec<GoalSpec>) {
        let mut planner = EnvPlanner::new(env).unwrap();
        let state = foresight_world::states::random_state(env, state_seed).unwrap();
        let init = planner.search_state(env, &state);
        let goals = env
            .tasks
            .tasks
            .iter()
            .map(|t| planner.goal(env, &t.task.goal).unwrap())
            .collect();
        (planner, init, goals)
    }
}
