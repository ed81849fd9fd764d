//! Evaluating goal formulas on states (used to check tasks and, later, plans).
use foresight_schema::{Atom, Environment, Goal, Location, ObjectLocation, State};
use std::collections::BTreeMap;

/// Whether `goal` holds in `state` of `env`. Unknown entity names make their atom false.
pub fn holds(env: &Environment, state: &State, goal: &Goal) -> bool {
    eval(env, state, goal, &mut BTreeMap::new())
}

fn resolve<'a>(name: &'a str, bindings: &'a BTreeMap<String, String>) -> &'a str {
    if name.starts_with('?') {
        bindings.get(name).map_or(name, String::as_str)
    } else {
        name
    }
}

fn eval(
    env: &Environment,
    state: &State,
    goal: &Goal,
    bindings: &mut BTreeMap<String, String>,
) -> bool {
    match goal {
        Goal::Atom(atom) => atom_holds(env, state, atom, bindings),
        Goal::Not(g) => !eval(env, state, g, bindings),
        Goal::And(gs) => gs.iter().all(|g| eval(env, state, g, bindings)),
        Goal::Or(gs) => gs.iter().any(|g| eval(env, state, g, bindings)),
        Goal::Exists {
            var,
            category,
            body,
        }
        | Goal::Forall {
            var,
            category,
            body,
        } => {
            let is_exists = matches!(goal, Goal::Exists { .. });
            let domain: Vec<String> = env
                .objects
                .iter()
                .filter(|o| category.as_ref().is_none_or(|c| &o.category == c))
                .map(|o| o.id.clone())
                .collect();
            let saved = bindings.get(var).cloned();
            let mut result = !is_exists;
            for id in domain {
                bindings.insert(var.clone(), id);
                let v = eval(env, state, body, bindings);
                if v == is_exists {
                    result = is_exists;
                    break;
                }
            }
            match saved {
                Some(s) => bindings.insert(var.clone(), s),
                None => bindings.remove(var),
            };
            result
        }
    }
}

fn atom_holds(env: &Environment, state: &State, atom: &Atom, b: &BTreeMap<String, String>) -> bool {
    let obj = |name: &str| env.object_index(resolve(name, b));
    match atom {
        Atom::At { object, container } => {
            match (obj(object), env.container_index(resolve(container, b))) {
                (Some(o), Some(c)) => state.objects[o].location == ObjectLocation::In(c),
                _ => false,
            }
        }
        Atom::Holding { object } => obj(object).is_some_and(|o| state.holding == Some(o)),
        Atom::HandFree => state.hand_free(),
        Atom::Dirty { object } => obj(object).is_some_and(|o| state.objects[o].dirty),
        Atom::FilledWith { object, contents } => {
            obj(object).is_some_and(|o| state.objects[o].filled_with == Some(*contents))
        }
        Atom::RobotAt { location } => {
            let l = resolve(location, b);
            match state.robot {
                Location::Start => l == "start",
                Location::Container(c) => env.containers[c].id == l,
            }
        }
    }
}
