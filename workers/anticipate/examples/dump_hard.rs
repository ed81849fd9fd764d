//! Writes the PDDL of a task from a prepared sequence state (a hard case for the planner).
//! `dump_hard MODEL LAYOUTS ENV_SEED TASK_ID OUT_DIR`
use foresight_anticipate::prepare::{prepare, PrepareSettings};
use foresight_anticipate::Learned;
use foresight_world::restaurant;

mod common;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let model = foresight_gnn::Estimator::load(std::path::Path::new(&a[1])).unwrap();
    let layouts = restaurant::load_layouts(std::path::Path::new(&a[2])).unwrap();
    let seed: u64 = a[3].parse().unwrap();
    let config = foresight_anticipate::evaluate::evaluation_search(10.0, false);
    let (mut p, state) = common::sequence_state(&a[2], &layouts, seed, 20, config);
    let env = p.env.clone();
    let mut est = Learned::new(model);
    let prep = prepare(
        &mut p,
        &mut est,
        &state,
        &PrepareSettings {
            steps: 1000,
            seed,
            ..Default::default()
        },
    )
    .unwrap();
    let t = env.tasks.tasks.iter().find(|t| t.task.id == a[4]).unwrap();
    let out = std::path::Path::new(&a[5]);
    std::fs::create_dir_all(out).unwrap();
    std::fs::write(
        out.join("domain.pddl"),
        foresight_planner::problem::domain_text(env.domain),
    )
    .unwrap();
    std::fs::write(
        out.join("problem.pddl"),
        foresight_planner::problem::problem_text(&env, &prep.plan.end, &t.task.id, &t.task.goal),
    )
    .unwrap();
}
