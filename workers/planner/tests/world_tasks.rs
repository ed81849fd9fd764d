//! Every task of generated distributions is solvable from random states: problems generated
//! as PDDL text, parsed, grounded, solved (greedy best-first search with FF and preferred
//! operators, which is complete), and every plan validated independently.
use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::pddl::{parse_domain, parse_problem};
use foresight_planner::problem::{domain_text, problem_text};
use foresight_planner::search::{search, Outcome, SearchConfig, SearchKind};
use foresight_planner::validate::{parse_plan, validate};
use foresight_world::home::{self, HomeSettings};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::states;
use std::time::Duration;

fn solve_all(env: &foresight_schema::Environment, state_seed: u64, limit: usize) -> (usize, u128) {
    let domain = parse_domain("domain.pddl", domain_text(env.domain)).unwrap();
    let state = states::random_state(env, state_seed).unwrap();
    let mut solved = 0;
    let mut micros = 0;
    for t in env.tasks.tasks.iter().take(limit) {
        let text = problem_text(env, &state, &t.task.id, &t.task.goal);
        let problem =
            parse_problem("problem.pddl", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let mut task = GroundTask::new(&domain, &problem).unwrap();
        let init = task.initial_state(&problem).unwrap();
        let goal = task.goal(&problem.goal).unwrap();
        let config = SearchConfig {
            kind: SearchKind::Greedy,
            heuristic: HeuristicKind::Ff,
            preferred_operators: true,
            time_limit: Some(Duration::from_secs(120)),
            ..Default::default()
        };
        let (outcome, stats) = search(&task, &init, &goal, &config);
        micros += stats.micros as u128;
        match outcome {
            Outcome::Solved { plan, cost } => {
                let text = foresight_planner::plan::sas_plan(&task, &plan, cost, false);
                let steps = parse_plan(&text).unwrap();
                let vcost = validate(&domain, &problem, &steps)
                    .unwrap_or_else(|e| panic!("{}: {e}\n{text}", t.task.id));
                assert_eq!(vcost, cost, "{}", t.task.id);
                solved += 1;
            }
            other => panic!("{}: {other:?} ({stats:?})", t.task.id),
        }
    }
    (solved, micros)
}

#[test]
fn restaurant_tasks_are_solvable() {
    let env =
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    let (n, us) = solve_all(&env, 1, usize::MAX);
    eprintln!("restaurant: {n} tasks solved in {} ms of search", us / 1000);
    assert_eq!(n, env.tasks.tasks.len());
}

#[test]
fn home_tasks_are_solvable() {
    let env = home::generate(3, HomeSettings { rooms: Some(4) }).unwrap();
    let (n, us) = solve_all(&env, 1, usize::MAX);
    eprintln!("home: {n} tasks solved in {} ms of search", us / 1000);
    assert_eq!(n, env.tasks.tasks.len());
}

#[test]
#[ignore = "diagnostic: per-task statistics"]
fn restaurant_task_statistics() {
    let env =
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
    let domain = parse_domain("domain.pddl", domain_text(env.domain)).unwrap();
    let state = states::random_state(&env, 1).unwrap();
    for t in env.tasks.tasks.iter().step_by(7) {
        let text = problem_text(&env, &state, &t.task.id, &t.task.goal);
        let problem = parse_problem("problem.pddl", &text).unwrap();
        let mut task = GroundTask::new(&domain, &problem).unwrap();
        let init = task.initial_state(&problem).unwrap();
        let goal = task.goal(&problem.goal).unwrap();
        for h in [HeuristicKind::Lmcut, HeuristicKind::Ff] {
            let config = SearchConfig {
                heuristic: h,
                time_limit: Some(Duration::from_secs(20)),
                ..Default::default()
            };
            let (outcome, stats) = search(&task, &init, &goal, &config);
            let cost = match outcome {
                Outcome::Solved { cost, .. } => cost as i64,
                _ => -1,
            };
            eprintln!(
                "{:40} {h:?} ops={} cost={cost} exp={} h0={:?} {} ms",
                t.task.id,
                task.operators.len(),
                stats.expanded,
                stats.initial_h,
                stats.micros / 1000
            );
        }
    }
}
