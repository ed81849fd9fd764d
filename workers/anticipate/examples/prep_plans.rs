//! How should preparation plan its way to a prepared state? For ProcTHOR houses: anneal on a
//! model from the state a myopic robot leaves after WARMUP tasks, then plan the prepared
//! placements as one goal with several searches (within BUDGET expansions) and one object at
//! a time; print each one's cost, expansions and time.
//! `prep_plans MODEL_DIR WARMUP STEPS BUDGET HOUSE.json...` (three task seeds per house).
use foresight_anticipate::evaluate::{evaluation_search, task_sequence};
use foresight_anticipate::prepare::{
    placement_goal, plan_one_object_at_a_time, prepare, PrepareSettings,
};
use foresight_anticipate::{Learned, Planning};
use foresight_planner::search::{SearchConfig, SearchKind};
use std::path::Path;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let model = foresight_gnn::Estimator::load(Path::new(&a[1])).unwrap();
    let (warmup, steps): (usize, usize) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    let budget: u64 = a[4].parse().unwrap();
    let eval = evaluation_search(10.0, false);
    let configs = [
        ("wastar2", eval.clone()),
        (
            "wastar5",
            SearchConfig {
                kind: SearchKind::WeightedAstar(5.0),
                ..eval.clone()
            },
        ),
        (
            "gbfs",
            SearchConfig {
                kind: SearchKind::Greedy,
                ..eval.clone()
            },
        ),
    ];
    println!(
        "house seed moved | one goal: cost expansions ms (per search) | one at a time: cost ms"
    );
    for path in &a[5..] {
        for seed in 0..3u64 {
            let (env, _) = foresight_world::procthor::import(Path::new(path), 0, seed).unwrap();
            let mut p = Planning::new(env.clone(), eval.clone(), false).unwrap();
            let mut state = foresight_world::states::random_state(&env, seed).unwrap();
            for t in task_sequence(&p, warmup, seed) {
                state = p.plan_task(&state, t).unwrap().end;
            }
            let settings = PrepareSettings {
                steps,
                seed,
                ..Default::default()
            };
            let mut learned = Learned::new(model.clone());
            let target = prepare(&mut p, &mut learned, &state, &settings)
                .unwrap()
                .target;
            let moved = state
                .objects
                .iter()
                .zip(&target.objects)
                .filter(|(x, y)| x.location != y.location)
                .count();
            let name = Path::new(path).file_stem().unwrap().to_string_lossy();
            print!("{name} {seed} {moved:3} |");
            let goal = placement_goal(&env, &target);
            for (search, config) in &configs {
                let mut q = Planning::new(env.clone(), config.clone(), false).unwrap();
                let t = Instant::now();
                match q.plan_goal_within(&state, &goal, "prepare", budget) {
                    Ok(plan) => print!(" {search} {} {}", plan.cost, plan.expanded),
                    Err(_) => print!(" {search} -"),
                }
                print!(" {:.0} |", t.elapsed().as_secs_f64() * 1e3);
            }
            let t = Instant::now();
            let (plan, complete) = plan_one_object_at_a_time(&mut p, &state, &target).unwrap();
            let done = if complete { "" } else { " (incomplete)" };
            println!(
                " {}{done} {:.0}",
                plan.cost,
                t.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}
