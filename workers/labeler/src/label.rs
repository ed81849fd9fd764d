//! Labelling a job's states: every task of the distribution planned from every state.
use crate::job::{EnvSpec, Job, JobFailure, JobResult, PlannerSettings, StatePolicy, StateSpec};
use foresight_anticipate::evaluate;
use foresight_anticipate::prepare::{prepare, PrepareSettings};
use foresight_anticipate::{Learned, Placements, Planning};
use foresight_gnn::Estimator;
use foresight_planner::ground::GoalSpec;
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{
    optimal_portfolio, satisficing, Outcome, SearchConfig, SearchKind, SearchStats,
};
use foresight_planner::world::EnvPlanner;
use foresight_schema::{
    anticipatory_label, Domain, Environment, Record, RecordId, State, TaskLabel,
};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::{home, load_environment, procthor, scene_graph, states};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The search configuration for planner settings, and whether to run the optimal portfolio.
pub fn search_config(p: &PlannerSettings) -> (SearchConfig, bool) {
    let kind = match p.search.as_str() {
        "wastar" => SearchKind::WeightedAstar(p.weight),
        "gbfs" => SearchKind::Greedy,
        _ => SearchKind::Astar,
    };
    let heuristic = match p.heuristic.as_str() {
        "hmax" => HeuristicKind::Hmax,
        "ff" => HeuristicKind::Ff,
        "ff-balanced" => HeuristicKind::FfBalanced,
        "add" => HeuristicKind::Hadd,
        "lmcut-seq" => HeuristicKind::LmcutSeq,
        "lmcut-transport" => HeuristicKind::LmcutTransport,
        "lmcut-seq-transport" => HeuristicKind::LmcutSeqTransport,
        "opcount" => HeuristicKind::Opcount,
        "auto" if kind != SearchKind::Astar => HeuristicKind::Ff,
        _ => HeuristicKind::Lmcut,
    };
    let config = SearchConfig {
        kind,
        heuristic,
        preferred_operators: matches!(p.heuristic.as_str(), "ff" | "ff-balanced" | "auto")
            && kind != SearchKind::Astar,
        time_limit: Some(Duration::from_secs_f64(p.timeout_s)),
        expansion_limit: p.max_expansions,
        memory_limit: None,
        prune_objects: p.prune_objects,
        lazy: p.lazy,
        relaxation_ignores: Vec::new(),
        relaxation_spares: Vec::new(),
    };
    (config, p.heuristic == "auto" && kind == SearchKind::Astar)
}

/// Builds or reads the environment a spec names; the message names the file when one is read.
pub fn load(spec: &EnvSpec) -> Result<Environment, String> {
    let result = match spec {
        EnvSpec::Restaurant {
            seed,
            serving_tables,
            copies,
            extra_categories,
            layouts,
        } => {
            let settings = RestaurantSettings {
                serving_tables: *serving_tables,
                copies: *copies,
                extra_categories: *extra_categories,
            };
            match layouts {
                Some(path) => restaurant::load_layouts(path).and_then(|l| {
                    let shown = path.to_string_lossy();
                    restaurant::generate(
                        *seed,
                        settings,
                        LayoutSource::File {
                            path: &shown,
                            layouts: &l,
                        },
                    )
                }),
                None => restaurant::generate(*seed, settings, LayoutSource::Procedural),
            }
        }
        EnvSpec::Home { seed, rooms } => {
            home::generate(*seed, home::HomeSettings { rooms: *rooms })
        }
        EnvSpec::File { path } => load_environment(path),
        EnvSpec::Procthor {
            path,
            index,
            task_seed,
        } => procthor::import(path, *index, *task_seed).map(|(env, _)| env),
    };
    result.map_err(|e| e.to_string())
}

/// One environment ready to plan in: grounded once, goals compiled once.
struct Prepared {
    spec: EnvSpec,
    env: Environment,
    planner: EnvPlanner,
    goals: Vec<GoalSpec>,
    probabilities: Vec<f64>,
    /// The environment as preparation plans in it (made on the first job that prepares).
    preparing: Option<Planning>,
    /// The closed-form placements of a home (`None` elsewhere).
    placements: Option<Placements>,
}

impl Prepared {
    fn new(spec: &EnvSpec, domain: Domain) -> Result<Self, String> {
        let env = load(spec)?;
        if env.domain != domain {
            return Err(format!(
                "environment {} is a {} but the sweep's domain is {}",
                env.id,
                env.domain.as_str(),
                domain.as_str()
            ));
        }
        if env.tasks.tasks.is_empty() {
            return Err(format!("environment {} has no tasks", env.id));
        }
        let mut planner = EnvPlanner::new(&env).map_err(|e| e.to_string())?;
        let goals = env
            .tasks
            .tasks
            .iter()
            .map(|t| planner.goal(&env, &t.task.goal))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        let probabilities = (0..env.tasks.tasks.len())
            .map(|i| env.tasks.probability(i))
            .collect();
        Ok(Self {
            spec: spec.clone(),
            planner,
            goals,
            probabilities,
            preparing: None,
            placements: (env.domain == Domain::Home).then(|| Placements::new(&env)),
            env,
        })
    }

    /// Plans task `index` from `bits`: in closed form when `closed` (the world state `bits`
    /// stands for, and its objects by container) is given and the task is a home placement
    /// from it, else by search under `config` (the optimal portfolio when `portfolio`).
    fn plan(
        &mut self,
        closed: Option<(&State, &[Vec<usize>])>,
        bits: &foresight_planner::ground::State,
        index: usize,
        config: &SearchConfig,
        portfolio: bool,
    ) -> (Outcome, SearchStats) {
        if let (Some((state, at)), Some(placements)) = (closed, &self.placements) {
            let grounded =
                placements.grounded_plan(&self.env, &mut self.planner, state, at, bits, index);
            if let Some((cost, plan)) = grounded {
                return (Outcome::Solved { plan, cost }, SearchStats::default());
            }
        }
        let goal = &self.goals[index];
        if portfolio {
            optimal_portfolio(&self.planner.task, bits, goal, config)
        } else {
            satisficing(&self.planner.task, bits, goal, config)
        }
    }

    /// The environment set up as evaluation plans preparations (weighted A* + FF, the
    /// domain's relaxation, homes' placements in closed form), so that prepared states are
    /// those evaluation reaches.
    fn preparing(&mut self, timeout_s: f64) -> Result<&mut Planning, String> {
        if self.preparing.is_none() {
            let config = SearchConfig {
                relaxation_ignores: evaluate::default_relaxation_ignores(self.env.domain),
                ..evaluate::evaluation_search(timeout_s, false)
            };
            let planning = Planning::new(self.env.clone(), config, false)
                .map_err(|e| e.to_string())?
                .closed_form_placements(evaluate::default_closed_form(self.env.domain));
            self.preparing = Some(planning);
        }
        Ok(self.preparing.as_mut().expect("set above"))
    }
}

/// Loads the model a preparation anneals on and checks it estimates `domain`; the error
/// names the directory.
pub fn preparation_model(dir: &Path, domain: Domain) -> Result<Estimator, String> {
    let model = Estimator::load(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let trained_on = model.spec().features.domain;
    if trained_on != domain {
        return Err(format!(
            "{}: the model estimates {} states, the sweep labels {} states",
            dir.display(),
            trained_on.as_str(),
            domain.as_str()
        ));
    }
    Ok(model)
}

/// Labels jobs, keeping the last environment grounded for the next job in it (and the last
/// preparation model loaded).
#[derive(Default)]
pub struct Labeler {
    prepared: Option<Prepared>,
    model: Option<(PathBuf, Estimator)>,
}

impl Labeler {
    /// A labeler with nothing loaded.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes the job's environment (and preparation model) the loaded ones, keeping those
    /// already loaded; the error is why the whole job fails.
    fn load_for(&mut self, job: &Job) -> Result<(), String> {
        if self.prepared.as_ref().is_none_or(|p| p.spec != job.env) {
            self.prepared = None; // a failed load leaves nothing stale behind
            self.prepared = Some(Prepared::new(&job.env, job.domain)?);
        }
        if let Some(prep) = &job.prepare {
            let loaded = |(dir, m): &(PathBuf, Estimator)| {
                *dir == prep.model && m.spec().weights_sha256 == prep.weights_sha256
            };
            if !self.model.as_ref().is_some_and(loaded) {
                self.model = None; // likewise
                let model = preparation_model(&prep.model, job.domain)?;
                let found = &model.spec().weights_sha256;
                if *found != prep.weights_sha256 {
                    return Err(format!(
                        "{}: the weights changed since the sweep read its configuration \
                         (SHA-256 {found}, expected {})",
                        prep.model.display(),
                        prep.weights_sha256
                    ));
                }
                self.model = Some((prep.model.clone(), model));
            }
        }
        Ok(())
    }

    /// Runs a job: every state of it labelled, or a failure saying why not.
    pub fn run(&mut self, job: &Job) -> JobResult {
        let start = Instant::now();
        let mut result = JobResult {
            index: job.index,
            environment: None,
            records: Vec::new(),
            failures: Vec::new(),
            micros: 0,
        };
        if let Err(reason) = self.load_for(job) {
            result.failures.push(JobFailure {
                state_id: None,
                task_id: None,
                reason,
            });
            result.micros = start.elapsed().as_micros() as u64;
            return result;
        }
        let prepared = self.prepared.as_mut().expect("prepared above");
        result.environment = Some(prepared.env.clone());
        let model = job
            .prepare
            .as_ref()
            .and(self.model.as_ref().map(|(_, m)| m));
        for spec in &job.states {
            match label_state(prepared, model, job, spec) {
                Ok(record) => result.records.push(record),
                Err(failure) => result.failures.push(failure),
            }
        }
        result.micros = start.elapsed().as_micros() as u64;
        result
    }
}

/// The state a spec names under a policy.
pub fn sample_state(
    env: &Environment,
    policy: StatePolicy,
    spec: &StateSpec,
) -> Result<State, String> {
    if policy == StatePolicy::HomeThenRandom && spec.state_id == 0 {
        if let Some(s) = states::initial_state(env) {
            return Ok(s);
        }
    }
    states::random_state(env, spec.seed).map_err(|e| e.to_string())
}

/// The state a myopic robot leaves after k tasks drawn from P(τ), k uniform in
/// 0..=`job.sequence_tasks`, both seeded by the state's seed: states like those a robot meets
/// while it works (the estimator is queried on such states during evaluation; uniformly
/// random states alone are far worse than them, docs/RESULTS.md). With `job.consume_served`,
/// what each service task served is consumed before the next
/// ([`foresight_world::tasks::consume_served`]). The error names the task that failed.
fn after_myopic_tasks(
    p: &mut Prepared,
    state: &State,
    spec: &StateSpec,
    job: &Job,
    config: &SearchConfig,
    portfolio: bool,
) -> Result<State, (String, String)> {
    use rand::Rng;
    let mut rng = foresight_world::rng::derived_rng(spec.seed, &["sequence"]);
    let tasks = rng.random_range(0..=job.sequence_tasks);
    let closed_form = job.planner.closed_form && p.placements.is_some();
    let mut bits = p.planner.search_state(&p.env, state);
    for _ in 0..tasks {
        let task = foresight_anticipate::evaluate::draw_task(&p.probabilities, rng.random());
        let known = closed_form.then(|| {
            let s = p.planner.decode(&p.env, &bits);
            let at = p.placements.as_ref().map(|pl| pl.objects_at(&s));
            (s, at.unwrap_or_default())
        });
        let closed = known.as_ref().map(|(s, at)| (s, at.as_slice()));
        let (outcome, _) = p.plan(closed, &bits, task, config, portfolio);
        let id = p.env.tasks.tasks[task].task.id.clone();
        match outcome {
            Outcome::Solved { plan, .. } => {
                bits = p.planner.apply(&bits, &plan);
                if job.consume_served {
                    let mut s = p.planner.decode(&p.env, &bits);
                    let served = &p.env.tasks.tasks[task].task;
                    if foresight_world::tasks::consume_served(&p.env, served, &mut s) > 0 {
                        bits = p.planner.search_state(&p.env, &s);
                    }
                }
            }
            other => return Err((id, format!("sequence task not solved: {other:?}"))),
        }
    }
    Ok(p.planner.decode(&p.env, &bits))
}

/// `state` prepared as evaluation prepares (annealing on `model`, then the plan to the
/// placements found): the state the plan reaches. Seeded by the state's seed; a fresh
/// estimator per state, so nothing carries over from the worker's earlier jobs.
fn prepared_state(
    p: &mut Prepared,
    model: &Estimator,
    state: &State,
    steps: u32,
    spec: &StateSpec,
    timeout_s: f64,
) -> Result<State, String> {
    use rand::RngCore;
    let settings = PrepareSettings {
        steps: steps as usize,
        seed: foresight_world::rng::derived_rng(spec.seed, &["prepare"]).next_u64(),
        ..Default::default()
    };
    let planning = p.preparing(timeout_s)?;
    let mut learned = Learned::new(model.clone());
    let preparation = prepare(planning, &mut learned, state, &settings)
        .map_err(|e| format!("preparation: {e}"))?;
    Ok(preparation.plan.end)
}

fn label_state(
    p: &mut Prepared,
    model: Option<&Estimator>,
    job: &Job,
    spec: &StateSpec,
) -> Result<Record, JobFailure> {
    let failure = |task_id: Option<String>, reason: String| JobFailure {
        state_id: Some(spec.state_id),
        task_id,
        reason,
    };
    let (config, portfolio) = search_config(&job.planner);
    let mut state = sample_state(&p.env, job.policy, spec).map_err(|r| failure(None, r))?;
    if job.sequence_tasks > 0 {
        state = after_myopic_tasks(p, &state, spec, job, &config, portfolio)
            .map_err(|(task, r)| failure(Some(task), r))?;
    }
    if let (Some(prep), Some(model)) = (&job.prepare, model) {
        state = prepared_state(p, model, &state, prep.steps, spec, job.planner.timeout_s)
            .map_err(|r| failure(None, r))?;
    }
    let init = p.planner.search_state(&p.env, &state);
    let at = match (&p.placements, job.planner.closed_form) {
        (Some(placements), true) => Some(placements.objects_at(&state)),
        _ => None,
    };
    let mut tasks = Vec::with_capacity(p.goals.len());
    for i in 0..p.goals.len() {
        let closed = at.as_ref().map(|at| (&state, at.as_slice()));
        let (outcome, stats) = p.plan(closed, &init, i, &config, portfolio);
        let task_id = &p.env.tasks.tasks[i].task.id;
        match outcome {
            Outcome::Solved { plan, cost } => tasks.push(TaskLabel {
                task_id: task_id.clone(),
                probability: p.probabilities[i],
                cost,
                plan: plan
                    .iter()
                    .map(|&o| {
                        p.planner
                            .task
                            .operator_text(&p.planner.task.operators[o as usize])
                    })
                    .collect(),
                expanded: stats.expanded,
                generated: stats.generated,
            }),
            Outcome::Unsolvable => {
                return Err(failure(Some(task_id.clone()), "unsolvable".into()));
            }
            Outcome::Timeout => {
                return Err(failure(
                    Some(task_id.clone()),
                    format!("planner timeout ({} s)", job.planner.timeout_s),
                ));
            }
            Outcome::LimitReached(what) => {
                return Err(failure(
                    Some(task_id.clone()),
                    format!("planner limit: {what}"),
                ));
            }
        }
    }
    Ok(Record {
        id: RecordId {
            sweep_id: job.sweep_id.clone(),
            env_id: p.env.id.clone(),
            env_index: job.env_index,
            state_id: spec.state_id,
            state_seed: spec.seed,
        },
        label: anticipatory_label(&tasks),
        tasks,
        scene_graph: scene_graph::scene_graph(&p.env, &state),
        state,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::job::PrepareSpec;

    fn job(env: EnvSpec, states: u32) -> Job {
        Job {
            index: 0,
            sweep_id: "test".into(),
            env_index: 0,
            domain: Domain::Restaurant,
            env,
            states: (0..states)
                .map(|i| StateSpec {
                    state_id: i,
                    seed: 100 + i as u64,
                })
                .collect(),
            policy: StatePolicy::Random,
            sequence_tasks: 0,
            consume_served: false,
            prepare: None,
            planner: PlannerSettings::default(),
        }
    }

    fn restaurant(seed: u64) -> EnvSpec {
        EnvSpec::Restaurant {
            seed,
            serving_tables: 3,
            copies: 1,
            extra_categories: 0,
            layouts: None,
        }
    }

    #[test]
    fn every_task_is_labelled_and_the_label_is_their_weighted_mean() {
        let r = Labeler::new().run(&job(restaurant(1), 2));
        assert!(r.failures.is_empty(), "{:?}", r.failures);
        let env = r.environment.unwrap();
        assert_eq!(r.records.len(), 2);
        for rec in &r.records {
            assert_eq!(rec.tasks.len(), env.tasks.tasks.len());
            let p: f64 = rec.tasks.iter().map(|t| t.probability).sum();
            assert!((p - 1.0).abs() < 1e-9);
            let mean: f64 = rec
                .tasks
                .iter()
                .map(|t| t.probability * t.cost as f64)
                .sum();
            assert_eq!(rec.label, mean);
            assert!(rec.label > 0.0);
            assert!(rec.tasks.iter().all(|t| t.cost == 0 || !t.plan.is_empty()));
        }
    }

    /// A home job of `states` sequence states (each after up to 6 myopic tasks).
    fn home_job(states: u32, planner: PlannerSettings) -> Job {
        let mut j = job(
            EnvSpec::Home {
                seed: 5,
                rooms: Some(3),
            },
            states,
        );
        j.domain = Domain::Home;
        j.sequence_tasks = 6;
        j.planner = planner;
        j
    }

    #[test]
    fn closed_form_home_labels_are_the_optimal_ones() {
        let optimal = PlannerSettings {
            search: "astar".into(),
            heuristic: "auto".into(),
            ..PlannerSettings::default()
        };
        let closed = PlannerSettings {
            closed_form: true,
            ..PlannerSettings::default()
        };
        let searched = Labeler::new().run(&home_job(3, optimal));
        let formed = Labeler::new().run(&home_job(3, closed));
        let weighted = Labeler::new().run(&home_job(3, PlannerSettings::default()));
        for r in [&searched, &formed, &weighted] {
            assert!(r.failures.is_empty(), "{:?}", r.failures);
            assert_eq!(r.records.len(), 3);
        }
        let mut placed = 0;
        for ((a, b), c) in searched
            .records
            .iter()
            .zip(&formed.records)
            .zip(&weighted.records)
        {
            // The same sequence states (optimal myopic plans either way), the same costs.
            assert_eq!(a.state, b.state);
            let costs = |r: &Record| r.tasks.iter().map(|t| t.cost).collect::<Vec<_>>();
            assert_eq!(costs(a), costs(b));
            assert_eq!(a.label, b.label);
            // No search ran for a closed-form label; its plan is a plan of that cost.
            for t in &b.tasks {
                assert_eq!((t.expanded, t.generated), (0, 0), "{}", t.task_id);
                assert_eq!(t.plan.is_empty(), t.cost == 0, "{}", t.task_id);
                placed += usize::from(t.cost > 0);
            }
            // Weighted A* labels, from its own sequence states, are never below the optimum
            // from those states; here the closed form is checked against itself on them.
            let spec = EnvSpec::Home {
                seed: 5,
                rooms: Some(3),
            };
            let mut p = Prepared::new(&spec, Domain::Home).unwrap();
            let bits = p.planner.search_state(&p.env, &c.state);
            let at = p.placements.as_ref().unwrap().objects_at(&c.state);
            for (i, t) in c.tasks.iter().enumerate() {
                let config = search_config(&PlannerSettings::default()).0;
                let (outcome, _) = p.plan(Some((&c.state, &at)), &bits, i, &config, false);
                let Outcome::Solved { cost, .. } = outcome else {
                    panic!("{outcome:?}")
                };
                assert!(cost <= t.cost, "{}: {cost} > {}", t.task_id, t.cost);
            }
        }
        assert!(placed > 20, "{placed} placements");
    }

    #[test]
    fn the_same_job_gives_the_same_records_on_a_fresh_or_warm_labeler() {
        let mut warm = Labeler::new();
        let a = warm.run(&job(restaurant(2), 1));
        let b = warm.run(&job(restaurant(2), 1));
        let c = Labeler::new().run(&job(restaurant(2), 1));
        assert_eq!(a.records, b.records);
        assert_eq!(a.records, c.records);
    }

    #[test]
    fn a_bad_environment_file_fails_the_job_with_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("broken.json");
        std::fs::write(&path, "{ not json").unwrap();
        let r = Labeler::new().run(&job(EnvSpec::File { path }, 1));
        assert!(r.records.is_empty());
        assert_eq!(r.failures.len(), 1);
        assert!(
            r.failures[0].reason.contains("broken.json"),
            "{}",
            r.failures[0].reason
        );
    }

    #[test]
    fn a_planner_limit_fails_the_state_not_the_job() {
        let mut j = job(restaurant(3), 2);
        j.planner.max_expansions = Some(0);
        let r = Labeler::new().run(&j);
        assert!(r.records.is_empty() || r.failures.len() < 2);
        assert!(!r.failures.is_empty());
        assert!(r
            .failures
            .iter()
            .all(|f| f.state_id.is_some() && f.task_id.is_some()));
    }

    #[test]
    fn home_then_random_starts_from_the_tidy_state() {
        let mut j = job(restaurant(4), 1);
        j.policy = StatePolicy::HomeThenRandom;
        let r = Labeler::new().run(&j);
        let env = r.environment.unwrap();
        assert_eq!(r.records[0].state, states::initial_state(&env).unwrap());
    }

    #[test]
    fn sequence_states_are_reproducible_and_better_than_random_ones() {
        let random = Labeler::new().run(&job(restaurant(1), 6));
        let mut j = job(restaurant(1), 6);
        j.sequence_tasks = 20;
        let a = Labeler::new().run(&j);
        let b = Labeler::new().run(&j);
        assert!(a.failures.is_empty(), "{:?}", a.failures);
        assert_eq!(a.records, b.records);
        let env = a.environment.clone().unwrap();
        let moved = a
            .records
            .iter()
            .filter(|r| r.state != states::random_state(&env, r.id.state_seed).unwrap())
            .count();
        assert!(
            moved >= 4,
            "{moved} of 6 states moved on from the random one"
        );
        let mean = |r: &JobResult| r.records.iter().map(|x| x.label).sum::<f64>() / 6.0;
        assert!(
            mean(&a) < mean(&random),
            "sequence {} vs random {}",
            mean(&a),
            mean(&random)
        );
    }

    /// Sequence states where the diner consumes what was served hold fewer filled cups than
    /// those where served cups stay full, from the same random states and task draws.
    #[test]
    fn consumed_service_leaves_fewer_filled_items_in_sequence_states() {
        let mut kept = job(restaurant(1), 6);
        kept.sequence_tasks = 20;
        let mut consumed = kept.clone();
        consumed.consume_served = true;
        let (a, b) = (Labeler::new().run(&kept), Labeler::new().run(&consumed));
        assert!(a.failures.is_empty() && b.failures.is_empty());
        let filled = |r: &JobResult| {
            r.records
                .iter()
                .flat_map(|x| x.state.objects.iter())
                .filter(|o| o.filled_with.is_some())
                .count()
        };
        assert!(
            filled(&b) < filled(&a),
            "consumed {} vs kept {}",
            filled(&b),
            filled(&a)
        );
    }

    /// A restaurant model with random weights, written to `dir`.
    fn random_restaurant_model(dir: &Path) -> Estimator {
        let layout = foresight_gnn::FeatureLayout {
            embedding_dim: 16,
            attribute_names: scene_graph::RESTAURANT_ATTRIBUTES
                .iter()
                .map(|s| s.to_string())
                .collect(),
        };
        Estimator::write_random(
            dir,
            Domain::Restaurant,
            layout,
            scene_graph::vocabulary(),
            vec![32, 16, 8],
            7,
        )
        .unwrap()
    }

    #[test]
    fn prepared_states_are_what_preparation_reaches_and_do_not_depend_on_earlier_jobs() {
        let dir = tempfile::tempdir().unwrap();
        let model = random_restaurant_model(dir.path());
        let plain = Labeler::new().run(&job(restaurant(5), 3));
        let mut j = job(restaurant(5), 3);
        j.prepare = Some(PrepareSpec {
            model: dir.path().to_path_buf(),
            steps: 300,
            weights_sha256: model.spec().weights_sha256.clone(),
        });
        let a = Labeler::new().run(&j);
        assert!(a.failures.is_empty(), "{:?}", a.failures);
        assert_eq!(a.records.len(), 3);
        // A labeler that has prepared other states of another environment first.
        let mut warm = Labeler::new();
        let mut other = j.clone();
        other.env = restaurant(6);
        warm.run(&other);
        assert_eq!(warm.run(&j).records, a.records);
        let mut p = Prepared::new(&j.env, Domain::Restaurant).unwrap();
        let mut moved = 0;
        for ((rec, before), spec) in a.records.iter().zip(&plain.records).zip(&j.states) {
            let expected = prepared_state(&mut p, &model, &before.state, 300, spec, 10.0).unwrap();
            assert_eq!(rec.state, expected);
            moved += usize::from(rec.state != before.state);
            // The label is the prepared state's own.
            assert_eq!(
                rec.scene_graph,
                scene_graph::scene_graph(&p.env, &rec.state)
            );
        }
        assert!(
            moved >= 2,
            "{moved} of 3 states prepared away from the sampled one"
        );
    }

    #[test]
    fn a_missing_or_foreign_preparation_model_fails_the_job_with_its_name() {
        let mut j = job(restaurant(5), 1);
        j.prepare = Some(PrepareSpec {
            model: "/no/such/model".into(),
            steps: 10,
            weights_sha256: String::new(),
        });
        let r = Labeler::new().run(&j);
        assert!(r.records.is_empty());
        assert!(
            r.failures[0].reason.contains("/no/such/model"),
            "{:?}",
            r.failures
        );
        let dir = tempfile::tempdir().unwrap();
        random_restaurant_model(dir.path());
        // Weights other than those the sweep saw when it read its configuration.
        j.prepare = Some(PrepareSpec {
            model: dir.path().to_path_buf(),
            steps: 10,
            weights_sha256: "0".repeat(64),
        });
        let r = Labeler::new().run(&j);
        assert!(r.records.is_empty());
        assert!(
            r.failures[0].reason.contains("weights changed"),
            "{:?}",
            r.failures
        );
        let e = preparation_model(dir.path(), Domain::Home).unwrap_err();
        assert!(e.contains("estimates restaurant states"), "{e}");
    }
}
