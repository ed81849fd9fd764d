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

/// One environment's grounded task, reused for every state and goal in it.
pub struct EnvPlanner {
    /// The domain.
    pub domain: Domain,
    /// The grounded task.
    pub task: GroundTask,
    names: Names,
    object_index: HashMap<String, u32>,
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
