//! What the planner's test binaries share.
use foresight_planner::ground::{GoalSpec, GroundTask};
use foresight_planner::pddl::{parse_domain, parse_problem};

/// A problem in PDDL text over the domain in PDDL text, grounded: the task, its initial
/// state and its goal.
pub fn grounded_in(domain: &str, problem: &str) -> (GroundTask, Vec<u64>, GoalSpec) {
    let domain = parse_domain("d.pddl", domain).unwrap();
    let p = parse_problem("p.pddl", problem).unwrap();
    let mut task = GroundTask::new(&domain, &p).unwrap();
    let init = task.initial_state(&p).unwrap();
    let goal = task.goal(&p.goal).unwrap();
    (task, init, goal)
}
