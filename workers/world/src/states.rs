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
/// Probability that a restaurant jar starts full of water in [`random_state`]: ours, for the
/// training states' variety. reference.md's random states say nothing of water and the
/// authors' generator starts every jar empty ([`random_state_with`] with 0 draws those).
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

/// A random state of `env` drawn from `seed`: each object at a random allowed container with
/// room left. When every allowed container of an object is already full, earlier objects are
/// moved along an augmenting path (as in bipartite matching) to make room, so a state is
/// found whenever the capacities admit one (a greedy draw alone can box in an object with few
/// allowed containers, e.g. a statue in a large home).
pub fn random_state(env: &Environment, seed: u64) -> Result<State> {
    random_state_with(env, seed, JAR_FULL_PROBABILITY)
}

/// [`random_state`] with restaurant jars full of water with probability `jar_full_probability`
/// (in [0, 1]). The placements and the dirt are those of [`random_state`] for any probability
/// below 1 (each jar's draw is taken either way), so states drawn with two probabilities
/// from one seed differ only in their water.
pub fn random_state_with(env: &Environment, seed: u64, jar_full_probability: f64) -> Result<State> {
    if !(0.0..=1.0).contains(&jar_full_probability) {
        return Err(WorldError::Generation(format!(
            "a jar's probability of starting full must be in [0, 1], not {jar_full_probability}"
        )));
    }
    let mut rng = derived_rng(seed, &["state", &env.id]);
    let mut load = vec![0u32; env.containers.len()];
    let mut placed: Vec<usize> = Vec::with_capacity(env.objects.len());
    let has_room =
        |load: &[u32], c: usize| env.containers[c].capacity.is_none_or(|cap| load[c] < cap);
    let mut objects = Vec::with_capacity(env.objects.len());
    for (oi, o) in env.objects.iter().enumerate() {
        let open: Vec<usize> = o
            .allowed_containers
            .iter()
            .copied()
            .filter(|&c| has_room(&load, c))
            .collect();
        let c = if open.is_empty() {
            make_room(env, oi, &mut placed, &mut load).ok_or_else(|| {
                WorldError::Generation(format!(
                    "object {} has no allowed container with room left, even after moving others",
                    o.id
                ))
            })?
        } else {
            open[rng.random_range(0..open.len())]
        };
        load[c] += 1;
        placed.push(c);
        let restaurant = env.domain == Domain::Restaurant;
        let dirty = restaurant && o.attributes.washable && rng.random_bool(DIRTY_PROBABILITY);
        let filled_with = (restaurant && o.attributes.jar && rng.random_bool(jar_full_probability))
            .then_some(Contents::Water);
        objects.push(ObjectState {
            // Set below from `placed`: a later object may still move this one (make_room).
            location: ObjectLocation::In(0),
            dirty,
            filled_with,
        });
    }
    for (state, &c) in objects.iter_mut().zip(&placed) {
        state.location = ObjectLocation::In(c);
    }
    Ok(State {
        schema_version: SCHEMA_VERSION,
        env_id: env.id.clone(),
        objects,
        robot: Location::Start,
        holding: None,
    })
}

/// Frees a place for object `object` (all of whose allowed containers are full): a
/// breadth-first search from its containers over "an object there could move to another of
/// its allowed containers" until one with room; the objects along the path move one step.
/// Returns the container freed for `object` (its load not yet counted), or `None` when the
/// capacities admit no placement. `placed[p]` is object p's container, for p < `object`.
fn make_room(
    env: &Environment,
    object: usize,
    placed: &mut [usize],
    load: &mut [u32],
) -> Option<usize> {
    let has_room = |c: usize| env.containers[c].capacity.is_none_or(|cap| load[c] < cap);
    // reached[c] = (container it was reached from, object that would move from there to c).
    let mut reached: Vec<Option<(usize, usize)>> = vec![None; env.containers.len()];
    let mut queue = std::collections::VecDeque::new();
    const ROOT: usize = usize::MAX;
    for &c in &env.objects[object].allowed_containers {
        if reached[c].is_none() {
            reached[c] = Some((ROOT, ROOT));
            queue.push_back(c);
        }
    }
    while let Some(c) = queue.pop_front() {
        for p in (0..placed.len()).filter(|&p| placed[p] == c) {
            for &next in &env.objects[p].allowed_containers {
                if reached[next].is_some() {
                    continue;
                }
                reached[next] = Some((c, p));
                if has_room(next) {
                    // Walk back: each object on the path moves one container forward.
                    let mut at = next;
                    loop {
                        let (from, mover) = reached[at].expect("on the path");
                        if from == ROOT {
                            return Some(at);
                        }
                        placed[mover] = at;
                        load[at] += 1;
                        load[from] -= 1;
                        at = from;
                    }
                }
                queue.push_back(next);
            }
        }
    }
    None
}
