//! Anticipatory planning (the paper's Algorithm 1): plan the task myopically, then try
//! augmented tasks τ ∪ p_add — placements of objects found near the robot's path (focused
//! sampling) and the authors' task-type-specific restaurant candidates — keeping the plan
//! that minimises plan cost + V̂_AP(end state). Candidates are filtered by scoring their
//! perturbed end states, all in one batched estimator call; the survivors are planned (all of
//! them, as Algorithm 1 does, or with `max_planned` only the most promising by the score known
//! before planning) and the ends of their plans scored in a second batched call.
use crate::estimate::CostEstimator;
use crate::planning::{Plan, PlanError, Planning};
use foresight_schema::{Atom, Contents, Environment, Goal, ObjectLocation, State, TaskType};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

/// Expansions each augmented task gets by default. On 2 default restaurants the candidates'
/// median was 33 expansions and the 1% over 5,000 took 60% of the planning; on 4 restaurants
/// × 10 tasks this budget halved anticipatory planning against the 2-second limit it
/// replaces, with the same decisions (docs/BENCHMARKS.md).
pub const CANDIDATE_EXPANSIONS: u64 = 2000;

/// Knobs of the anticipatory search (defaults as reference.md).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
// An unknown field is an error, so that a stale worker binary refuses a job it cannot carry
// out instead of dropping a setting.
#[serde(deny_unknown_fields)]
pub struct AnticipatorySettings {
    /// Augmented tasks sampled by focused sampling per task.
    pub samples: usize,
    /// Half-width of the band around the robot's path, in grid cells.
    pub band_cells: f64,
    /// Most task-type-specific candidates per task (restaurant).
    pub max_task_specific: usize,
    /// Most placements one sampled augmentation adds.
    pub max_added: usize,
    /// Expansions allowed for each augmented task (a candidate that needs more is dropped;
    /// see [`Planning::plan_goal_within`]).
    pub candidate_expansions: u64,
    /// Keep a candidate only when its estimated gain also pays for the least its additions
    /// cost (a pick and a place per placement, a refill per water): V̂(perturbed) +
    /// [`least_extra_cost`] < V̂(myopic end). Off: reference.md's filter, V̂(perturbed) <
    /// V̂(myopic end).
    #[serde(default)]
    pub cost_aware_filter: bool,
    /// Most survivors of the filter planned per task: those with the lowest estimated score,
    /// `future_weight` × V̂(perturbed) + [`least_extra_cost`]; `None`: every survivor, as in
    /// reference.md's Algorithm 1. The chosen candidate is nearly always among the first few
    /// (docs/BENCHMARKS.md, "Planned candidates").
    #[serde(default)]
    pub max_planned: Option<usize>,
    /// Weight of V̂ in a plan's score, cost + weight × V̂(end state): 1 in reference.md's
    /// Algorithm 1; the authors' restaurant planner uses 5 (`IMPACT_FACTOR`), so that the
    /// expected cost of the next task stands for several tasks to come.
    #[serde(default = "unit_weight")]
    pub future_weight: f64,
    /// The diner consumes what a service task served before the next task
    /// ([`foresight_world::tasks::consume_served`], as the authors' evaluation does): each
    /// end state is scored as the next task finds it, and the sequence runner
    /// ([`crate::evaluate::run_sequence`]) applies it between the tasks of every approach.
    /// Off: a served cup stays full.
    #[serde(default)]
    pub consume_served: bool,
    /// Seed of the sampling.
    pub seed: u64,
}

fn unit_weight() -> f64 {
    1.0
}

impl Default for AnticipatorySettings {
    fn default() -> Self {
        AnticipatorySettings {
            samples: 200,
            band_cells: 25.0,
            max_task_specific: 50,
            max_added: 2,
            candidate_expansions: CANDIDATE_EXPANSIONS,
            cost_aware_filter: false,
            max_planned: None,
            future_weight: 1.0,
            consume_served: false,
            seed: 0,
        }
    }
}

/// One added predicate of an augmented task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Addition {
    /// Object (index) at container (index).
    At(usize, usize),
    /// Object (index) holds water.
    Water(usize),
}

/// What the anticipatory planner chose.
#[derive(Debug, Clone)]
pub struct Decision {
    /// The chosen plan (the myopic one when no candidate beats it).
    pub plan: Plan,
    /// The myopic plan's cost.
    pub myopic_cost: u64,
    /// V̂ of the chosen plan's end state.
    pub end_estimate: f64,
    /// V̂ of the myopic end state.
    pub myopic_estimate: f64,
    /// The added predicates of the chosen plan (empty: myopic).
    pub added: Vec<Addition>,
    /// Candidate augmentations generated (distinct).
    pub candidates: usize,
    /// Candidates that passed the filter and were planned.
    pub planned: usize,
}

/// Object ids a goal names (variables excluded).
pub fn goal_objects(goal: &Goal, out: &mut BTreeSet<String>) {
    let mut add = |o: &String| {
        if !o.starts_with('?') {
            out.insert(o.clone());
        }
    };
    match goal {
        Goal::Atom(a) => match a {
            Atom::At { object, .. }
            | Atom::Holding { object }
            | Atom::Dirty { object }
            | Atom::FilledWith { object, .. } => add(object),
            Atom::HandFree | Atom::RobotAt { .. } => {}
        },
        Goal::Not(g) => goal_objects(g, out),
        Goal::And(gs) | Goal::Or(gs) => gs.iter().for_each(|g| goal_objects(g, out)),
        Goal::Exists { body, .. } | Goal::Forall { body, .. } => goal_objects(body, out),
    }
}

/// `state` with `added` applied directly (no plan): the perturbed state of the filter.
/// `None` when a placement would exceed a container's capacity.
pub fn perturb(env: &Environment, state: &State, added: &[Addition]) -> Option<State> {
    let mut s = state.clone();
    for a in added {
        match *a {
            Addition::At(o, c) => {
                if s.holding == Some(o) {
                    s.holding = None;
                }
                s.objects[o].location = ObjectLocation::In(c);
                if let Some(cap) = env.containers[c].capacity {
                    if s.load_of(c) > cap as usize {
                        return None;
                    }
                }
            }
            Addition::Water(o) => s.objects[o].filled_with = Some(Contents::Water),
        }
    }
    Some(s)
}

/// The least the additions add to a plan that does them on top of the task: a pick and a
/// place (100 + 100) per placement, a refill from a jar (50) per water. A lower bound only
/// for plans that do the task the same way otherwise, so it is a filter, not a proof.
pub fn least_extra_cost(added: &[Addition]) -> f64 {
    added
        .iter()
        .map(|a| match a {
            Addition::At(..) => 200.0,
            Addition::Water(_) => 50.0,
        })
        .sum()
}

/// The goal of `task_goal` with `added` conjoined.
pub fn augmented_goal(env: &Environment, task_goal: &Goal, added: &[Addition]) -> Goal {
    let mut parts = vec![task_goal.clone()];
    for a in added {
        parts.push(Goal::Atom(match *a {
            Addition::At(o, c) => Atom::At {
                object: env.objects[o].id.clone(),
                container: env.containers[c].id.clone(),
            },
            Addition::Water(o) => Atom::FilledWith {
                object: env.objects[o].id.clone(),
                contents: Contents::Water,
            },
        }));
    }
    Goal::And(parts)
}

/// Containers whose access pose lies within `band_cells` of the robot's grid path.
fn band_containers(
    env: &Environment,
    route: &[foresight_schema::Location],
    band_cells: f64,
) -> Vec<usize> {
    let Ok(grid) = foresight_world::grid::environment_grid(env) else {
        return Vec::new();
    };
    let path = if route.len() >= 2 {
        foresight_world::grid::path_through(env, &grid, route).unwrap_or_default()
    } else {
        route.iter().map(|&l| env.location_position(l)).collect()
    };
    let radius = band_cells * env.grid.cell_size;
    (0..env.containers.len())
        .filter(|&c| {
            let p = env.containers[c].access_pose;
            path.iter()
                .any(|q| ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt() <= radius)
        })
        .collect()
}

/// Candidate augmentations of task `index` whose myopic plan is `myopic` (from `state`).
pub fn candidates(
    env: &Environment,
    index: usize,
    state: &State,
    myopic: &Plan,
    settings: &AnticipatorySettings,
) -> Vec<Vec<Addition>> {
    let task = &env.tasks.tasks[index].task;
    let mut own = BTreeSet::new();
    goal_objects(&task.goal, &mut own);
    let end = &myopic.end;
    let band = band_containers(env, &myopic.route, settings.band_cells);
    let near: Vec<usize> = (0..env.objects.len())
        .filter(|&o| !own.contains(&env.objects[o].id))
        .filter(|&o| matches!(end.objects[o].location, ObjectLocation::In(c) if band.contains(&c)))
        .collect();
    let predicates: Vec<(usize, usize)> = near
        .iter()
        .flat_map(|&o| {
            let here = end.objects[o].location;
            env.objects[o]
                .allowed_containers
                .iter()
                .filter(move |&&c| here != ObjectLocation::In(c))
                .map(move |&c| (o, c))
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(
        settings.seed ^ (index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
    );
    let mut out: BTreeSet<Vec<Addition>> = BTreeSet::new();
    if !predicates.is_empty() {
        for _ in 0..settings.samples {
            let k = rng.random_range(1..=settings.max_added.max(1));
            let mut pick: Vec<Addition> = Vec::new();
            for _ in 0..k {
                let &(o, c) = predicates.choose(&mut rng).expect("non-empty");
                if !pick
                    .iter()
                    .any(|a| matches!(a, Addition::At(x, _) if *x == o))
                {
                    pick.push(Addition::At(o, c));
                }
            }
            pick.sort();
            out.insert(pick);
        }
    }
    // The authors' hand-built restaurant candidates.
    let mut specific: Vec<Vec<Addition>> = Vec::new();
    match env.tasks.tasks[index].task.task_type {
        TaskType::ServeWater | TaskType::ServeCoffee => {
            for (o, obj) in env.objects.iter().enumerate() {
                if obj.attributes.jar && !own.contains(&obj.id) {
                    for &c in &obj.allowed_containers {
                        specific.push(vec![Addition::At(o, c), Addition::Water(o)]);
                    }
                }
            }
        }
        TaskType::ClearSurface => {
            let surface = task
                .id
                .strip_prefix("clear/")
                .and_then(|c| env.container_index(c));
            if let Some(x) = surface {
                let on: Vec<usize> = (0..env.objects.len())
                    .filter(|&o| state.objects[o].location == ObjectLocation::In(x))
                    .collect();
                for _ in 0..settings.max_task_specific {
                    let mut pick = Vec::new();
                    for &o in &on {
                        let others: Vec<usize> = env.objects[o]
                            .allowed_containers
                            .iter()
                            .copied()
                            .filter(|&c| c != x)
                            .collect();
                        if let Some(&c) = others.choose(&mut rng) {
                            pick.push(Addition::At(o, c));
                        }
                    }
                    if !pick.is_empty() {
                        pick.sort();
                        specific.push(pick);
                    }
                }
            }
        }
        _ => {}
    }
    specific.sort();
    specific.dedup();
    specific.shuffle(&mut rng);
    out.extend(specific.into_iter().take(settings.max_task_specific));
    out.into_iter().collect()
}

/// The candidates of `survivors` (index, V̂ of its perturbed state) to plan: the `limit`
/// with the lowest `weight` × V̂ + [`least_extra_cost`] (ties: the earlier), in the order of
/// `survivors`, so that a limit they fit under changes nothing; `None`: all of them.
pub fn most_promising(
    survivors: &[(usize, f64)],
    cands: &[Vec<Addition>],
    weight: f64,
    limit: Option<usize>,
) -> Vec<usize> {
    let mut keep: Vec<usize> = (0..survivors.len()).collect();
    if let Some(limit) = limit.filter(|&l| l < survivors.len()) {
        let score = |k: usize| {
            let (i, v) = survivors[k];
            weight * v + least_extra_cost(&cands[i])
        };
        keep.sort_by(|&a, &b| score(a).total_cmp(&score(b)).then(a.cmp(&b)));
        keep.truncate(limit);
        keep.sort_unstable();
    }
    keep.into_iter().map(|k| survivors[k].0).collect()
}

/// Plans task `index` from `state` anticipatorily with `estimator`.
pub fn plan(
    planning: &mut Planning,
    estimator: &mut dyn CostEstimator,
    state: &State,
    index: usize,
    settings: &AnticipatorySettings,
) -> Result<Decision, PlanError> {
    let myopic = planning.plan_task(state, index)?;
    let cands = candidates(&planning.env, index, state, &myopic, settings);
    let served = planning.env.tasks.tasks[index].task.clone();
    // What the estimator scores: an end state as the next task finds it.
    let as_next_finds = |env: &foresight_schema::Environment, end: &State| {
        let mut s = end.clone();
        if settings.consume_served {
            foresight_world::tasks::consume_served(env, &served, &mut s);
        }
        s
    };
    let perturbed: Vec<(usize, State)> = cands
        .iter()
        .enumerate()
        .filter_map(|(i, add)| perturb(&planning.env, &myopic.end, add).map(|s| (i, s)))
        .collect();
    // Every candidate end state is the myopic one with a little changed.
    let reference = as_next_finds(&planning.env, &myopic.end);
    let mut batch = vec![reference.clone()];
    batch.extend(
        perturbed
            .iter()
            .map(|(_, s)| as_next_finds(&planning.env, s)),
    );
    let scores = estimator.estimate_near(planning, &reference, &batch)?;
    let myopic_estimate = scores[0];
    let survivors: Vec<(usize, f64)> = perturbed
        .iter()
        .zip(&scores[1..])
        .filter(|((i, _), &v)| {
            let extra = match settings.cost_aware_filter {
                true => least_extra_cost(&cands[*i]),
                false => 0.0,
            };
            v + extra < myopic_estimate
        })
        .map(|((i, _), &v)| (*i, v))
        .collect();
    let survivors = most_promising(
        &survivors,
        &cands,
        settings.future_weight,
        settings.max_planned,
    );
    let task_goal = planning.env.tasks.tasks[index].task.goal.clone();
    let task_id = planning.env.tasks.tasks[index].task.id.clone();
    let mut plans = Vec::new();
    for &i in &survivors {
        let goal = augmented_goal(&planning.env, &task_goal, &cands[i]);
        match planning.plan_goal_within(state, &goal, &task_id, settings.candidate_expansions) {
            Ok(p) => plans.push((i, p)),
            // An augmentation may be unreachable or too hard: it is just not a candidate.
            Err(PlanError::Unsolvable { .. } | PlanError::Limit { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    let ends: Vec<State> = plans
        .iter()
        .map(|(_, p)| as_next_finds(&planning.env, &p.end))
        .collect();
    let end_scores = if ends.is_empty() {
        Vec::new()
    } else {
        estimator.estimate_near(planning, &reference, &ends)?
    };
    let w = settings.future_weight;
    let mut best = (myopic.cost as f64 + w * myopic_estimate, None);
    for (k, (_, p)) in plans.iter().enumerate() {
        let total = p.cost as f64 + w * end_scores[k];
        if total < best.0 {
            best = (total, Some(k));
        }
    }
    let planned = plans.len();
    Ok(match best.1 {
        None => Decision {
            myopic_cost: myopic.cost,
            plan: myopic,
            end_estimate: myopic_estimate,
            myopic_estimate,
            added: Vec::new(),
            candidates: cands.len(),
            planned,
        },
        Some(k) => {
            let (i, p) = plans.swap_remove(k);
            Decision {
                myopic_cost: myopic.cost,
                plan: p,
                end_estimate: end_scores[k],
                myopic_estimate,
                added: cands[i].clone(),
                candidates: cands.len(),
                planned,
            }
        }
    })
}
