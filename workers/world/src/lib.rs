//! Environments for foresight.
//!
//! Generators for restaurants ([`restaurant`]) and ProcTHOR-like homes ([`home`]), the
//! ProcTHOR importer ([`procthor`]), the occupancy grid with access poses and all-pairs move
//! costs ([`grid`]), task distributions ([`tasks`]), random states ([`states`]), goal
//! evaluation ([`goal`]) and scene graphs ([`scene_graph`]). Everything random flows from an
//! explicit seed through [`rng::derived_rng`]; the same inputs give byte-identical files.
#![deny(missing_docs)]

pub mod assemble;
pub mod catalog;
pub mod error;
pub mod goal;
pub mod grid;
pub mod home;
pub mod placement;
pub mod procthor;
pub mod restaurant;
pub mod rng;
pub mod scene_graph;
pub mod states;
pub mod tasks;

pub use error::{Result, WorldError};

use foresight_schema::Environment;
use std::path::Path;

/// Reads an environment file and checks its consistency; errors name the file.
pub fn load_environment(path: &Path) -> Result<Environment> {
    let env: Environment = foresight_schema::read_json_file(path)?;
    env.validate().map_err(|message| WorldError::BadInput {
        path: path.to_owned(),
        message,
    })?;
    Ok(env)
}
