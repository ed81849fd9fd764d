//! Preparation: in idle time, search for a state with a low V̂_AP by simulated annealing
//! (reference.md: each step moves one random movable to a random container, the robot goes
//! there too; T from 1000, × 0.99 per step, floor 1), then plan from the current state to
//! the prepared one (the whole placement goal at once, else one object at a time).
use crate::estimate::CostEstimator;
use crate::planning::{Plan, PlanError, Planning};
use foresight_planner::FastMap;
use foresight_schema::{Atom, Contents, Environment, Goal, Location, ObjectLocation, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Knobs of the annealing (defaults as reference.md).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
// An unknown field is an error, so that a stale worker binary refuses a job it cannot carry
// out instead of dropping a setting.
#[serde(deny_unknown_fields)]
pub struct PrepareSettings {
    /// Annealing steps (the authors: 5,000).
    pub steps: usize,
    /// Initial temperature.
    pub initial_temperature: f64,
    /// Factor applied to the temperature after each step.
    pub cooling: f64,
    /// Lowest temperature.
    pub min_temperature: f64,
    /// Seed of the proposals and acceptances.
    pub seed: u64,
    /// Carry out a preparation only when V̂ of the state its plan reaches is at least this
    /// much below V̂ of the current state (`None`: always, as reference.md). Meant to skip
    /// the "gains" that are the estimator's errors (the annealing keeps the lowest of
    /// thousands of estimates); in our restaurants margins of 1–3 × the model's held-out
    /// error made preparation worse, not better (docs/RESULTS.md).
    #[serde(default)]
    pub min_gain: Option<f64>,
    /// Most objects the prepared state may have elsewhere than the current state (`None`:
    /// any, as reference.md): a trust region around the current state, where the estimator
    /// was trained. In our restaurants radii of 1–10 objects did not make preparation pay
    /// (docs/RESULTS.md).
    #[serde(default)]
    pub max_moved: Option<usize>,
    /// Proposals also fill a jar they move with water and clean a dirty washable item they
    /// move (emptied), as the authors' annealing does (`change_state`: `fill_up_jar_n_place`,
    /// `place_n__clean_object`), so a prepared state may have full jars and clean dishes;
    /// the plan to it then fills and washes too. Off: reference.md's proposals, moves only.
    #[serde(default)]
    pub fill_and_clean: bool,
    /// The plan to a prepared state ends with the robot where that state has it (the state
    /// the estimator scored: the last proposal's container), not wherever the last
    /// placement left it. Only after a plan that reaches every placement. Off: as before.
    #[serde(default)]
    pub robot_to_target: bool,
}

impl Default for PrepareSettings {
    fn default() -> Self {
        PrepareSettings {
            steps: 5000,
            initial_temperature: 1000.0,
            cooling: 0.99,
            min_temperature: 1.0,
            seed: 0,
            min_gain: None,
            max_moved: None,
            fill_and_clean: false,
            robot_to_target: false,
        }
    }
}

/// A prepared state and the plan that reaches it.
#[derive(Debug, Clone)]
pub struct Preparation {
    /// The best state the annealing found.
    pub target: State,
    /// V̂ of the starting state.
    pub start_estimate: f64,
    /// V̂ of the target.
    pub target_estimate: f64,
    /// The plan from the current state to the target's placements (idle-time cost).
    pub plan: Plan,
    /// Proposals accepted.
    pub accepted: usize,
    /// Proposals scored by the estimator (the rest were full containers or states scored
    /// before in this annealing run).
    pub estimated: usize,
    /// Whether the plan reaches every placement of the target (else a prefix of them: the
    /// planner could not finish the rest within its limits).
    pub complete: bool,
    /// Whether the preparation was declined ([`PrepareSettings::min_gain`]): then `plan` is
    /// empty and the robot stays in the current state (`complete` still says whether the
    /// declined plan reached every placement).
    pub declined: bool,
}

/// Expansions the whole placement conjunction gets before [`plan_to_placements`] goes one
/// object at a time (a home with forty objects to rearrange under capacities can take the
/// whole planner limit and more as one goal). Expansions, not time, so that the prepared
/// plan is the same on any machine. Measured (docs/BENCHMARKS.md, `examples/prep_plans.rs`):
/// restaurant preparations needed 0-152 expansions as one goal (80 of 80 solved); in
/// ProcTHOR houses one goal of 17 or more placements failed within 2,000 expansions every
/// time (about 1.5 s each, half of a home preparation) while one object at a time took
/// 0.03-0.5 s; the one goals that were solved needed 5-1,384 expansions.
pub const WHOLE_GOAL_EXPANSIONS: u64 = 1_000;

/// What `target` asks of each object that `state` does not have yet, in object order: its
/// placement, water in it, clean (the last two only where [`PrepareSettings::fill_and_clean`]
/// proposed them). Objects that already agree are left out.
fn changed_objects(env: &Environment, state: &State, target: &State) -> Vec<Vec<Goal>> {
    env.objects
        .iter()
        .zip(state.objects.iter().zip(&target.objects))
        .filter_map(|(o, (now, want))| {
            let mut parts = service_atoms(o, now, want);
            // Filling or washing takes an object away, so its placement is asked for too.
            if let ObjectLocation::In(c) = want.location {
                if now.location != want.location || !parts.is_empty() {
                    parts.insert(
                        0,
                        Goal::Atom(Atom::At {
                            object: o.id.clone(),
                            container: env.containers[c].id.clone(),
                        }),
                    );
                }
            }
            (!parts.is_empty()).then_some(parts)
        })
        .collect()
}

/// The water and cleanliness `want` has and `now` lacks, as goal atoms.
fn service_atoms(
    o: &foresight_schema::MovableObject,
    now: &foresight_schema::ObjectState,
    want: &foresight_schema::ObjectState,
) -> Vec<Goal> {
    let mut parts = Vec::new();
    let water = Some(Contents::Water);
    if want.filled_with == water && now.filled_with != water {
        parts.push(Goal::Atom(Atom::FilledWith {
            object: o.id.clone(),
            contents: Contents::Water,
        }));
    }
    if now.dirty && !want.dirty {
        parts.push(Goal::Not(Box::new(Goal::Atom(Atom::Dirty {
            object: o.id.clone(),
        }))));
    }
    parts
}

/// The goal of a preparation from `state`: [`placement_goal`] of `target`, plus the water
/// and cleanliness `target` has and `state` lacks.
pub fn preparation_goal(env: &Environment, state: &State, target: &State) -> Goal {
    let Goal::And(mut parts) = placement_goal(env, target) else {
        unreachable!("placement_goal is a conjunction")
    };
    for (o, (now, want)) in env
        .objects
        .iter()
        .zip(state.objects.iter().zip(&target.objects))
    {
        parts.extend(service_atoms(o, now, want));
    }
    Goal::And(parts)
}

/// `s` after a proposal that moved object `o`, as [`PrepareSettings::fill_and_clean`] has
/// it: a jar is cleaned and filled with water (when it holds nothing else), a dirty washable
/// item is emptied and cleaned.
fn filled_and_cleaned(env: &Environment, mut s: State, o: usize) -> State {
    let a = &env.objects[o].attributes;
    let x = &mut s.objects[o];
    if a.jar && a.fillable && x.filled_with.is_none_or(|c| c == Contents::Water) {
        x.filled_with = Some(Contents::Water);
        x.dirty = false;
    } else if a.washable && x.dirty {
        x.dirty = false;
        x.filled_with = None;
    }
    s
}

/// Plans from `state` to `target`'s placements with the hand free: the whole conjunction
/// within [`WHOLE_GOAL_EXPANSIONS`]; failing that, one more object at a time (each step keeps the
/// objects placed so far), stopping at the first step the planner cannot finish. Returns the
/// plan and whether it reaches every placement.
pub fn plan_to_placements(
    planning: &mut Planning,
    state: &State,
    target: &State,
) -> Result<(Plan, bool), PlanError> {
    let goal = preparation_goal(&planning.env, state, target);
    match planning.plan_goal_within(state, &goal, "prepare", WHOLE_GOAL_EXPANSIONS) {
        Ok(plan) => return Ok((plan, true)),
        Err(PlanError::Limit { .. }) => {}
        Err(e) => return Err(e),
    }
    plan_one_object_at_a_time(planning, state, target)
}

/// Plans from `state` to `target`'s placements one more object at a time (each step keeps the
/// objects placed so far, with the hand free), stopping at the first step the planner cannot
/// finish. Returns the plan and whether it reaches every placement.
pub fn plan_one_object_at_a_time(
    planning: &mut Planning,
    state: &State,
    target: &State,
) -> Result<(Plan, bool), PlanError> {
    let changed = changed_objects(&planning.env, state, target);
    let mut plan = Plan::empty_at(state);
    for k in 1..=changed.len() {
        let mut parts: Vec<Goal> = changed[..k].concat();
        parts.push(Goal::Atom(Atom::HandFree));
        match planning.plan_goal(
            &plan.end,
            &Goal::And(parts),
            "prepare (one object at a time)",
        ) {
            Ok(step) => append(&mut plan, step),
            // A step the planner cannot finish, or one that the earlier steps' choices made
            // impossible under capacities: keep the prefix reached.
            Err(PlanError::Limit { .. } | PlanError::Unsolvable { .. }) => {
                return Ok((plan, false))
            }
            Err(e) => return Err(e),
        }
    }
    Ok((plan, true))
}

/// `plan` followed by `step` (planned from `plan`'s end).
fn append(plan: &mut Plan, step: Plan) {
    plan.ops.extend(&step.ops);
    plan.cost += step.cost;
    plan.route.extend(step.route.iter().skip(1));
    plan.expanded += step.expanded;
    plan.end = step.end;
}

/// The state after moving object `o` to container `c` with the robot (hand freed if it
/// held `o`); `None` when `c` is full.
fn moved(env: &Environment, s: &State, o: usize, c: usize) -> Option<State> {
    if let Some(cap) = env.containers[c].capacity {
        if s.objects[o].location != ObjectLocation::In(c) && s.load_of(c) >= cap as usize {
            return None;
        }
    }
    let mut n = s.clone();
    n.objects[o].location = ObjectLocation::In(c);
    if n.holding == Some(o) {
        n.holding = None;
    }
    n.robot = Location::Container(c);
    Some(n)
}

/// Objects whose location differs between `a` and `b`.
fn moved_count(a: &State, b: &State) -> usize {
    a.objects
        .iter()
        .zip(&b.objects)
        .filter(|(x, y)| x.location != y.location)
        .count()
}

/// The goal "every object where `target` has it, hand free".
pub fn placement_goal(env: &Environment, target: &State) -> Goal {
    let mut parts: Vec<Goal> = env
        .objects
        .iter()
        .zip(&target.objects)
        .filter_map(|(o, s)| match s.location {
            ObjectLocation::In(c) => Some(Goal::Atom(Atom::At {
                object: o.id.clone(),
                container: env.containers[c].id.clone(),
            })),
            ObjectLocation::Held => None,
        })
        .collect();
    parts.push(Goal::Atom(Atom::HandFree));
    Goal::And(parts)
}

/// Anneals from `state` on `estimator` and plans the way to the best state found.
pub fn prepare(
    planning: &mut Planning,
    estimator: &mut dyn CostEstimator,
    state: &State,
    settings: &PrepareSettings,
) -> Result<Preparation, PlanError> {
    let env = planning.env.clone();
    let movable: Vec<usize> = (0..env.objects.len())
        .filter(|&o| !env.objects[o].allowed_containers.is_empty())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let start_estimate = estimator.estimate(planning, std::slice::from_ref(state))?[0];
    let (mut current, mut energy) = (state.clone(), start_estimate);
    let (mut best, mut best_energy) = (state.clone(), start_estimate);
    let mut temperature = settings.initial_temperature;
    let mut accepted = 0;
    // Once the temperature is low, the annealing mostly proposes moves it rejected before
    // from the same state; the estimator is deterministic, so a state is scored once.
    // (Only looked up, never iterated: the hasher cannot change a result. SipHash was 5%
    // of home preparation.)
    let mut scored: FastMap<State, f64> = FastMap::default();
    scored.insert(state.clone(), start_estimate);
    for _ in 0..settings.steps {
        if movable.is_empty() {
            break;
        }
        let o = movable[rng.random_range(0..movable.len())];
        let allowed = &env.objects[o].allowed_containers;
        let c = allowed[rng.random_range(0..allowed.len())];
        let draw: f64 = rng.random();
        let next = moved(&env, &current, o, c)
            .map(|n| match settings.fill_and_clean {
                true => filled_and_cleaned(&env, n, o),
                false => n,
            })
            .filter(|n| {
                settings
                    .max_moved
                    .is_none_or(|most| moved_count(state, n) <= most)
            });
        if let Some(next) = next {
            let e = match scored.get(&next) {
                Some(&e) => e,
                None => {
                    let e =
                        estimator.estimate_near(planning, &current, std::slice::from_ref(&next))?
                            [0];
                    scored.insert(next.clone(), e);
                    e
                }
            };
            let delta = e - energy;
            if delta < 0.0 || draw < (-delta / temperature).exp() {
                current = next;
                energy = e;
                accepted += 1;
                if energy < best_energy {
                    best = current.clone();
                    best_energy = energy;
                }
            }
        }
        temperature = (temperature * settings.cooling).max(settings.min_temperature);
    }
    let (mut plan, complete) = plan_to_placements(planning, state, &best)?;
    if settings.robot_to_target && complete && plan.end.robot != best.robot {
        let to = env.location_id(best.robot).to_string();
        let goal = Goal::And(vec![
            Goal::Atom(Atom::RobotAt { location: to }),
            Goal::Atom(Atom::HandFree),
        ]);
        let step = planning.plan_goal(&plan.end, &goal, "prepare (robot to its place)")?;
        append(&mut plan, step);
    }
    let mut declined = false;
    if let Some(margin) = settings.min_gain {
        // The plan may end with the robot at the last object it moved, not where the
        // annealed state put it (unless `robot_to_target`), and may stop short of it:
        // judge the state it actually reaches.
        let reached = match scored.get(&plan.end) {
            Some(&e) => e,
            None => estimator.estimate_near(planning, state, std::slice::from_ref(&plan.end))?[0],
        };
        if reached > start_estimate - margin {
            declined = true;
            plan = Plan {
                expanded: plan.expanded,
                ..Plan::empty_at(state)
            };
        }
    }
    Ok(Preparation {
        target: best,
        start_estimate,
        target_estimate: best_energy,
        plan,
        accepted,
        estimated: scored.len() - 1,
        complete,
        declined,
    })
}
