//! Prints each task's planning time and cost from one state: where labelling time goes.
use foresight_labeler::label::{load, sample_state, search_config};
use foresight_labeler::{EnvSpec, PlannerSettings, StatePolicy, StateSpec};
use foresight_planner::search::{optimal_portfolio, search};
use foresight_planner::world::EnvPlanner;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).map_or(1, |s| s.parse().unwrap());
    let heuristic = args.get(2).cloned().unwrap_or_else(|| "ff".into());
    let spec = EnvSpec::Restaurant {
        seed,
        serving_tables: 3,
        copies: 1,
        extra_categories: 0,
        layouts: None,
    };
    let env = load(&spec).unwrap();
    let mut planner = EnvPlanner::new(&env).unwrap();
    let goals: Vec<_> = env
        .tasks
        .tasks
        .iter()
        .map(|t| planner.goal(&env, &t.task.goal).unwrap())
        .collect();
    let state = sample_state(
        &env,
        StatePolicy::Random,
        &StateSpec {
            state_id: 0,
            seed: 100,
        },
    )
    .unwrap();
    let init = planner.search_state(&env, &state);
    let search_kind = args.get(3).cloned().unwrap_or_else(|| "wastar".into());
    let weight: f64 = args.get(4).map_or(2.0, |s| s.parse().unwrap());
    let settings = PlannerSettings {
        heuristic,
        search: search_kind,
        weight,
        ..PlannerSettings::default()
    };
    let (config, portfolio) = search_config(&settings);
    let mut total = 0.0;
    let mut label = 0.0;
    let mut rows = Vec::new();
    for (i, g) in goals.iter().enumerate() {
        let t = Instant::now();
        let (o, s) = if portfolio {
            optimal_portfolio(&planner.task, &init, g, &config)
        } else {
            search(&planner.task, &init, g, &config)
        };
        let ms = t.elapsed().as_secs_f64() * 1000.0;
        if let foresight_planner::search::Outcome::Solved { cost, .. } = &o {
            label += env.tasks.probability(i) * *cost as f64;
        }
        total += ms;
        rows.push((
            ms,
            env.tasks.tasks[i].task.id.clone(),
            format!("{o:?}").chars().take(40).collect::<String>(),
            s.expanded,
        ));
    }
    rows.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
    for r in rows.iter().take(12) {
        println!("{:9.1} ms  {:>7} exp  {}  {}", r.0, r.3, r.1, r.2);
    }
    println!(
        "total {total:.0} ms over {} tasks; label {label:.1}",
        rows.len()
    );
}
