//! `eval`: flags checked here, the work in foresight-evaluate.
use crate::cli::EvalArgs;
use crate::commands::{fail, ExitCode, Outcome};
use anyhow::anyhow;
use foresight_anticipate::evaluate::{Approach, PrepSchedule, SequenceMix, SequenceSettings};
use foresight_anticipate::{AnticipatorySettings, PrepareSettings};
use foresight_evaluate::{run, EvalError, EvalOptions, Source};
use foresight_schema::Domain;
use std::io::IsTerminal;

/// Runs `foresight eval`.
pub fn eval(a: EvalArgs) -> Outcome {
    let usage = |m: String| fail(ExitCode::Usage, anyhow!(m));
    let domain = match a.domain.as_str() {
        "restaurant" => Domain::Restaurant,
        "home" => Domain::Home,
        d => return Err(usage(format!("--domain {d:?}: restaurant or home"))),
    };
    let approaches = a
        .approaches
        .split(',')
        .map(|s| {
            Approach::parse(s.trim()).ok_or_else(|| {
                let known: Vec<&str> = Approach::ALL.iter().map(|a| a.as_str()).collect();
                usage(format!(
                    "--approaches: unknown {s:?} ({})",
                    known.join(", ")
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let source = match (domain, &a.layouts, &a.procthor) {
        (_, Some(_), Some(_)) => {
            return Err(usage("--layouts and --procthor are exclusive".into()))
        }
        (Domain::Restaurant, Some(l), None) => Source::Layouts(l.clone()),
        (Domain::Restaurant, None, None) => Source::Restaurants,
        (Domain::Home, None, Some(p)) => Source::Procthor(p.clone()),
        (Domain::Home, None, None) => Source::Homes,
        _ => {
            return Err(usage(
                "--layouts is for restaurants, --procthor for homes".into(),
            ))
        }
    };
    if a.sequence_mix == crate::cli::SequenceMixArg::Authors && domain != Domain::Restaurant {
        return Err(usage(
            "--sequence-mix authors is the authors' restaurant evaluation".into(),
        ));
    }
    if !a.timeout.is_finite() || a.timeout <= 0.0 {
        return Err(usage("--timeout must be positive".into()));
    }
    let worker_exe = crate::commands::worker_exe()?;
    let options = EvalOptions {
        domain,
        model: a.model,
        envs: a.envs,
        seq_len: a
            .seq_len
            .unwrap_or(if domain == Domain::Restaurant { 40 } else { 20 }),
        approaches,
        seed: a.seed,
        workers: a.workers,
        source,
        out: a.out.clone(),
        worker_exe: Some(worker_exe),
        sequence: SequenceSettings {
            anticipatory: AnticipatorySettings {
                samples: a.samples,
                candidate_expansions: a.candidate_expansions,
                cost_aware_filter: a.cost_aware_filter,
                max_planned: a.max_planned.map(|n| n as usize),
                future_weight: a.future_weight,
                consume_served: a.consume_served,
                ..Default::default()
            },
            prepare: PrepareSettings {
                steps: a.prep_steps,
                min_gain: a.prep_min_gain,
                max_moved: a.prep_max_moved.map(|n| n as usize),
                fill_and_clean: a.prep_fill_and_clean,
                robot_to_target: a.prep_robot_to_target,
                ..Default::default()
            },
            prep_schedule: match a.prep_schedule {
                crate::cli::PrepScheduleArg::EveryTask => PrepSchedule::EveryTask,
                crate::cli::PrepScheduleArg::BeforeSequence => PrepSchedule::BeforeSequence,
            },
            sequence_mix: match a.sequence_mix {
                crate::cli::SequenceMixArg::Distribution => SequenceMix::Distribution,
                crate::cli::SequenceMixArg::Authors => SequenceMix::Authors,
            },
            initial_jar_full_probability: a.initial_jars_full,
        },
        timeout_s: a.timeout,
        lazy: a.lazy,
        balanced_ff: a.goal_heuristic.map_or(
            foresight_anticipate::evaluate::default_goal_balancing(domain),
            |h| h == crate::cli::EvalHeuristicArg::FfBalanced,
        ),
        closed_form: !a.searched_placements
            && foresight_anticipate::evaluate::default_closed_form(domain),
        relaxation_ignores: if a.full_relaxation {
            Vec::new()
        } else {
            foresight_anticipate::evaluate::default_relaxation_ignores(domain)
        },
        progress: std::io::stderr().is_terminal(),
    };
    let summary = run(&options).map_err(|e| match e {
        EvalError::Input(_) => fail(ExitCode::BadInput, e),
        EvalError::Output { .. } => fail(ExitCode::Output, e),
        EvalError::Workers(_) => fail(ExitCode::Worker, e),
    })?;
    print!("{}", foresight_evaluate::summary::markdown(&summary));
    println!("outputs in {}", a.out.display());
    if summary.failures.is_empty() {
        Ok(())
    } else {
        Err(fail(
            ExitCode::PartialFailure,
            anyhow!(
                "{} environments failed (listed in summary.json)",
                summary.failures.len()
            ),
        ))
    }
}
