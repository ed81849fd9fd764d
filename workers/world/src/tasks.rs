//! Task distributions: the restaurant's service, cleaning, tidying and pick-and-place tasks
//! with the authors' weights, and the home's ALFRED-style placements, keeping only tasks
//! feasible in the environment (by construction) and 50–100 (restaurant) or 50–200 (home);
//! and what the diner does with a service task's order ([`consume_served`]).
use crate::rng::derived_rng;
use foresight_schema::{
    Atom, Contents, Domain, Environment, Goal, MovableObject, ObjectLocation, State, Task,
    TaskDistribution, TaskType, WeightedTask,
};
use rand::seq::SliceRandom;

/// Most tasks kept per restaurant.
pub const RESTAURANT_MAX_TASKS: usize = 100;
/// Most tasks kept per home.
pub const HOME_MAX_TASKS: usize = 200;
/// Fewest tasks a distribution aims for (all feasible ones are kept when there are fewer).
pub const MIN_TASKS: usize = 50;

fn at(object: &str, container: &str) -> Goal {
    Goal::Atom(Atom::At {
        object: object.into(),
        container: container.into(),
    })
}

fn filled(object: &str, contents: Contents) -> Goal {
    Goal::Atom(Atom::FilledWith {
        object: object.into(),
        contents,
    })
}

/// Wraps a goal with "hand is free", as every goal is.
fn with_hand_free(goal: Goal) -> Goal {
    let mut parts = match goal {
        Goal::And(parts) => parts,
        g => vec![g],
    };
    parts.push(Goal::Atom(Atom::HandFree));
    Goal::And(parts)
}

fn task(task_type: TaskType, id: String, description: String, goal: Goal) -> Task {
    Task {
        id,
        task_type,
        description,
        goal: with_hand_free(goal),
    }
}

/// Builds the distribution of `env` (rooms, containers and objects must be final).
pub fn generate(env: &Environment, seed: u64) -> TaskDistribution {
    let groups = match env.domain {
        Domain::Restaurant => restaurant_groups(env),
        Domain::Home => home_groups(env),
    };
    let max = match env.domain {
        Domain::Restaurant => RESTAURANT_MAX_TASKS,
        Domain::Home => HOME_MAX_TASKS,
    };
    let mut rng = derived_rng(seed, &["tasks", &env.id]);
    let mut groups: Vec<Vec<Task>> = groups.into_iter().filter(|g| !g.is_empty()).collect();
    for g in &mut groups {
        g.shuffle(&mut rng);
        g.reverse(); // pop() takes from the shuffled front
    }
    // Round robin over groups so that every kind is represented when the cap bites.
    let mut chosen = Vec::new();
    while chosen.len() < max && groups.iter().any(|g| !g.is_empty()) {
        for g in &mut groups {
            if chosen.len() < max {
                if let Some(t) = g.pop() {
                    chosen.push(t);
                }
            }
        }
    }
    chosen.sort_by(|a, b| (a.task_type, &a.id).cmp(&(b.task_type, &b.id)));
    TaskDistribution {
        seed,
        tasks: chosen
            .into_iter()
            .map(|task| WeightedTask {
                weight: task.task_type.default_weight(),
                task,
            })
            .collect(),
    }
}

fn restaurant_groups(env: &Environment) -> Vec<Vec<Task>> {
    let containers = &env.containers;
    let has = |f: &dyn Fn(&foresight_schema::ContainerAttributes) -> bool| {
        containers.iter().any(|c| f(&c.attributes))
    };
    let water = has(&|a| a.water_source);
    let coffee_machine = has(&|a| a.coffee_machine);
    let dishwasher = has(&|a| a.dishwasher);
    let prep = has(&|a| a.prep_surface);
    let objects = &env.objects;
    let any_obj = |f: &dyn Fn(&foresight_schema::ObjectAttributes) -> bool| {
        objects.iter().any(|o| f(&o.attributes))
    };
    let coffee_grinds = objects.iter().any(|o| o.category == "coffeegrinds");
    let knife = objects.iter().any(|o| o.category == "knife");
    let tables: Vec<&foresight_schema::Container> =
        containers.iter().filter(|c| c.attributes.serving).collect();
    let servable: Vec<&foresight_schema::MovableObject> = objects
        .iter()
        .filter(|o| {
            o.attributes.fillable
                && !o.attributes.jar
                && o.category != "teapot"
                && o.category != "pitcher"
        })
        .collect();

    let mut serve_water = Vec::new();
    let mut serve_coffee = Vec::new();
    let mut fruit = Vec::new();
    let mut sandwich = Vec::new();
    for t in &tables {
        for c in &servable {
            if water {
                serve_water.push(task(
                    TaskType::ServeWater,
                    format!("serve-water/{}/{}", c.id, t.id),
                    format!("serve water in {} at {}", c.id, t.id),
                    Goal::And(vec![at(&c.id, &t.id), filled(&c.id, Contents::Water)]),
                ));
            }
            if water && coffee_machine && coffee_grinds && dishwasher {
                serve_coffee.push(task(
                    TaskType::ServeCoffee,
                    format!("serve-coffee/{}/{}", c.id, t.id),
                    format!("serve coffee in {} at {}", c.id, t.id),
                    Goal::And(vec![at(&c.id, &t.id), filled(&c.id, Contents::Coffee)]),
                ));
            }
        }
        let bowl = objects.iter().any(|o| o.category == "bowl");
        let fruit_item = any_obj(&|a| a.slicable);
        if prep && bowl && fruit_item && knife && dishwasher {
            fruit.push(task(
                TaskType::ServeFruitBowl,
                format!("serve-fruit-bowl/{}", t.id),
                format!("serve a fruit bowl at {}", t.id),
                Goal::Exists {
                    var: "?b".into(),
                    category: Some("bowl".into()),
                    body: Box::new(Goal::And(vec![
                        at("?b", &t.id),
                        filled("?b", Contents::Fruit),
                    ])),
                },
            ));
        }
        let bread = objects.iter().any(|o| o.category == "bread");
        if prep && bread && any_obj(&|a| a.spread) && knife && dishwasher {
            sandwich.push(task(
                TaskType::ServeSandwich,
                format!("serve-sandwich/{}", t.id),
                format!("serve a sandwich at {}", t.id),
                Goal::Exists {
                    var: "?s".into(),
                    category: Some("bread".into()),
                    body: Box::new(Goal::And(vec![
                        at("?s", &t.id),
                        filled("?s", Contents::Spread),
                    ])),
                },
            ));
        }
    }
    let mut clean = Vec::new();
    if dishwasher {
        for o in objects.iter().filter(|o| o.attributes.washable) {
            clean.push(task(
                TaskType::Clean,
                format!("clean/{}", o.id),
                format!("clean {}", o.id),
                Goal::Not(Box::new(Goal::Atom(Atom::Dirty {
                    object: o.id.clone(),
                }))),
            ));
        }
    }
    let mut put_back = Vec::new();
    for o in objects {
        if let Some(h) = o.home {
            let home = &containers[h];
            put_back.push(task(
                TaskType::PutBack,
                format!("put-back/{}", o.id),
                format!("put {} back on {}", o.id, home.id),
                at(&o.id, &home.id),
            ));
        }
    }
    let mut clear = Vec::new();
    for c in containers
        .iter()
        .filter(|c| c.attributes.serving || c.attributes.prep_surface)
    {
        // Clearing is feasible when every object has somewhere else to go.
        let feasible = objects.iter().all(|o| {
            o.allowed_containers
                .iter()
                .any(|&a| containers[a].id != c.id)
        });
        if feasible {
            clear.push(task(
                TaskType::ClearSurface,
                format!("clear/{}", c.id),
                format!("clear {} (nothing left on it)", c.id),
                Goal::Forall {
                    var: "?o".into(),
                    category: None,
                    body: Box::new(Goal::Not(Box::new(at("?o", &c.id)))),
                },
            ));
        }
    }
    let mut pick_place = Vec::new();
    for o in objects {
        for &ci in &o.allowed_containers {
            let c = &containers[ci];
            let appliance =
                c.attributes.water_source || c.attributes.coffee_machine || c.attributes.dishwasher;
            if Some(ci) == o.home || appliance {
                continue;
            }
            pick_place.push(task(
                TaskType::PickPlace,
                format!("pick-place/{}/{}", o.id, c.id),
                format!("put {} on {}", o.id, c.id),
                at(&o.id, &c.id),
            ));
        }
    }
    vec![
        serve_water,
        serve_coffee,
        fruit,
        sandwich,
        clean,
        put_back,
        clear,
        pick_place,
    ]
}

fn home_groups(env: &Environment) -> Vec<Vec<Task>> {
    // One group per object, so that the cap spreads tasks over objects.
    env.objects
        .iter()
        .map(|o| {
            o.allowed_containers
                .iter()
                .map(|&ci| {
                    let c = &env.containers[ci];
                    let (obj, rec) = (
                        crate::catalog::generic_name(&o.category),
                        crate::catalog::generic_name(&c.category),
                    );
                    task(
                        TaskType::PlaceObject,
                        format!("place/{}/{}", o.id, c.id),
                        format!("put the {obj} ({}) in/on the {rec} ({})", o.id, c.id),
                        at(&o.id, &c.id),
                    )
                })
                .collect()
        })
        .collect()
}

/// After a service task is done, the diner eats or drinks what was served: every item other
/// than a jar that the task's goal asks to hold some contents at a container, and that holds
/// them there, is left empty (a served cup of water or coffee, a fruit bowl, a sandwich's
/// bread). The authors' restaurant evaluation does this: their state update after a plan
/// (`get_final_state_from_plan`) leaves a cup or mug it filled and placed on a serving table
/// unfilled and keeps no coffee, fruit or spread at all. Without it a served cup stays full,
/// and serving water in it again is only a move. Other tasks change nothing. Returns how many
/// items were emptied.
pub fn consume_served(env: &Environment, task: &Task, state: &mut State) -> usize {
    if !matches!(
        task.task_type,
        TaskType::ServeWater
            | TaskType::ServeCoffee
            | TaskType::ServeFruitBowl
            | TaskType::ServeSandwich
    ) {
        return 0;
    }
    // (object or variable, container) and (object or variable, contents) of the goal.
    let (mut placed, mut filled) = (Vec::new(), Vec::new());
    let mut categories = Vec::new();
    collect_orders(&task.goal, &mut placed, &mut filled, &mut categories);
    // The orders: what the goal wants holding which contents at which container.
    let orders: Vec<(&String, usize, Contents)> = placed
        .iter()
        .filter_map(|(term, container)| Some((term, env.container_index(container)?)))
        .flat_map(|(term, c)| {
            filled
                .iter()
                .filter(move |(t, _)| t == term)
                .map(move |&(_, contents)| (term, c, contents))
        })
        .collect();
    let names = |term: &str, object: &MovableObject| {
        if term.starts_with('?') {
            categories
                .iter()
                .find(|(v, _)| v == term)
                .is_none_or(|(_, cat)| cat.as_deref().is_none_or(|k| k == object.category))
        } else {
            object.id == term
        }
    };
    let mut emptied = 0;
    for (object, s) in env.objects.iter().zip(&mut state.objects) {
        let served = orders.iter().any(|&(term, c, contents)| {
            names(term, object)
                && s.location == ObjectLocation::In(c)
                && s.filled_with == Some(contents)
        });
        if served && !object.attributes.jar {
            s.filled_with = None;
            emptied += 1;
        }
    }
    emptied
}

/// The `At` and `FilledWith` atoms of a goal's conjunctions and existentials, and the
/// existentials' variables with their categories.
fn collect_orders(
    goal: &Goal,
    placed: &mut Vec<(String, String)>,
    filled: &mut Vec<(String, Contents)>,
    categories: &mut Vec<(String, Option<String>)>,
) {
    match goal {
        Goal::Atom(Atom::At { object, container }) => {
            placed.push((object.clone(), container.clone()))
        }
        Goal::Atom(Atom::FilledWith { object, contents }) => {
            filled.push((object.clone(), *contents))
        }
        Goal::And(parts) => {
            for p in parts {
                collect_orders(p, placed, filled, categories);
            }
        }
        Goal::Exists {
            var,
            category,
            body,
        } => {
            categories.push((var.clone(), category.clone()));
            collect_orders(body, placed, filled, categories);
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::consume_served;
    use crate::restaurant::{generate as restaurant, LayoutSource, RestaurantSettings};
    use crate::states::random_state;
    use foresight_schema::{Contents, ObjectLocation, TaskType};

    /// A served order is emptied where the goal put it, and only that: a served cup of water
    /// or coffee and a fruit bowl at their table lose their contents; the same cup full
    /// elsewhere, a full jar at the table and a non-service task change nothing.
    #[test]
    fn a_served_order_is_consumed_at_its_table_only() {
        let env = restaurant(1, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
        let base = random_state(&env, 3).unwrap();
        let find = |t: TaskType| {
            env.tasks
                .tasks
                .iter()
                .find(|w| w.task.task_type == t)
                .unwrap()
        };
        for (kind, contents) in [
            (TaskType::ServeWater, Contents::Water),
            (TaskType::ServeCoffee, Contents::Coffee),
        ] {
            let task = &find(kind).task;
            let mut parts = task.id.split('/').skip(1);
            let (cup, table) = (parts.next().unwrap(), parts.next().unwrap());
            let (o, c) = (
                env.object_index(cup).unwrap(),
                env.container_index(table).unwrap(),
            );
            let mut served = base.clone();
            served.objects[o].location = ObjectLocation::In(c);
            served.objects[o].filled_with = Some(contents);
            let jar = env.objects.iter().position(|x| x.attributes.jar).unwrap();
            served.objects[jar].location = ObjectLocation::In(c);
            served.objects[jar].filled_with = Some(Contents::Water);
            let mut after = served.clone();
            assert_eq!(consume_served(&env, task, &mut after), 1, "{}", task.id);
            assert_eq!(after.objects[o].filled_with, None);
            assert_eq!(after.objects[jar].filled_with, Some(Contents::Water));
            let mut expected = served.clone();
            expected.objects[o].filled_with = None;
            assert_eq!(after, expected);
            // Full, but somewhere else: not served.
            let elsewhere = env.objects[o]
                .allowed_containers
                .iter()
                .copied()
                .find(|&x| x != c)
                .unwrap();
            let mut away = served.clone();
            away.objects[o].location = ObjectLocation::In(elsewhere);
            let before = away.clone();
            assert_eq!(consume_served(&env, task, &mut away), 0);
            assert_eq!(away, before);
        }
        let bowl_task = &find(TaskType::ServeFruitBowl).task;
        let table = bowl_task.id.split('/').nth(1).unwrap();
        let c = env.container_index(table).unwrap();
        let bowl = env
            .objects
            .iter()
            .position(|x| x.category == "bowl")
            .unwrap();
        let mut state = base.clone();
        state.objects[bowl].location = ObjectLocation::In(c);
        state.objects[bowl].filled_with = Some(Contents::Fruit);
        assert_eq!(consume_served(&env, bowl_task, &mut state), 1);
        assert_eq!(state.objects[bowl].filled_with, None);
        let other = env
            .tasks
            .tasks
            .iter()
            .find(|w| w.task.task_type == TaskType::PickPlace)
            .unwrap();
        let mut full = base.clone();
        for s in &mut full.objects {
            s.filled_with = Some(Contents::Water);
        }
        let before = full.clone();
        assert_eq!(consume_served(&env, &other.task, &mut full), 0);
        assert_eq!(full, before);
    }

    #[test]
    fn restaurant_distribution_size_and_weights() {
        let env = restaurant(1, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
        let n = env.tasks.tasks.len();
        assert!((50..=100).contains(&n), "{n} tasks");
        for t in &env.tasks.tasks {
            assert_eq!(t.weight, t.task.task_type.default_weight());
        }
        let kinds: std::collections::BTreeSet<_> =
            env.tasks.tasks.iter().map(|t| t.task.task_type).collect();
        assert_eq!(kinds.len(), 8, "{kinds:?}");
    }
}
