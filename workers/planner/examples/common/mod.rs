//! What the planner's diagnostic examples share: the grounded problem named on the command
//! line.
use foresight_planner::ground::{GoalSpec, GroundTask, State};
use foresight_planner::pddl::{parse_domain, parse_problem};

/// The task, initial state and goal of the `DOMAIN PROBLEM` files given as the first two
/// arguments (panics with what failed: these are diagnostics, not the CLI).
pub fn grounded_from_args() -> (GroundTask, State, GoalSpec) {
    let args: Vec<String> = std::env::args().collect();
    let read = |p: &str| std::fs::read_to_string(p).expect("readable file");
    let domain = parse_domain(&args[1], &read(&args[1])).expect("a domain");
    let problem = parse_problem(&args[2], &read(&args[2])).expect("a problem");
    let mut task = GroundTask::new(&domain, &problem).expect("groundable");
    let init = task.initial_state(&problem).expect("an initial state");
    let goal = task.goal(&problem.goal).expect("a goal");
    (task, init, goal)
}
