//! Times parsing and grounding (and, given a second count, irrelevant-object pruning) of a
//! PDDL problem, averaged over repetitions, in one process (no start-up, warm caches):
//! `cargo run --release --example front_end_times DOMAIN PROBLEM N [M]`.
mod common;

use foresight_planner::ground::GroundTask;
use foresight_planner::pddl::{parse_domain, parse_problem};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args[3].parse().unwrap();
    let dt = std::fs::read_to_string(&args[1]).unwrap();
    let pt = std::fs::read_to_string(&args[2]).unwrap();
    let (mut tp, mut tg) = (0.0, 0.0);
    for _ in 0..n {
        let t = Instant::now();
        let domain = parse_domain(&args[1], &dt).unwrap();
        let problem = parse_problem(&args[2], &pt).unwrap();
        tp += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut task = GroundTask::new(&domain, &problem).unwrap();
        let init = task.initial_state(&problem).unwrap();
        let goal = task.goal(&problem.goal).unwrap();
        tg += t.elapsed().as_secs_f64();
        std::hint::black_box((task, init, goal));
    }
    println!(
        "parse {:.3} ms ground {:.3} ms",
        tp * 1e3 / n as f64,
        tg * 1e3 / n as f64
    );
    if args.len() > 4 {
        let (task, init, goal) = common::grounded_from_args();
        task.build_index();
        let m: usize = args[4].parse().unwrap();
        let t = Instant::now();
        let mut kept = 0;
        for _ in 0..m {
            kept += foresight_planner::prune::relevant_operators(&task, &init, &goal)
                .kept
                .len();
        }
        println!(
            "prune {:.3} ms kept {}",
            t.elapsed().as_secs_f64() * 1e3 / m as f64,
            kept / m
        );
    }
}
