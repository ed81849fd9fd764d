//! A PDDL planner for foresight's domains.
//!
//! [`pddl`] reads domains and problems; [`ground`] turns them into a grounded task once per
//! set of objects and static facts, reused for every initial state and goal; [`search`] runs
//! A*, weighted A* and greedy best-first search with the heuristics in [`heuristics`]
//! (hmax, hadd, FF, LM-cut) over the operators [`prune`] keeps; [`validate`] simulates plans on the PDDL semantics directly,
//! independently of grounding; [`plan`] writes plans in Fast Downward's `sas_plan` format;
//! [`problem`] holds the project's domains and builds problems from environments, and
//! [`world`] plans in an environment straight from its states and task goals.
#![deny(missing_docs)]

pub mod ground;
mod hash;
pub mod heuristics;
mod index;
pub mod pddl;
pub mod plan;
pub mod problem;
pub mod prune;
mod rows;
pub mod search;
pub mod validate;
pub mod world;

pub use hash::{FastMap, FastSet, WordHasher};
