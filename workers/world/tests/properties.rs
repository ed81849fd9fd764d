//! Property tests over generated environments: every container reachable, move costs
//! symmetric with a zero diagonal, capacity never exceeded in random states, and every task
//! of the distribution satisfiable: a witness state built from its goal satisfies it, fits
//! the environment and respects capacities.
use foresight_schema::{Atom, Contents, Environment, Goal, ObjectLocation, State};
use foresight_world::goal::holds;
use foresight_world::home::{self, HomeSettings};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::{scene_graph, states};
use proptest::prelude::*;

fn check_costs(env: &Environment) {
    let m = &env.move_costs;
    assert_eq!(m.size, env.containers.len() + 1);
    for i in 0..m.size {
        assert_eq!(m.costs[i * m.size + i], 0);
        for j in 0..m.size {
            assert_eq!(m.costs[i * m.size + j], m.costs[j * m.size + i]);
        }
    }
    // Reachable: a finite path exists, so the cost is at least the straight-line distance.
    for (i, c) in env.containers.iter().enumerate() {
        let straight = c.access_pose.distance(env.robot_start) / env.grid.cell_size;
        let cost = m.costs[i + 1] as f64;
        assert!(
            cost + 1.0 >= straight,
            "{}: cost {cost} below straight line {straight}",
            c.id
        );
    }
}

/// An allowed container for object `o` other than `c` with room left.
fn elsewhere(env: &Environment, s: &State, o: usize, c: usize) -> Option<usize> {
    env.objects[o]
        .allowed_containers
        .iter()
        .copied()
        .find(|&d| {
            d != c
                && env.containers[d]
                    .capacity
                    .is_none_or(|k| s.load_of(d) < k as usize)
        })
}

/// Moves object `o` to container `c`, making room there first if it is full.
fn put(env: &Environment, s: &mut State, o: usize, c: usize, pinned: &[usize]) {
    if s.objects[o].location == ObjectLocation::In(c) {
        return;
    }
    if let Some(cap) = env.containers[c].capacity {
        while s.load_of(c) >= cap as usize {
            let victim = (0..s.objects.len())
                .find(|&v| {
                    v != o && !pinned.contains(&v) && s.objects[v].location == ObjectLocation::In(c)
                })
                .expect("a movable victim");
            let dest = elsewhere(env, s, victim, c).expect("somewhere for the victim to go");
            s.objects[victim].location = ObjectLocation::In(dest);
        }
    }
    s.objects[o].location = ObjectLocation::In(c);
}

/// Builds a state satisfying a task goal (conjunctions of the forms our tasks use).
fn witness(env: &Environment, start: &State, goal: &Goal) -> State {
    let mut s = start.clone();
    let mut pinned = Vec::new();
    apply(env, &mut s, goal, None, &mut pinned);
    s
}

fn apply(
    env: &Environment,
    s: &mut State,
    g: &Goal,
    bound: Option<(&str, &str)>,
    pinned: &mut Vec<usize>,
) {
    let name = |n: &str| -> String {
        match bound {
            Some((v, id)) if v == n => id.to_string(),
            _ => n.to_string(),
        }
    };
    match g {
        Goal::And(parts) => parts.iter().for_each(|p| apply(env, s, p, bound, pinned)),
        Goal::Atom(Atom::At { object, container }) => {
            let o = env.object_index(&name(object)).unwrap();
            let c = env.container_index(&name(container)).unwrap();
            assert!(
                env.objects[o].allowed_containers.contains(&c),
                "{} may not go on {}",
                env.objects[o].id,
                env.containers[c].id
            );
            put(env, s, o, c, pinned);
            pinned.push(o);
        }
        Goal::Atom(Atom::FilledWith { object, contents }) => {
            let o = env.object_index(&name(object)).unwrap();
            let a = env.objects[o].attributes;
            match contents {
                Contents::Water | Contents::Coffee => assert!(a.fillable && !a.jar),
                Contents::Fruit => assert!(a.container),
                Contents::Spread => assert!(a.spreadable),
            }
            s.objects[o].filled_with = Some(*contents);
        }
        Goal::Atom(Atom::HandFree) => {
            assert!(s.holding.is_none());
        }
        Goal::Not(inner) => match inner.as_ref() {
            Goal::Atom(Atom::Dirty { object }) => {
                let o = env.object_index(&name(object)).unwrap();
                assert!(env.objects[o].attributes.washable);
                s.objects[o].dirty = false;
            }
            other => panic!("unexpected negation {other:?}"),
        },
        Goal::Exists {
            var,
            category,
            body,
        } => {
            let o = env
                .objects
                .iter()
                .find(|o| category.as_ref().is_none_or(|c| &o.category == c))
                .expect("a witness object");
            apply(env, s, body, Some((var, &o.id)), pinned);
        }
        Goal::Forall {
            var: _,
            category: None,
            body,
        } => {
            // Our only universal goal: nothing left on a surface.
            let Goal::Not(inner) = body.as_ref() else {
                panic!("unexpected forall body")
            };
            let Goal::Atom(Atom::At { container, .. }) = inner.as_ref() else {
                panic!("unexpected forall body")
            };
            let c = env.container_index(container).unwrap();
            for o in 0..s.objects.len() {
                if s.objects[o].location == ObjectLocation::In(c) {
                    let dest = elsewhere(env, s, o, c).expect("somewhere else to go");
                    s.objects[o].location = ObjectLocation::In(dest);
                }
            }
        }
        other => panic!("unexpected goal form {other:?}"),
    }
}

fn check_env(env: &Environment, state_seed: u64, max_tasks: usize) {
    env.validate().unwrap();
    check_costs(env);
    let n = env.tasks.tasks.len();
    assert!(n <= max_tasks, "{n} tasks");
    let state = states::random_state(env, state_seed).unwrap();
    state.validate(env).unwrap();
    let g = scene_graph::scene_graph(env, &state);
    assert_eq!(
        g.nodes.len(),
        env.rooms.len() + env.containers.len() + env.objects.len() + 2
    );
    assert_eq!(g.edges.len() % 2, 0);
    for t in &env.tasks.tasks {
        let w = witness(env, &state, &t.task.goal);
        w.validate(env)
            .unwrap_or_else(|e| panic!("{}: witness state invalid: {e}", t.task.id));
        assert!(
            holds(env, &w, &t.task.goal),
            "{}: witness does not satisfy the goal",
            t.task.id
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn restaurants_are_consistent(seed in 0u64..1_000_000, tables in 1u32..7, copies in 1u32..4, extra in 0u32..17, state_seed in 0u64..1000) {
        let settings = RestaurantSettings { serving_tables: tables, copies, extra_categories: extra };
        let env = restaurant::generate(seed, settings, LayoutSource::Procedural).unwrap();
        let n = env.tasks.tasks.len();
        prop_assert!((50..=100).contains(&n), "{} tasks", n);
        check_env(&env, state_seed, 100);
    }

    #[test]
    fn homes_are_consistent(seed in 0u64..1_000_000, rooms in 1u32..=14, state_seed in 0u64..1000) {
        let env = home::generate(seed, HomeSettings { rooms: Some(rooms) }).unwrap();
        prop_assert_eq!(env.rooms.len(), rooms as usize);
        prop_assert!(env.doors.len() + 1 >= env.rooms.len());
        prop_assert!(env.containers.iter().all(|c| c.capacity == Some(7)));
        let n = env.tasks.tasks.len();
        prop_assert!((50..=200).contains(&n), "{} tasks", n);
        check_env(&env, state_seed, 200);
    }
}

#[test]
fn authors_layouts_furnish() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/restaurant/layouts.json");
    let layouts = restaurant::load_layouts(&path).unwrap();
    assert_eq!(layouts.len(), 1940);
    // Twenty layouts drawn by seed from the authors' file, each with the default scale.
    for seed in 0..20u64 {
        let env = restaurant::generate(
            seed,
            RestaurantSettings::default(),
            LayoutSource::File {
                path: "layouts.json",
                layouts: &layouts,
            },
        )
        .unwrap();
        check_env(&env, seed, 100);
    }
}

#[test]
fn initial_state_satisfies_put_back_and_random_states_vary() {
    let env =
        restaurant::generate(9, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    let init = states::initial_state(&env).unwrap();
    for t in env
        .tasks
        .tasks
        .iter()
        .filter(|t| t.task.task_type == foresight_schema::TaskType::PutBack)
    {
        assert!(holds(&env, &init, &t.task.goal), "{}", t.task.id);
    }
    let a = states::random_state(&env, 1).unwrap();
    let b = states::random_state(&env, 2).unwrap();
    assert_ne!(a, b);
    assert_eq!(a, states::random_state(&env, 1).unwrap());
    let dirty = (0..200)
        .map(|s| states::random_state(&env, s).unwrap())
        .flat_map(|s| s.objects)
        .filter(|o| o.dirty)
        .count();
    let washable = env.objects.iter().filter(|o| o.attributes.washable).count() * 200;
    let p = dirty as f64 / washable as f64;
    assert!((0.42..0.58).contains(&p), "dirty fraction {p}");
}

/// `random_state_with`: the jars' water is the only thing its probability changes (below 1);
/// at 0 no jar starts full, at the default it is `random_state`; outside [0, 1] an error.
#[test]
fn the_jar_probability_changes_only_the_water() {
    let env =
        restaurant::generate(9, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    let mut full_jars = 0;
    for seed in 0..50 {
        let drawn = states::random_state(&env, seed).unwrap();
        assert_eq!(
            drawn,
            states::random_state_with(&env, seed, states::JAR_FULL_PROBABILITY).unwrap()
        );
        let dry = states::random_state_with(&env, seed, 0.0).unwrap();
        assert!(dry.objects.iter().all(|o| o.filled_with.is_none()));
        let mut emptied = drawn.clone();
        for o in &mut emptied.objects {
            full_jars += usize::from(o.filled_with.is_some());
            o.filled_with = None;
        }
        assert_eq!(dry, emptied, "seed {seed}");
        let half = states::random_state_with(&env, seed, 0.25).unwrap();
        let mut half_emptied = half.clone();
        half_emptied
            .objects
            .iter_mut()
            .for_each(|o| o.filled_with = None);
        assert_eq!(dry, half_emptied, "seed {seed}");
    }
    assert!(full_jars > 0, "the default fills some jars");
    for bad in [-0.1, 1.5, f64::NAN] {
        assert!(states::random_state_with(&env, 1, bad).is_err(), "{bad}");
    }
}

/// Random states of many homes: every object placed at an allowed container, capacities kept.
/// A greedy draw alone failed on some homes (a statue boxed in by earlier objects: found by a
/// random property-test run in CI; one-room home 554330 failed for 10 of 50 state seeds, its
/// pillows boxed in); random states now move earlier objects to make room.
#[test]
fn random_states_place_every_object_of_many_homes() {
    let homes = (0..30u64)
        .map(|s| (s, 1 + (s % 14) as u32))
        .chain([(554_330, 1)]);
    for (seed, rooms) in homes {
        let env = home::generate(seed, HomeSettings { rooms: Some(rooms) }).unwrap();
        for state_seed in 0..50u64 {
            let s = states::random_state(&env, state_seed)
                .unwrap_or_else(|e| panic!("home {seed}, state {state_seed}: {e}"));
            s.validate(&env).unwrap();
            let mut load = vec![0u32; env.containers.len()];
            for (o, os) in env.objects.iter().zip(&s.objects) {
                let ObjectLocation::In(c) = os.location else {
                    panic!("held")
                };
                assert!(o.allowed_containers.contains(&c), "{} not allowed", o.id);
                load[c] += 1;
            }
            for (c, l) in env.containers.iter().zip(&load) {
                assert!(
                    c.capacity.is_none_or(|cap| *l <= cap),
                    "{} over capacity",
                    c.id
                );
            }
        }
    }
}
