//! Compares a problem's relaxed task with its parameter projection
//! (`heuristics::relaxed::factor`): operator counts, build times, and hmax and LM-cut at the
//! initial state with and without it (and the operators left without homes' load
//! counters): `cargo run --example factor_dump DOMAIN PROBLEM`.
use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::relaxed::RelaxedTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::pddl::{parse_domain, parse_problem};
use foresight_planner::prune::relevant_operators;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let read = |p: &str| std::fs::read_to_string(p).expect("readable file");
    let domain = parse_domain(&args[1], &read(&args[1])).expect("a domain");
    let problem = parse_problem(&args[2], &read(&args[2])).expect("a problem");
    let mut task = GroundTask::new(&domain, &problem).expect("groundable");
    let init = task.initial_state(&problem).expect("an initial state");
    let goal = task.goal(&problem.goal).expect("a goal");
    let kept = relevant_operators(&task, &init, &goal).kept;
    let t = Instant::now();
    let relaxed = RelaxedTask::with_operators(&task, &goal, &kept);
    let built = t.elapsed();
    let t = Instant::now();
    let projected = relaxed.projection_of(&task);
    let factoring = t.elapsed();
    if projected.is_none() {
        println!("nothing to project (checked in {factoring:?})");
    }
    let factored = projected.unwrap_or_else(|| relaxed.clone());
    println!(
        "relaxed: {} operators, {} facts ({built:?}); factored: {} operators, {} facts ({factoring:?})",
        relaxed.ops.len(),
        relaxed.facts,
        factored.ops.len(),
        factored.facts
    );
    if task.atoms.iter().any(|(p, _)| p == "load") {
        let t = Instant::now();
        let coarse = relaxed.without_predicates(&task, &["load".to_string()], &[]);
        println!(
            "without load counters: {} operators ({:?})",
            coarse.ops.len(),
            t.elapsed()
        );
    }
    for kind in [HeuristicKind::Hmax, HeuristicKind::Lmcut] {
        let mut values = Vec::new();
        for r in [&relaxed, &factored] {
            let mut h = kind.build(r.clone());
            let t = Instant::now();
            let v = h.evaluate(&init).value;
            values.push(format!("{v:?} in {:?}", t.elapsed()));
        }
        println!("{kind:?}: plain {}, factored {}", values[0], values[1]);
    }
}
