//! Prints which objects irrelevant-object pruning removes for a PDDL problem:
//! `cargo run --example prune_dump DOMAIN PROBLEM`.
mod common;

use foresight_planner::prune::relevant_operators;

fn main() {
    let (task, init, goal) = common::grounded_from_args();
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
