//! Compares LM-cut with the state-equation heuristics (`heuristics::opcount`) at a problem's
//! initial state: values and times:
//! `cargo run --release --example opcount_dump DOMAIN PROBLEM`.
mod common;

use foresight_planner::heuristics::opcount::{OperatorCounting, StateEquationLmCut};
use foresight_planner::heuristics::relaxed::RelaxedTask;
use foresight_planner::heuristics::{Heuristic, HeuristicKind};
use foresight_planner::prune::relevant_operators;
use std::time::Instant;

fn main() {
    let (task, init, goal) = common::grounded_from_args();
    let kept = relevant_operators(&task, &init, &goal).kept;
    let factored = RelaxedTask::with_operators(&task, &goal, &kept).factored(&task);
    let timed = |h: &mut dyn Heuristic| {
        let t = Instant::now();
        let v = h.evaluate(&init).value;
        format!("{v:?} in {:?}", t.elapsed())
    };
    let mut lmcut = HeuristicKind::Lmcut.build(factored.clone());
    println!("lmcut: {}", timed(lmcut.as_mut()));
    let mut counting = OperatorCounting::new(factored.clone(), &task, &goal);
    println!("opcount: {}", timed(&mut counting));
    let mut weighted = StateEquationLmCut::new(factored, &task, &goal);
    let first = timed(&mut weighted);
    println!(
        "lmcut-seq: {first} (with the LP), again {}",
        timed(&mut weighted)
    );
}
