//! Tasks (goals over states) and the weighted distributions they are drawn from.
use crate::environment::Environment;
use crate::state::Contents;
use serde::{Deserialize, Serialize};

/// One fact a goal can ask for. Arguments are entity ids, or `?name` variables bound by an
/// enclosing [`Goal::Exists`] / [`Goal::Forall`].
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "pred", rename_all = "kebab-case")]
pub enum Atom {
    /// Object `object` is on or in container `container`.
    At {
        /// Object id or variable.
        object: String,
        /// Container id or variable.
        container: String,
    },
    /// The robot holds `object`.
    Holding {
        /// Object id or variable.
        object: String,
    },
    /// The robot's hand is free.
    HandFree,
    /// `object` is dirty.
    Dirty {
        /// Object id or variable.
        object: String,
    },
    /// `object` holds `contents`.
    FilledWith {
        /// Object id or variable.
        object: String,
        /// What it holds.
        contents: Contents,
    },
    /// The robot is at `location` (`start` or a container id).
    RobotAt {
        /// Location id or variable.
        location: String,
    },
}

/// A goal formula: a first-order condition over a state.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// A single fact.
    Atom(Atom),
    /// Negation.
    Not(Box<Goal>),
    /// Conjunction (true when empty).
    And(Vec<Goal>),
    /// Disjunction (false when empty).
    Or(Vec<Goal>),
    /// Some object (of `category`, if given) satisfies `body` with `var` bound to it.
    Exists {
        /// Variable name, starting with `?`.
        var: String,
        /// Restricts the domain to objects of this category.
        category: Option<String>,
        /// The condition.
        body: Box<Goal>,
    },
    /// Every object (of `category`, if given) satisfies `body` with `var` bound to it.
    Forall {
        /// Variable name, starting with `?`.
        var: String,
        /// Restricts the domain to objects of this category.
        category: Option<String>,
        /// The condition.
        body: Box<Goal>,
    },
}

impl Goal {
    /// Every constant entity id mentioned (variables excluded), in first-mention order.
    pub fn constants(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.collect_constants(&mut out);
        out
    }

    fn collect_constants(&self, out: &mut Vec<String>) {
        let mut push = |s: &String| {
            if !s.starts_with('?') && !out.contains(s) {
                out.push(s.clone());
            }
        };
        match self {
            Goal::Atom(a) => match a {
                Atom::At { object, container } => {
                    push(object);
                    push(container);
                }
                Atom::Holding { object } | Atom::Dirty { object } => push(object),
                Atom::FilledWith { object, .. } => push(object),
                Atom::RobotAt { location } => push(location),
                Atom::HandFree => {}
            },
            Goal::Not(g) => g.collect_constants(out),
            Goal::And(gs) | Goal::Or(gs) => gs.iter().for_each(|g| g.collect_constants(out)),
            Goal::Exists { body, .. } | Goal::Forall { body, .. } => body.collect_constants(out),
        }
    }
}

/// The kind of a task, which sets its weight in the label and groups it in reports.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum TaskType {
    /// Restaurant: a given cup or mug filled with water at a serving table.
    ServeWater,
    /// Restaurant: a given cup or mug filled with coffee at a serving table.
    ServeCoffee,
    /// Restaurant: a bowl of cut fruit at a serving table.
    ServeFruitBowl,
    /// Restaurant: bread with spread at a serving table.
    ServeSandwich,
    /// Restaurant: a given item clean.
    Clean,
    /// Restaurant: a given item back where it belongs.
    PutBack,
    /// Restaurant: nothing left on a given surface.
    ClearSurface,
    /// Restaurant: a given item at a given container.
    PickPlace,
    /// Home: ALFRED-style "put object X in/on receptacle Y".
    PlaceObject,
}

impl TaskType {
    /// The authors' label weight: service tasks 10×, solid service tasks 3×, the rest 1×.
    pub fn default_weight(self) -> f64 {
        match self {
            TaskType::ServeWater | TaskType::ServeCoffee => 10.0,
            TaskType::ServeFruitBowl | TaskType::ServeSandwich => 3.0,
            _ => 1.0,
        }
    }
}

/// A task: a goal to reach from whatever state the robot is in.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Task {
    /// Stable identifier within the environment, e.g. `serve-water/cup|1/servingtable|2`.
    pub id: String,
    /// The kind of task.
    pub task_type: TaskType,
    /// A sentence a person can read.
    pub description: String,
    /// The condition to reach; every generated goal includes "hand is free".
    pub goal: Goal,
}

/// A task with its unnormalised weight in the distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WeightedTask {
    /// Relative weight (> 0); probability = weight / total weight.
    pub weight: f64,
    /// The task.
    #[serde(flatten)]
    pub task: Task,
}

/// The distribution P(τ) over tasks an environment is evaluated under.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TaskDistribution {
    /// The seed the selection of tasks flowed from.
    pub seed: u64,
    /// The tasks and their weights.
    pub tasks: Vec<WeightedTask>,
}

impl TaskDistribution {
    /// Sum of the weights.
    pub fn total_weight(&self) -> f64 {
        self.tasks.iter().map(|t| t.weight).sum()
    }

    /// Probability of the task at `index`.
    pub fn probability(&self, index: usize) -> f64 {
        self.tasks[index].weight / self.total_weight()
    }

    /// The task with this id.
    pub fn get(&self, id: &str) -> Option<&WeightedTask> {
        self.tasks.iter().find(|t| t.task.id == id)
    }

    /// Checks weights are positive, ids unique and every constant names an entity of `env`.
    pub fn validate(&self, env: &Environment) -> Result<(), String> {
        let mut ids = std::collections::BTreeSet::new();
        for t in &self.tasks {
            if !(t.weight.is_finite() && t.weight > 0.0) {
                return Err(format!("task {} has weight {}", t.task.id, t.weight));
            }
            if !ids.insert(t.task.id.as_str()) {
                return Err(format!("duplicate task id {}", t.task.id));
            }
            for c in t.task.goal.constants() {
                let known = c == "start"
                    || env.container_index(&c).is_some()
                    || env.object_index(&c).is_some();
                if !known {
                    return Err(format!("task {} mentions unknown entity {c}", t.task.id));
                }
            }
        }
        Ok(())
    }
}
