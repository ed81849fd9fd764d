//! States of an environment: the initial one (every object at home) and random ones from a
//! seed (objects at random allowed containers within capacity; washable restaurant items
//! dirty with p = 0.5; jars full of water with p = 0.5; robot at its start, hand free).
use crate::error::{Result, WorldError};
use crate::rng::derived_rng;
use foresight_schema::{
    Contents, Domain, Environment, Location, ObjectLocation, ObjectState, State, SCHEMA_VERSION,
};
use rand::Rng;

/// Probability that a washable restaurant item starts dirty.
pub const DIRTY_PROBABILITY: f64 = 0.5;
/// Probability that a restaurant jar starts full of water.
pub const JAR_FULL_PROBABILITY: f64 = 0.5;

/// The state with every object at its home container (where it was generated or imported);
/// `None` when some object has no home.
pub fn initial_state(env: &Environment) -> Option<State> {
    let objects = env
        .objects
        .iter()
        .map(|o| {
            o.home.map(|h| ObjectState {
                location: ObjectLocation::In(h),
                dirty: false,
                filled_with: None,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(State {
        schema_version: SCHEMA_VERSION,
        env_id: env.id.clone(),
        objects,
        robot: Location::Start,
        holding: None,
    })
}

/// A random state of `env` drawn from `seed`.
pub fn random_state(env: &Environment, seed: u64) -> Result<State> {
    let mut rng = derived_rng(seed, &["state", &env.id]);
    let mut load = vec![0u32; env.containers.len()];
    let mut objects = Vec::with_capacity(env.objects.len());
    for o in &env.objects {
        let open: Vec<usize> = o
            .allowed_containers
            .iter()
            .copied()
            .filter(|&c| env.containers[c].capacity.is_none_or(|cap| load[c] < cap))
            .collect();
        if open.is_empty() {
            return Err(WorldError::Generation(format!(
                "object {} has no allowed container with room left",
                o.id
            )));
        }
        let c = open[rng.random_range(0..open.len())];
        load[c] += 1;
        let restaurant = env.domain == Domain::Restaurant;
        let dirty = restaurant && o.attributes.washable && rng.random_bool(DIRTY_PROBABILITY);
        let filled_with = (restaurant && o.attributes.jar && rng.random_bool(JAR_FULL_PROBABILITY))
            .then_some(Contents::Water);
        objects.push(ObjectState {
            location: ObjectLocation::In(c),
            dirty,
            filled_with,
        });
    }
    Ok(State {
        schema_version: SCHEMA_VERSION,
        env_id: env.id.clone(),
        objects,
        robot: Location::Start,
        holding: None,
    })
}
