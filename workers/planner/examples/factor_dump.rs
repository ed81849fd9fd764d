//! Compares a problem's relaxed task with its parameter projection
//! (`heuristics::relaxed::factor`): operator counts, build times, and hmax and LM-cut at the
//! initial state with and without it (and the operators left without homes' load
//! counters): `cargo run --example factor_dump DOMAIN PROBLEM`.
mod common;

use foresight_planner::heuristics::relaxed::RelaxedTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::prune::relevant_operators;
use std::time::Instant;

fn main() {
    let (task, init, goal) = common::grounded_from_args();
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
