//! Prints which objects irrelevant-object pruning removes for a PDDL problem:
//! `cargo run --example prune_dump DOMAIN PROBLEM`.
use foresight_planner::ground::GroundTask;
use foresight_planner::pddl::{parse_domain, parse_problem};
use foresight_planner::prune::relevant_operators;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let read = |p: &str| std::fs::read_to_string(p).expect("readable file");
    let domain = parse_domain(&args[1], &read(&args[1])).expect("a domain");
    let problem = parse_problem(&args[2], &read(&args[2])).expect("a problem");
    let mut task = GroundTask::new(&domain, &problem).expect("groundable");
    let init = task.initial_state(&problem).expect("an initial state");
    let goal = task.goal(&problem.goal).expect("a goal");
    let t = std::time::Instant::now();
    let p = relevant_operators(&task, &init, &goal);
    println!("pruning took {:?}", t.elapsed());
    let names: Vec<&str> = p
        .removed_objects
        .iter()
        .map(|&o| task.objects[o as usize].as_str())
        .collect();
    println!("removed {} objects: {}", names.len(), names.join(" "));
    println!(
        "kept {} of {} operators",
        p.kept.len(),
        task.operators.len()
    );
}
