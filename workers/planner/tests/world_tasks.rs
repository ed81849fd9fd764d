//! Every task of generated distributions is solvable from random states. Each environment is
//! grounded once ([`EnvPlanner`]); every plan is validated independently against the PDDL
//! text of its problem; and for a sample of tasks, the text route (export, parse, ground)
//! gives a plan of the same cost as the direct route.
use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::pddl::{parse_domain, parse_problem};
use foresight_planner::problem::{domain_text, problem_text};
use foresight_planner::search::{search, Outcome, SearchConfig, SearchKind};
use foresight_planner::validate::{parse_plan, validate};
use foresight_planner::world::EnvPlanner;
use foresight_world::home::{self, HomeSettings};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::states;
use std::time::Duration;

fn greedy() -> SearchConfig {
    SearchConfig {
        kind: SearchKind::Greedy,
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        time_limit: Some(Duration::from_secs(120)),
        ..Default::default()
    }
}

fn solve_all(env: &foresight_schema::Environment, state_seed: u64) -> usize {
    solve_all_with(env, state_seed, &greedy())
}

/// Solves every task of `env` from a random state with `config`, validating each plan.
fn solve_all_with(
    env: &foresight_schema::Environment,
    state_seed: u64,
    config: &SearchConfig,
) -> usize {
    let domain = parse_domain("domain.pddl", domain_text(env.domain)).unwrap();
    let state = states::random_state(env, state_seed).unwrap();
    let mut planner = EnvPlanner::new(env).unwrap();
    let mut solved = 0;
    for (k, t) in env.tasks.tasks.iter().enumerate() {
        let (outcome, stats) = planner.solve(env, &state, &t.task.goal, config).unwrap();
        let Outcome::Solved { plan, cost } = outcome else {
            panic!("{}: {outcome:?} ({stats:?})", t.task.id)
        };
        let text = problem_text(env, &state, &t.task.id, &t.task.goal);
        let problem =
            parse_problem("problem.pddl", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let plan_text = foresight_planner::plan::sas_plan(&planner.task, &plan, cost, false);
        let steps = parse_plan(&plan_text).unwrap();
        let vcost = validate(&domain, &problem, &steps)
            .unwrap_or_else(|e| panic!("{}: {e}\n{plan_text}", t.task.id));
        assert_eq!(vcost, cost, "{}", t.task.id);
        if k % 10 == 0 {
            let mut task = GroundTask::new(&domain, &problem).unwrap();
            let init = task.initial_state(&problem).unwrap();
            let goal = task.goal(&problem.goal).unwrap();
            let (o, _) = search(&task, &init, &goal, config);
            assert_eq!(
                o,
                Outcome::Solved {
                    plan: o_plan(&o),
                    cost
                },
                "{}: text and direct routes differ",
                t.task.id
            );
        }
        solved += 1;
    }
    solved
}

fn o_plan(o: &Outcome) -> Vec<u32> {
    match o {
        Outcome::Solved { plan, .. } => plan.clone(),
        _ => Vec::new(),
    }
}

#[test]
fn restaurant_tasks_are_solvable() {
    let env =
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    assert_eq!(solve_all(&env, 1), env.tasks.tasks.len());
}

#[test]
fn large_restaurant_tasks_are_solvable() {
    let env =
        restaurant::generate(4, RestaurantSettings::large(), LayoutSource::Procedural).unwrap();
    assert_eq!(solve_all(&env, 2), env.tasks.tasks.len());
}

#[test]
fn home_tasks_are_solvable() {
    let env = home::generate(3, HomeSettings { rooms: Some(4) }).unwrap();
    assert_eq!(solve_all(&env, 1), env.tasks.tasks.len());
}

#[test]
fn every_task_is_solvable_with_lazy_weighted_astar() {
    // The labels' search (weighted A* + FF, preferred operators) with lazy evaluation.
    let lazy = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        lazy: true,
        ..greedy()
    };
    let home = home::generate(3, HomeSettings { rooms: Some(4) }).unwrap();
    assert_eq!(solve_all_with(&home, 1, &lazy), home.tasks.tasks.len());
    let restaurant =
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    assert_eq!(
        solve_all_with(&restaurant, 1, &lazy),
        restaurant.tasks.tasks.len()
    );
}

/// A* with LM-cut plus the transport bound finds the optimal costs that A* with plain LM-cut
/// (which knows nothing of it) and the portfolio find, on every task of a restaurant and a
/// home from random states (it is admissible there: a cost above the optimum fails).
#[test]
fn transport_bound_keeps_optimal_costs() {
    use foresight_planner::search::optimal_portfolio;
    let transport = SearchConfig {
        kind: SearchKind::Astar,
        heuristic: HeuristicKind::LmcutTransport,
        lazy: true,
        time_limit: Some(Duration::from_secs(60)),
        ..Default::default()
    };
    let portfolio = SearchConfig {
        time_limit: Some(Duration::from_secs(60)),
        ..Default::default()
    };
    let plain = SearchConfig {
        heuristic: HeuristicKind::Lmcut,
        ..transport.clone()
    };
    let envs = [
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap(),
        home::generate(3, HomeSettings { rooms: Some(4) }).unwrap(),
    ];
    let mut compared = 0;
    for env in &envs {
        let mut planner = EnvPlanner::new(env).unwrap();
        for seed in [1] {
            let state = states::random_state(env, seed).unwrap();
            for t in &env.tasks.tasks {
                let goal = planner.goal(env, &t.task.goal).unwrap();
                let init = planner.search_state(env, &state);
                let mut costs = Vec::new();
                for (k, config) in [&transport, &portfolio, &plain].into_iter().enumerate() {
                    let (outcome, _) = if k == 1 {
                        optimal_portfolio(&planner.task, &init, &goal, config)
                    } else {
                        search(&planner.task, &init, &goal, config)
                    };
                    match outcome {
                        Outcome::Solved { cost, .. } => costs.push(cost),
                        other => panic!("{}: {other:?}", t.task.id),
                    }
                }
                assert_eq!(costs[0], costs[2], "{} from state {seed}", t.task.id);
                assert_eq!(costs[1], costs[2], "{} from state {seed}", t.task.id);
                compared += 1;
            }
        }
    }
    assert!(compared > 20, "{compared}");
}

#[test]
#[ignore = "diagnostic: per-task statistics of the optimal configuration"]
fn restaurant_task_statistics() {
    let env =
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    let state = states::random_state(&env, 1).unwrap();
    let mut planner = EnvPlanner::new(&env).unwrap();
    for t in env.tasks.tasks.iter().step_by(7) {
        for h in [HeuristicKind::Lmcut, HeuristicKind::Hmax] {
            let config = SearchConfig {
                heuristic: h,
                time_limit: Some(Duration::from_secs(20)),
                ..Default::default()
            };
            let (outcome, stats) = planner.solve(&env, &state, &t.task.goal, &config).unwrap();
            let cost = match outcome {
                Outcome::Solved { cost, .. } => cost as i64,
                _ => -1,
            };
            eprintln!(
                "{:40} {h:?} cost={cost} exp={} eval={} h0={:?} {} ms",
                t.task.id,
                stats.expanded,
                stats.evaluated,
                stats.initial_h,
                stats.micros / 1000
            );
        }
    }
}

/// On the large restaurant's tasks (over [`PORTFOLIO_PROJECT_FROM_OPERATORS`] relaxed
/// operators after pruning) the portfolio's hmax runs on the parameter projection from the
/// start: the same values, so the same search, for less heuristic work.
#[test]
fn the_portfolio_projects_large_tasks_up_front() {
    use foresight_planner::heuristics::relaxed::RelaxedTask;
    use foresight_planner::prune::relevant_operators;
    use foresight_planner::search::{optimal_portfolio, PORTFOLIO_PROJECT_FROM_OPERATORS};
    let env =
        restaurant::generate(4, RestaurantSettings::large(), LayoutSource::Procedural).unwrap();
    let state = states::random_state(&env, 1).unwrap();
    let mut planner = EnvPlanner::new(&env).unwrap();
    let init = planner.search_state(&env, &state);
    let hmax = SearchConfig {
        lazy: true,
        ..SearchConfig::default()
    };
    let mut compared = 0;
    for t in env
        .tasks
        .tasks
        .iter()
        .filter(|t| t.task.id.starts_with("serve-water"))
    {
        let goal = planner.goal(&env, &t.task.goal).unwrap();
        let kept = relevant_operators(&planner.task, &init, &goal).kept;
        if RelaxedTask::with_operators(&planner.task, &goal, &kept)
            .ops
            .len()
            < PORTFOLIO_PROJECT_FROM_OPERATORS
        {
            continue;
        }
        let (portfolio, stats) = optimal_portfolio(&planner.task, &init, &goal, &hmax);
        if stats.evaluated >= 128 {
            continue; // LM-cut took over: a different search.
        }
        let plain = SearchConfig {
            heuristic: HeuristicKind::Hmax,
            ..hmax.clone()
        };
        let (alone, alone_stats) = search(&planner.task, &init, &goal, &plain);
        assert_eq!(portfolio, alone, "{}", t.task.id);
        assert_eq!(
            (stats.expanded, stats.evaluated),
            (alone_stats.expanded, alone_stats.evaluated),
            "{}",
            t.task.id
        );
        assert!(
            stats.heuristic_work * 2 < alone_stats.heuristic_work,
            "{}: {stats:?} against {alone_stats:?}",
            t.task.id
        );
        compared += 1;
    }
    assert!(compared > 0, "no serve-water task to compare");
}
