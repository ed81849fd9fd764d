//! Compares LM-cut with the state-equation heuristics (`heuristics::opcount`) at a problem's
//! initial state: values and times:
//! `cargo run --release --example opcount_dump DOMAIN PROBLEM`.
use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::opcount::{OperatorCounting, StateEquationLmCut};
use foresight_planner::heuristics::relaxed::RelaxedTask;
use foresight_planner::heuristics::{Heuristic, HeuristicKind};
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
