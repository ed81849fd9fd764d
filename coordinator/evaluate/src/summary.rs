//! The summary table: average cost per task per approach, the reduction against myopic, 95%
//! confidence intervals, and the learned planner's share of the oracle's reduction.
use crate::{EnvResult, EvalOptions};
use serde::Serialize;
use std::collections::BTreeMap;

/// One approach's row.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ApproachSummary {
    /// Mean plan cost per task execution.
    pub avg_cost_per_task: f64,
    /// 100 · (1 − avg / avg of myopic), when myopic ran.
    pub reduction_vs_myopic_pct: Option<f64>,
    /// 95% confidence interval of the mean (normal approximation).
    pub ci95: [f64; 2],
    /// 95% confidence interval of `reduction_vs_myopic_pct`, paired by environment: each
    /// environment's mean difference to myopic over the same task sequence is one sample
    /// (Student's t), far tighter than comparing the two rows' intervals.
    pub reduction_ci95_pct: Option<[f64; 2]>,
    /// Task executions counted.
    pub executions: usize,
    /// Mean preparation cost per task (idle time; 0 without preparation).
    pub avg_prep_cost_per_task: f64,
    /// Share of preparations that reached the whole annealed placement, percent (approaches
    /// with preparation only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prep_complete_pct: Option<f64>,
    /// Share of preparations declined for too small an estimated gain, percent (approaches
    /// with preparation, when a minimum gain was set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prep_declined_pct: Option<f64>,
    /// Mean planning time per task, milliseconds.
    pub avg_planning_ms: f64,
    /// Mean augmented candidates per task.
    pub avg_candidates: f64,
}

/// The planner configuration of an evaluation ([`foresight_anticipate::evaluate::evaluation_search`]).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PlannerSummary {
    /// The search, e.g. `WeightedAstar(2.0)`.
    pub search: String,
    /// The heuristic, e.g. `Ff` (with preferred operators).
    pub heuristic: String,
    /// The heuristic of goals beyond a task (anticipatory candidates, preparations):
    /// `FfBalanced` or the same as `heuristic`.
    pub goal_heuristic: String,
    /// Time limit per plan, seconds.
    pub timeout_s: f64,
    /// Lazy evaluation.
    pub lazy: bool,
    /// Predicates FF's relaxation leaves out.
    pub relaxation_ignores: Vec<String>,
    /// Whether goals that only place objects were planned in closed form (homes).
    pub closed_form_placements: bool,
    /// Expansions each anticipatory candidate gets (a budget, not time: the same on any
    /// machine).
    pub candidate_expansions: u64,
    /// Whether candidates must also pay for their additions' least cost to be planned.
    pub cost_aware_filter: bool,
    /// Most filter survivors planned per task (`None`: all).
    pub max_planned: Option<usize>,
    /// Expansions a whole preparation goal gets before it goes one object at a time.
    pub whole_goal_expansions: u64,
    /// Estimated gain a preparation needs to be carried out (`None`: any).
    pub prep_min_gain: Option<f64>,
    /// Most objects a preparation may move (`None`: any).
    pub prep_max_moved: Option<usize>,
    /// When the preparation approaches prepare: `every-task` or `before-sequence`.
    pub prep_schedule: String,
    /// How the task sequences were drawn: `distribution` or `authors`.
    pub sequence_mix: String,
    /// Whether preparation's proposals also fill jars and clean dirty items.
    pub prep_fill_and_clean: bool,
    /// Whether a preparation ends with the robot where the annealed state has it.
    pub prep_robot_to_target: bool,
    /// Weight of V̂ in the anticipatory score (cost + weight × V̂).
    pub future_weight: f64,
    /// Probability that a restaurant jar started full of water in the initial states.
    pub initial_jars_full: f64,
    /// Whether what a service task served was consumed before the next task.
    pub consume_served: bool,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// Rows by approach name, in report order.
    pub approaches: BTreeMap<String, ApproachSummary>,
    /// Approach names in report order.
    pub order: Vec<String>,
    /// Domain.
    pub domain: String,
    /// Environments evaluated successfully / requested.
    pub environments: usize,
    /// Environments requested.
    pub environments_requested: usize,
    /// Environments that failed, with why.
    pub failures: Vec<String>,
    /// Tasks per sequence.
    pub seq_len: usize,
    /// Seed.
    pub seed: u64,
    /// How every plan was searched.
    pub planner: PlannerSummary,
    /// The learned anticipatory planner's reduction as a percentage of the oracle's.
    pub learned_share_of_oracle_reduction_pct: Option<f64>,
    /// Learned preparation's reduction (prep-myopic) as a percentage of the oracle's
    /// (oracle-prep-myopic).
    pub learned_prep_share_of_oracle_reduction_pct: Option<f64>,
    /// Mean cost per task index, per approach (the figure's data).
    pub cost_by_index: BTreeMap<String, Vec<f64>>,
}

/// Percentage of the executions with a preparation whose preparation was complete; `None`
/// when none had one.
fn percent_complete(ex: &[&foresight_anticipate::evaluate::Execution]) -> Option<f64> {
    percent_true(ex.iter().filter_map(|e| e.prep_complete))
}

/// Percentage of `flags` that are true; `None` when there are none.
fn percent_true(flags: impl Iterator<Item = bool>) -> Option<f64> {
    let (mut yes, mut all) = (0usize, 0usize);
    for f in flags {
        yes += usize::from(f);
        all += 1;
    }
    (all > 0).then(|| 100.0 * yes as f64 / all as f64)
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom (1.96 beyond 30).
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    T.get(df.wrapping_sub(1)).copied().unwrap_or(1.96)
}

/// Mean of `d` and its 95% t interval (`None` below two samples).
fn mean_t_ci(d: &[f64]) -> Option<(f64, [f64; 2])> {
    if d.len() < 2 {
        return None;
    }
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let half = t975(d.len() - 1) * (var / n).sqrt();
    Some((mean, [mean - half, mean + half]))
}

fn mean_ci(values: &[f64]) -> (f64, [f64; 2]) {
    let n = values.len() as f64;
    if values.is_empty() {
        return (f64::NAN, [f64::NAN, f64::NAN]);
    }
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    let half = 1.96 * (var / n).sqrt();
    (mean, [mean - half, mean + half])
}

/// The summary of the results. Only environments where every approach succeeded count, so
/// that the rows compare the same executions.
pub fn summarise(o: &EvalOptions, results: &[EnvResult]) -> Summary {
    let ok: Vec<&EnvResult> = results.iter().filter(|r| r.executions.is_ok()).collect();
    let failures = results
        .iter()
        .filter_map(|r| {
            r.executions
                .as_ref()
                .err()
                .map(|e| format!("{} ({}): {e}", r.env_index, r.env_id))
        })
        .collect();
    let mut approaches = BTreeMap::new();
    let mut cost_by_index = BTreeMap::new();
    for &a in &o.approaches {
        let ex: Vec<_> = ok
            .iter()
            .flat_map(|r| r.executions.as_ref().expect("ok").iter())
            .filter(|e| e.approach == a)
            .collect();
        let costs: Vec<f64> = ex.iter().map(|e| e.cost as f64).collect();
        let (mean, ci) = mean_ci(&costs);
        let n = ex.len().max(1) as f64;
        approaches.insert(
            a.as_str().to_string(),
            ApproachSummary {
                avg_cost_per_task: mean,
                reduction_vs_myopic_pct: None,
                ci95: ci,
                reduction_ci95_pct: None,
                executions: ex.len(),
                avg_prep_cost_per_task: ex.iter().map(|e| e.prep_cost as f64).sum::<f64>() / n,
                prep_complete_pct: percent_complete(&ex),
                prep_declined_pct: o
                    .sequence
                    .prepare
                    .min_gain
                    .and_then(|_| percent_true(ex.iter().filter_map(|e| e.prep_declined))),
                avg_planning_ms: ex.iter().map(|e| e.planning_ms).sum::<f64>() / n,
                avg_candidates: ex.iter().map(|e| e.candidates as f64).sum::<f64>() / n,
            },
        );
        let by_index: Vec<f64> = (0..o.seq_len)
            .map(|k| {
                let v: Vec<f64> = ex
                    .iter()
                    .filter(|e| e.sequence_index == k)
                    .map(|e| e.cost as f64)
                    .collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            })
            .collect();
        cost_by_index.insert(a.as_str().to_string(), by_index);
    }
    if let Some(m) = approaches.get("myopic").map(|s| s.avg_cost_per_task) {
        for (name, s) in approaches.iter_mut() {
            s.reduction_vs_myopic_pct = Some(100.0 * (1.0 - s.avg_cost_per_task / m));
            let diffs: Vec<f64> = ok
                .iter()
                .filter_map(|r| {
                    let ex = r.executions.as_ref().expect("ok");
                    let cost = |a: &str, k: usize| {
                        ex.iter()
                            .find(|e| e.approach.as_str() == a && e.sequence_index == k)
                            .map(|e| e.cost as f64)
                    };
                    let d: Vec<f64> = (0..o.seq_len)
                        .filter_map(|k| Some(cost(name, k)? - cost("myopic", k)?))
                        .collect();
                    (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
                })
                .collect();
            s.reduction_ci95_pct =
                mean_t_ci(&diffs).map(|(_, [lo, hi])| [-100.0 * hi / m, -100.0 * lo / m]);
        }
    }
    let red = |name: &str| approaches.get(name).and_then(|s| s.reduction_vs_myopic_pct);
    let share = |learned: &str, oracle: &str| match (red(learned), red(oracle)) {
        (Some(l), Some(or)) if or.abs() > 1e-9 => Some(100.0 * l / or),
        _ => None,
    };
    let (share, prep_share) = (
        share("anticipatory", "oracle-anticipatory"),
        share("prep-myopic", "oracle-prep-myopic"),
    );
    Summary {
        order: o
            .approaches
            .iter()
            .map(|a| a.as_str().to_string())
            .collect(),
        approaches,
        domain: o.domain.as_str().to_string(),
        environments: ok.len(),
        environments_requested: o.envs,
        failures,
        seq_len: o.seq_len,
        seed: o.seed,
        planner: {
            let c = foresight_anticipate::evaluate::evaluation_search(o.timeout_s, o.lazy);
            PlannerSummary {
                search: format!("{:?}", c.kind),
                heuristic: format!("{:?}", c.heuristic),
                goal_heuristic: format!(
                    "{:?}",
                    if o.balanced_ff {
                        foresight_planner::heuristics::HeuristicKind::FfBalanced
                    } else {
                        c.heuristic
                    }
                ),
                timeout_s: o.timeout_s,
                lazy: c.lazy,
                relaxation_ignores: o.relaxation_ignores.clone(),
                closed_form_placements: o.closed_form && o.domain == foresight_schema::Domain::Home,
                candidate_expansions: o.sequence.anticipatory.candidate_expansions,
                cost_aware_filter: o.sequence.anticipatory.cost_aware_filter,
                max_planned: o.sequence.anticipatory.max_planned,
                whole_goal_expansions: foresight_anticipate::prepare::WHOLE_GOAL_EXPANSIONS,
                prep_min_gain: o.sequence.prepare.min_gain,
                prep_max_moved: o.sequence.prepare.max_moved,
                prep_schedule: o.sequence.prep_schedule.as_str().to_string(),
                sequence_mix: o.sequence.sequence_mix.as_str().to_string(),
                prep_fill_and_clean: o.sequence.prepare.fill_and_clean,
                prep_robot_to_target: o.sequence.prepare.robot_to_target,
                future_weight: o.sequence.anticipatory.future_weight,
                initial_jars_full: o.sequence.initial_jar_full_probability,
                consume_served: o.sequence.anticipatory.consume_served,
            }
        },
        learned_share_of_oracle_reduction_pct: share,
        learned_prep_share_of_oracle_reduction_pct: prep_share,
        cost_by_index,
    }
}

/// The table in the paper's form, as Markdown.
pub fn markdown(s: &Summary) -> String {
    let mut out = format!(
        "# Evaluation: {} ({} environments × {} tasks, seed {})\n\n\
         | approach | avg cost per task | 95% CI | vs myopic | 95% CI, paired by environment | prep cost per task (complete) | executions |\n\
         |---|---|---|---|---|---|---|\n",
        s.domain, s.environments, s.seq_len, s.seed
    );
    for name in &s.order {
        let a = &s.approaches[name];
        out.push_str(&format!(
            "| {name} | {:.1} | [{:.1}, {:.1}] | {} | {} | {:.1}{} | {} |\n",
            a.avg_cost_per_task,
            a.ci95[0],
            a.ci95[1],
            a.reduction_vs_myopic_pct
                .map_or("-".into(), |r| format!("{:+.2}%", -r)),
            match (name.as_str(), a.reduction_ci95_pct) {
                ("myopic", _) | (_, None) => "-".to_string(),
                (_, Some([lo, hi])) => format!("[{:+.2}%, {:+.2}%]", -hi, -lo),
            },
            a.avg_prep_cost_per_task,
            match (a.prep_complete_pct, a.prep_declined_pct) {
                (Some(p), Some(d)) => format!(" ({p:.0}%; {d:.0}% declined)"),
                (Some(p), None) => format!(" ({p:.0}%)"),
                _ => String::new(),
            },
            a.executions
        ));
    }
    if let Some(share) = s.learned_share_of_oracle_reduction_pct {
        out.push_str(&format!(
            "\nThe learned anticipatory planner achieves {share:.1}% of the oracle's reduction.\n"
        ));
    }
    if let Some(share) = s.learned_prep_share_of_oracle_reduction_pct {
        out.push_str(&format!(
            "\nLearned preparation (prep-myopic) achieves {share:.1}% of the oracle's (oracle-prep-myopic).\n"
        ));
    }
    if !s.failures.is_empty() {
        out.push_str(&format!("\nFailed environments ({}):\n", s.failures.len()));
        for f in &s.failures {
            out.push_str(&format!("- {f}\n"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interval_covers_the_mean() {
        let (m, ci) = mean_ci(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!(ci[0] < m && m < ci[1]);
        let (m, ci) = mean_ci(&[5.0]);
        assert_eq!((m, ci), (5.0, [5.0, 5.0]));
    }

    #[test]
    fn the_paired_interval_uses_students_t() {
        // Differences 1, 2, 3: mean 2, sd 1, t(2) = 4.303: 2 ± 4.303 / sqrt(3).
        let (m, [lo, hi]) = mean_t_ci(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(m, 2.0);
        let half = 4.303 / 3f64.sqrt();
        assert!((lo - (2.0 - half)).abs() < 1e-12 && (hi - (2.0 + half)).abs() < 1e-12);
        assert!(mean_t_ci(&[1.0]).is_none());
        assert_eq!(t975(200), 1.96);
    }
}
