//! The oracle's closed-form home placements are the optimal plan costs: on generated homes,
//! from random states with the robot anywhere and containers filled to capacity, every
//! closed-form task cost equals the optimal planner's, the oracle's V_AP equals every task
//! planned optimally, and the evaluation planner (weighted A* + FF) never beats it.
use foresight_anticipate::evaluate::evaluation_search;
use foresight_anticipate::{CostEstimator, Oracle, Placements, Planning};
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{SearchConfig, SearchKind};
use foresight_schema::{Atom, Goal, Location, ObjectLocation, State};
use foresight_world::{home, states};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn optimal(env: foresight_schema::Environment) -> Planning {
    let config = SearchConfig {
        kind: SearchKind::Astar,
        heuristic: HeuristicKind::Lmcut,
        time_limit: Some(std::time::Duration::from_secs(30)),
        memory_limit: Some(1 << 30),
        ..Default::default()
    };
    Planning::new(env, config, true).unwrap()
}

/// A random state of `env` with the robot at a random location and, where `fill`, as many
/// objects as fit moved onto the targets of four random tasks (so that they are full).
fn state(env: &foresight_schema::Environment, seed: u64, fill: bool) -> State {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = states::random_state(env, seed).unwrap();
    let n = env.containers.len();
    s.robot = match rng.random_range(0..=n) {
        0 => Location::Start,
        i => Location::Container(i - 1),
    };
    for _ in 0..if fill { 4 } else { 0 } {
        let target = target_of(env, rng.random_range(0..env.tasks.tasks.len()));
        let cap = env.containers[target].capacity.unwrap() as usize;
        for (o, obj) in env.objects.iter().enumerate() {
            if s.load_of(target) >= cap {
                break;
            }
            if obj.allowed_containers.contains(&target) {
                s.objects[o].location = ObjectLocation::In(target);
            }
        }
    }
    s
}

/// The container task `index` of `env`'s distribution places its object at.
fn target_of(env: &foresight_schema::Environment, index: usize) -> usize {
    let goal = &env.tasks.tasks[index].task.goal;
    let Goal::And(parts) = goal else {
        panic!("a home task is a conjunction: {goal:?}")
    };
    let Goal::Atom(Atom::At { container, .. }) = &parts[0] else {
        panic!("a home task places an object: {goal:?}")
    };
    env.container_index(container).unwrap()
}

#[test]
fn closed_form_placements_are_the_optimal_plan_costs() {
    let (mut closed, mut full) = (0, 0);
    for seed in 0..2u64 {
        let env = home::generate(seed, home::HomeSettings { rooms: Some(2) }).unwrap();
        let placements = Placements::new(&env);
        let mut opt = optimal(env.clone());
        let mut eval = Planning::new(env.clone(), evaluation_search(30.0, false), false).unwrap();
        for k in 0..6u64 {
            let s = state(&env, seed * 10 + k, k % 2 == 1);
            let at = placements.objects_at(&s);
            for i in 0..opt.tasks() {
                let best = opt.task_cost(&s, i).unwrap();
                let c = placements.cost(&s, &at, i).expect("hand free: closed form");
                assert_eq!(c, best, "env {seed} state {k} task {i}");
                closed += 1;
                let target = target_of(&env, i);
                if at[target].len() >= env.containers[target].capacity.unwrap() as usize {
                    full += usize::from(best > 0);
                }
                assert!(eval.task_cost(&s, i).unwrap() >= best);
            }
            let value = Oracle::default()
                .estimate(&mut opt, std::slice::from_ref(&s))
                .unwrap()[0];
            let exact = opt.exact_value(&s).unwrap();
            assert!((value - exact).abs() < 1e-6, "{value} against {exact}");
        }
    }
    // Both cases ran: room at the target, and a full one.
    assert!(
        closed > 100 && full > 5,
        "{closed} closed, {full} at full targets"
    );
}

/// The closed-form plans: for every task from every state (robot anywhere, targets full
/// or not), operators of the grounded task that apply one after another, reach the goal,
/// and cost what [`Placements::cost`] says, which is the optimum.
#[test]
fn closed_form_plans_are_real_plans_of_the_optimal_cost() {
    use foresight_planner::world::EnvPlanner;
    let (mut steps, mut full) = (0, 0);
    for seed in 0..2u64 {
        let env = home::generate(seed + 20, home::HomeSettings { rooms: Some(2) }).unwrap();
        let placements = Placements::new(&env);
        let mut planner = EnvPlanner::new(&env).unwrap();
        let mut opt = optimal(env.clone());
        for k in 0..4u64 {
            let s = state(&env, seed * 10 + k, k % 2 == 1);
            let at = placements.objects_at(&s);
            let bits = planner.search_state(&env, &s);
            for i in 0..env.tasks.tasks.len() {
                let goal = planner.goal(&env, &env.tasks.tasks[i].task.goal).unwrap();
                let (cost, plan) = placements
                    .grounded_plan(&env, &mut planner, &s, &at, &bits, i)
                    .unwrap_or_else(|| panic!("env {seed} state {k} task {i}: no plan"));
                assert_eq!(Some(cost), placements.cost(&s, &at, i));
                let mut end = planner.apply(&bits, &plan);
                planner.task.fit(&mut end);
                let holds = |a: u32| foresight_planner::ground::test(&end, a);
                assert!(
                    goal.clauses
                        .iter()
                        .any(|(pos, neg)| pos.iter().all(|&a| holds(a))
                            && !neg.iter().any(|&a| holds(a))),
                    "env {seed} state {k} task {i}: the plan misses the goal"
                );
                let total: u64 = plan
                    .iter()
                    .map(|&o| planner.task.operators[o as usize].cost)
                    .sum();
                assert_eq!(total, cost);
                assert_eq!(
                    cost,
                    opt.task_cost(&s, i).unwrap(),
                    "env {seed} state {k} task {i}"
                );
                steps += plan.len();
                let target = target_of(&env, i);
                full += usize::from(
                    cost > 0
                        && at[target].len() >= env.containers[target].capacity.unwrap() as usize,
                );
            }
        }
    }
    assert!(
        steps > 500 && full > 3,
        "{steps} steps, {full} plans at full targets"
    );
}

/// Several placements at once (an anticipatory candidate's two or three, a preparation's
/// dozens): `Planning::closed_form_placements` plans them without a search, and the plan
/// reaches the goal at no less than the optimum, and mostly at it (2-3 objects: each
/// carried once in the cheapest order).
#[test]
fn closed_form_plans_of_several_placements_reach_them() {
    let (mut several, mut optimal_too, mut many) = (0, 0, 0);
    for seed in 0..2u64 {
        let env = home::generate(seed + 30, home::HomeSettings { rooms: Some(2) }).unwrap();
        let mut closed = Planning::new(env.clone(), evaluation_search(30.0, false), false)
            .unwrap()
            .closed_form_placements(true);
        let mut opt = optimal(env.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for k in 0..12u64 {
            let s = state(&env, seed * 100 + k, k % 3 == 2);
            // k < 8: two or three placements; else eight (nearest first).
            let n = if k < 8 { 2 + (k as usize % 2) } else { 8 };
            let mut parts = Vec::new();
            let mut used = Vec::new();
            while parts.len() < n {
                let o = rng.random_range(0..env.objects.len());
                let allowed = &env.objects[o].allowed_containers;
                if used.contains(&o) || allowed.is_empty() {
                    continue;
                }
                used.push(o);
                let c = allowed[rng.random_range(0..allowed.len())];
                parts.push(Goal::Atom(Atom::At {
                    object: env.objects[o].id.clone(),
                    container: env.containers[c].id.clone(),
                }));
            }
            parts.push(Goal::Atom(Atom::HandFree));
            let goal = Goal::And(parts);
            let Ok(plan) = closed.plan_goal(&s, &goal, "test") else {
                continue; // over capacity: no plan either way
            };
            assert_eq!(plan.expanded, 0, "closed form, no search");
            for part in match &goal {
                Goal::And(p) => p,
                _ => unreachable!(),
            } {
                if let Goal::Atom(Atom::At { object, container }) = part {
                    let (o, c) = (
                        env.object_index(object).unwrap(),
                        env.container_index(container).unwrap(),
                    );
                    assert_eq!(plan.end.objects[o].location, ObjectLocation::In(c));
                }
            }
            assert_eq!(plan.end.holding, None);
            if n <= 3 {
                let best = opt.plan_goal(&s, &goal, "test").unwrap().cost;
                assert!(plan.cost >= best, "{} below the optimum {best}", plan.cost);
                several += 1;
                optimal_too += usize::from(plan.cost == best);
            } else {
                many += 1;
            }
        }
    }
    assert!(
        several >= 12 && many >= 4,
        "{several} small goals, {many} large"
    );
    assert!(
        optimal_too * 10 >= several * 8,
        "{optimal_too} of {several} at the optimum"
    );
}

#[test]
fn restaurants_are_planned_not_closed_form() {
    let env = foresight_world::restaurant::generate(
        1,
        Default::default(),
        foresight_world::restaurant::LayoutSource::Procedural,
    )
    .unwrap();
    let placements = Placements::new(&env);
    let s = states::random_state(&env, 1).unwrap();
    let at = placements.objects_at(&s);
    assert!((0..env.tasks.tasks.len()).all(|i| placements.cost(&s, &at, i).is_none()));
}

/// A synthetic estimator that scores every state the same: preparing on it moves nothing.
struct Flat;

impl CostEstimator for Flat {
    fn name(&self) -> &str {
        "flat"
    }
    fn estimate(
        &mut self,
        _: &mut Planning,
        states: &[State],
    ) -> Result<Vec<f64>, foresight_anticipate::PlanError> {
        Ok(vec![100.0; states.len()])
    }
}

#[test]
fn oracle_preparation_lowers_the_exact_value_without_a_model() {
    use foresight_anticipate::evaluate::{
        run_sequence_sharing, task_sequence, Approach, PreparationMemo, SequenceSettings,
    };
    use foresight_anticipate::prepare::prepare;
    use foresight_anticipate::PrepareSettings;
    let env = home::generate(4, home::HomeSettings { rooms: Some(2) }).unwrap();
    let mut p = Planning::new(env.clone(), evaluation_search(30.0, false), false).unwrap();
    let start = states::random_state(&env, 9).unwrap();
    let settings = PrepareSettings {
        steps: 300,
        ..Default::default()
    };
    let mut oracle = Oracle::default();
    let prep = prepare(&mut p, &mut oracle, &start, &settings).unwrap();
    let exact = |p: &mut Planning, s: &State| {
        Oracle::default()
            .estimate(p, std::slice::from_ref(s))
            .unwrap()[0]
    };
    assert!(prep.complete && prep.plan.cost > 0);
    assert!(
        exact(&mut p, &prep.plan.end) < exact(&mut p, &start),
        "the prepared state is better under the exact V_AP"
    );
    // Ending with the robot where the annealed state has it: the same annealing, then a
    // move (on the first start whose last placement leaves the robot elsewhere).
    let to_target = PrepareSettings {
        robot_to_target: true,
        ..settings.clone()
    };
    let (first, other) = (0..20u64)
        .map(|seed| states::random_state(&env, seed).unwrap())
        .find_map(|s| {
            let first = prepare(&mut p, &mut oracle, &s, &settings).unwrap();
            (first.complete && first.plan.end.robot != first.target.robot).then_some((first, s))
        })
        .expect("a preparation that ends away from its target's robot place");
    let moved = prepare(&mut p, &mut oracle, &other, &to_target).unwrap();
    assert_eq!(moved.target, first.target);
    assert_eq!(moved.plan.end.robot, moved.target.robot);
    assert_eq!(moved.plan.end.objects, first.plan.end.objects);
    let robot_move = u64::from(
        env.move_costs
            .between(first.plan.end.robot, first.target.robot),
    );
    assert_eq!(moved.plan.cost, first.plan.cost + robot_move);
    assert!(exact(&mut p, &moved.plan.end) <= exact(&mut p, &moved.target) + 1e-9);

    // In a sequence: no model needed, and a learned preparation of the same state at the
    // same index is not taken for the oracle's.
    let tasks = task_sequence(&p, 3, 5);
    let seq = SequenceSettings {
        prepare: settings,
        ..Default::default()
    };
    let mut memo = PreparationMemo::default();
    let flat = run_sequence_sharing(
        &mut p,
        Some(&mut Flat),
        Approach::PrepMyopic,
        &start,
        &tasks,
        &seq,
        &mut memo,
    )
    .unwrap();
    assert!(
        flat.iter().all(|e| e.prep_cost == 0),
        "nothing beats a flat estimate"
    );
    let ex = run_sequence_sharing(
        &mut p,
        None,
        Approach::OraclePrepMyopic,
        &start,
        &tasks,
        &seq,
        &mut memo,
    )
    .unwrap();
    assert_eq!(memo.reused(), 0);
    assert_eq!(ex[0].prep_cost, prep.plan.cost);
    assert!(ex.iter().all(|e| e.prep_complete == Some(true)));
}
