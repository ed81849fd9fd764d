//! The dynamic part of the world: object placements, their changing attributes, the robot.
use crate::environment::{Environment, Location};
use serde::{Deserialize, Serialize};

/// What a fillable item holds, or what has been prepared on a food item.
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
#[serde(rename_all = "snake_case")]
pub enum Contents {
    /// Water (from a fountain or a jar).
    Water,
    /// Coffee (from the coffee machine).
    Coffee,
    /// Cut fruit (a bowl after make-fruit-bowl).
    Fruit,
    /// Spread applied (bread after apply-spread).
    Spread,
}

impl Contents {
    /// The lowercase name used in PDDL and descriptions.
    pub fn as_str(self) -> &'static str {
        match self {
            Contents::Water => "water",
            Contents::Coffee => "coffee",
            Contents::Fruit => "fruit",
            Contents::Spread => "spread",
        }
    }
}

/// Where a movable object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectLocation {
    /// On or in a container (index into [`Environment::containers`]).
    In(usize),
    /// In the robot's hand.
    Held,
}

/// The changing part of one movable object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ObjectState {
    /// Where it is.
    pub location: ObjectLocation,
    /// Whether it is dirty (only washable objects get dirty).
    pub dirty: bool,
    /// What it holds, if anything.
    pub filled_with: Option<Contents>,
}

/// Where the robot is: a location of the environment.
pub type RobotLocation = Location;

/// One state of an environment: the dynamic facts a task is planned from.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct State {
    /// File format version; see [`crate::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The environment this state belongs to.
    pub env_id: String,
    /// One entry per [`Environment::objects`], in the same order.
    pub objects: Vec<ObjectState>,
    /// Where the robot stands.
    pub robot: RobotLocation,
    /// The object in the robot's hand (index into [`Environment::objects`]); `None` = hand free.
    pub holding: Option<usize>,
}

impl State {
    /// Whether the robot's hand is free.
    pub fn hand_free(&self) -> bool {
        self.holding.is_none()
    }

    /// Number of objects currently in container `c`.
    pub fn load_of(&self, c: usize) -> usize {
        self.objects
            .iter()
            .filter(|o| o.location == ObjectLocation::In(c))
            .count()
    }

    /// Checks that this state fits `env`: same objects, indices in range, capacities respected,
    /// the held object agreeing with the hand.
    pub fn validate(&self, env: &Environment) -> Result<(), String> {
        if self.schema_version != crate::SCHEMA_VERSION {
            return Err(format!(
                "schema_version {} is not supported (this build reads {})",
                self.schema_version,
                crate::SCHEMA_VERSION
            ));
        }
        if self.env_id != env.id {
            return Err(format!(
                "state is for environment {}, not {}",
                self.env_id, env.id
            ));
        }
        if self.objects.len() != env.objects.len() {
            return Err(format!(
                "state has {} objects, environment {} has {}",
                self.objects.len(),
                env.id,
                env.objects.len()
            ));
        }
        if let Location::Container(c) = self.robot {
            if c >= env.containers.len() {
                return Err(format!("robot is at container {c}, which does not exist"));
            }
        }
        let mut held = Vec::new();
        for (i, o) in self.objects.iter().enumerate() {
            match o.location {
                ObjectLocation::Held => held.push(i),
                ObjectLocation::In(c) if c >= env.containers.len() => {
                    return Err(format!(
                        "object {} is in container {c}, which does not exist",
                        env.objects[i].id
                    ));
                }
                ObjectLocation::In(_) => {}
            }
        }
        if held.len() > 1 || held.first().copied() != self.holding {
            return Err("the held object and the hand disagree".into());
        }
        for (c, container) in env.containers.iter().enumerate() {
            if let Some(cap) = container.capacity {
                let load = self.load_of(c);
                if load > cap as usize {
                    return Err(format!(
                        "container {} holds {load} objects, capacity {cap}",
                        container.id
                    ));
                }
            }
        }
        Ok(())
    }
}
