//! The planner commands: `plan`, `validate` and `pddl`.
use crate::cli::{HeuristicArg, PlanArgs, SearchArg};
use crate::commands::{ensure_parent, fail, print, ExitCode, Failure, Outcome};
use anyhow::anyhow;
use foresight_planner::ground::GroundTask;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::pddl::{parse_domain, parse_problem, Domain, Problem};
use foresight_planner::search::{search, Outcome as SearchOutcome, SearchConfig, SearchKind};
use foresight_schema::{Environment, State};
use std::path::Path;
use std::time::Duration;

fn read(path: &Path) -> Result<String, Failure> {
    std::fs::read_to_string(path)
        .map_err(|e| fail(ExitCode::BadInput, anyhow!("{}: {e}", path.display())))
}

fn load(domain: &Path, problem: &Path) -> Result<(Domain, Problem), Failure> {
    let d = parse_domain(&domain.to_string_lossy(), &read(domain)?)
        .map_err(|e| fail(ExitCode::BadInput, e))?;
    let p = parse_problem(&problem.to_string_lossy(), &read(problem)?)
        .map_err(|e| fail(ExitCode::BadInput, e))?;
    Ok((d, p))
}

fn bad_task(problem: &Path, e: impl std::fmt::Display) -> Failure {
    fail(ExitCode::BadInput, anyhow!("{}: {e}", problem.display()))
}

/// `foresight plan`.
pub fn plan(a: PlanArgs) -> Outcome {
    if !(a.weight.is_finite() && a.weight >= 1.0) {
        return Err(fail(
            ExitCode::Usage,
            anyhow!("--weight must be at least 1, got {}", a.weight),
        ));
    }
    if a.timeout.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
        return Err(fail(
            ExitCode::Usage,
            anyhow!("--timeout must be a positive number of seconds"),
        ));
    }
    let started = std::time::Instant::now();
    let (domain, problem) = load(&a.domain, &a.problem)?;
    let parsed = started.elapsed();
    let mut task = GroundTask::new(&domain, &problem).map_err(|e| bad_task(&a.problem, e))?;
    let init = task
        .initial_state(&problem)
        .map_err(|e| bad_task(&a.problem, e))?;
    let goal = task
        .goal(&problem.goal)
        .map_err(|e| bad_task(&a.problem, e))?;
    let grounded = started.elapsed() - parsed;
    // Per-environment work, like grounding: a sweep does it once for all its searches.
    task.build_index();
    let indexed = started.elapsed() - parsed - grounded;
    // The process ends after this command: leave the task's allocations (a Vec or four per
    // operator, tens of thousands of operators) to the OS rather than free them one by one,
    // a tenth of a large restaurant's run.
    let task = std::mem::ManuallyDrop::new(task);
    // Counters (homes' loads) out of the relaxation, but for the goal's objects: the same
    // estimates on our corpus, 2-3.5x faster on 14-room homes (docs/BENCHMARKS.md).
    let (ignores, spares) = if a.keep_counters {
        (Vec::new(), Vec::new())
    } else {
        task.counter_predicates(&goal)
    };
    let config = SearchConfig {
        kind: match a.search {
            SearchArg::Astar => SearchKind::Astar,
            SearchArg::Gbfs => SearchKind::Greedy,
            SearchArg::Wastar => SearchKind::WeightedAstar(a.weight),
        },
        heuristic: match a.heuristic {
            HeuristicArg::Lmcut => HeuristicKind::Lmcut,
            HeuristicArg::Opcount => HeuristicKind::Opcount,
            HeuristicArg::LmcutSeq => HeuristicKind::LmcutSeq,
            HeuristicArg::LmcutTransport => HeuristicKind::LmcutTransport,
            HeuristicArg::LmcutSeqTransport => HeuristicKind::LmcutSeqTransport,
            // Auto: the optimal portfolio for A* (below), FF for the others.
            HeuristicArg::Auto if a.search == SearchArg::Astar => HeuristicKind::Lmcut,
            HeuristicArg::Auto => HeuristicKind::Ff,
            HeuristicArg::Hmax => HeuristicKind::Hmax,
            HeuristicArg::Ff => HeuristicKind::Ff,
            HeuristicArg::FfBalanced => HeuristicKind::FfBalanced,
            HeuristicArg::Add => HeuristicKind::Hadd,
        },
        preferred_operators: matches!(
            a.heuristic,
            HeuristicArg::Ff | HeuristicArg::FfBalanced | HeuristicArg::Auto
        ),
        time_limit: a.timeout.map(Duration::from_secs_f64),
        expansion_limit: a.max_expansions,
        memory_limit: a.memory_limit_mb.map(|m| m * 1024 * 1024),
        prune_objects: !a.no_pruning,
        lazy: a.lazy,
        relaxation_ignores: ignores,
        relaxation_spares: spares,
    };
    let portfolio = a.heuristic == HeuristicArg::Auto && a.search == SearchArg::Astar;
    let (outcome, stats) = if portfolio {
        foresight_planner::search::optimal_portfolio(&task, &init, &goal, &config)
    } else {
        search(&task, &init, &goal, &config)
    };
    let optimal = a.search == SearchArg::Astar
        && matches!(
            a.heuristic,
            HeuristicArg::Lmcut
                | HeuristicArg::LmcutSeq
                | HeuristicArg::LmcutTransport
                | HeuristicArg::LmcutSeqTransport
                | HeuristicArg::Opcount
                | HeuristicArg::Hmax
                | HeuristicArg::Auto
        );
    // What the search built of the task's shared structures (the relaxation, successor
    // generator and parameter projection over all operators) is per-environment work, which
    // a sweep's later searches reuse: counted with the index, not the search.
    let shared = task.shared_build_time().as_secs_f64() * 1000.0;
    let search_ms = (stats.micros as f64 / 1000.0 - shared).max(0.0);
    let stats_json = serde_json::json!({
        "expanded": stats.expanded, "generated": stats.generated, "evaluated": stats.evaluated,
        "reopened": stats.reopened, "initial_h": stats.initial_h, "search_ms": search_ms,
        "parse_ms": parsed.as_secs_f64() * 1000.0, "ground_ms": grounded.as_secs_f64() * 1000.0,
        "index_ms": indexed.as_secs_f64() * 1000.0 + shared,
        "operators": task.operators.len(), "atoms": task.atoms.len(),
        "pruned_operators": stats.pruned_operators, "heuristic_work": stats.heuristic_work,
    });
    match outcome {
        SearchOutcome::Solved { plan, cost } => {
            let text =
                foresight_planner::plan::sas_plan(&task, &plan, cost, !problem.minimize_total_cost);
            if let Some(out) = &a.plan_out {
                ensure_parent(out)?;
                foresight_schema::io::write_bytes_atomic(out, text.as_bytes())
                    .map_err(|e| fail(ExitCode::Output, e))?;
            }
            if a.json {
                let steps: Vec<String> = plan
                    .iter()
                    .map(|&o| task.operator_text(&task.operators[o as usize]))
                    .collect();
                let doc = serde_json::json!({"outcome": "solved", "cost": cost, "optimal": optimal, "plan": steps, "stats": stats_json});
                print(&format!("{doc}\n"))
            } else {
                print(&text)
            }
        }
        other => {
            let (code, word, message) = match &other {
                SearchOutcome::Unsolvable => (
                    ExitCode::Unsolvable,
                    "unsolvable",
                    "the problem has no solution".to_string(),
                ),
                SearchOutcome::Timeout => (
                    ExitCode::Timeout,
                    "timeout",
                    "the time limit passed".to_string(),
                ),
                SearchOutcome::LimitReached(why) => (ExitCode::ResourceLimit, "limit", why.clone()),
                SearchOutcome::Solved { .. } => unreachable!("handled above"),
            };
            if a.json {
                print(&format!(
                    "{}\n",
                    serde_json::json!({"outcome": word, "stats": stats_json})
                ))?;
            }
            Err(fail(
                code,
                anyhow!(
                    "{}: {message} ({} states expanded)",
                    a.problem.display(),
                    stats.expanded
                ),
            ))
        }
    }
}

/// `foresight validate`.
pub fn validate(domain: &Path, problem: &Path, plan: &Path) -> Outcome {
    let (d, p) = load(domain, problem)?;
    let steps = foresight_planner::validate::parse_plan(&read(plan)?)
        .map_err(|e| fail(ExitCode::BadInput, anyhow!("{}: {e}", plan.display())))?;
    match foresight_planner::validate::validate(&d, &p, &steps) {
        Ok(cost) => print(&format!("plan valid: {} steps, cost {cost}\n", steps.len())),
        Err(e) => Err(fail(
            ExitCode::InvalidPlan,
            anyhow!("{}: plan invalid: {e}", plan.display()),
        )),
    }
}

/// `foresight pddl`.
pub fn pddl(env: &Environment, state: &State, task_id: &str, out_dir: &Path) -> Outcome {
    let task = env.tasks.get(task_id).ok_or_else(|| {
        fail(
            ExitCode::Usage,
            anyhow!(
                "--task {task_id}: no such task in {} (see `foresight tasks`)",
                env.id
            ),
        )
    })?;
    let problem = foresight_planner::problem::problem_text(env, state, task_id, &task.task.goal);
    std::fs::create_dir_all(out_dir)
        .map_err(|e| fail(ExitCode::Output, anyhow!("{}: {e}", out_dir.display())))?;
    for (name, text) in [
        (
            "domain.pddl",
            foresight_planner::problem::domain_text(env.domain),
        ),
        ("problem.pddl", problem.as_str()),
    ] {
        let path = out_dir.join(name);
        foresight_schema::io::write_bytes_atomic(&path, text.as_bytes())
            .map_err(|e| fail(ExitCode::Output, e))?;
    }
    eprintln!(
        "wrote {}/domain.pddl and problem.pddl for {task_id}",
        out_dir.display()
    );
    Ok(())
}
