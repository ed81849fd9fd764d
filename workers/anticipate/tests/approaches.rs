//! The planning approaches on generated restaurants: anticipatory plans still do the task and
//! never score worse than the myopic plan under their own estimator; with the oracle that
//! means a lower true cost-now + expected-next; preparation lowers the estimate and its plan
//! reaches the prepared placements.
use foresight_anticipate::anticipatory::{self, augmented_goal, goal_objects, perturb, Addition};
use foresight_anticipate::prepare::{placement_goal, preparation_goal, prepare};
use foresight_anticipate::{
    AnticipatorySettings, CostEstimator, Oracle, PlanError, Planning, PrepareSettings,
};
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{SearchConfig, SearchKind};
use foresight_schema::{Contents, Environment, MovableObject, ObjectLocation, ObjectState, State};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::{goal, states};
use std::collections::BTreeSet;

fn planning(seed: u64) -> Planning {
    let env = restaurant::generate(
        seed,
        RestaurantSettings::default(),
        LayoutSource::Procedural,
    )
    .unwrap();
    let config = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        time_limit: Some(std::time::Duration::from_secs(10)),
        memory_limit: Some(1 << 30),
        ..Default::default()
    };
    Planning::new(env, config, false).unwrap()
}

/// A cheap synthetic estimator: 100 per object away from its home container.
struct AwayFromHome;

impl CostEstimator for AwayFromHome {
    fn name(&self) -> &str {
        "away-from-home"
    }
    fn estimate(&mut self, p: &mut Planning, states: &[State]) -> Result<Vec<f64>, PlanError> {
        Ok(states
            .iter()
            .map(|s| {
                hundred_per_object(&p.env, s, |o, st| {
                    o.home.is_some_and(|h| st.location != ObjectLocation::In(h))
                })
            })
            .collect())
    }
}

/// 100 for each object of `s` for which `counts` holds: the synthetic estimators' energy.
fn hundred_per_object(
    env: &Environment,
    s: &State,
    counts: impl Fn(&MovableObject, &ObjectState) -> bool,
) -> f64 {
    env.objects
        .iter()
        .zip(&s.objects)
        .filter(|(o, st)| counts(o, st))
        .count() as f64
        * 100.0
}

#[test]
fn anticipatory_plans_do_the_task_and_beat_myopic_on_their_objective() {
    let mut p = planning(5);
    let state = states::random_state(&p.env, 9).unwrap();
    let settings = AnticipatorySettings {
        samples: 60,
        ..Default::default()
    };
    let mut improved = 0;
    for index in (0..p.tasks()).step_by(7) {
        let d = anticipatory::plan(&mut p, &mut AwayFromHome, &state, index, &settings).unwrap();
        let task = &p.env.tasks.tasks[index].task;
        assert!(goal::holds(&p.env, &d.plan.end, &task.goal), "{}", task.id);
        d.plan.end.validate(&p.env).unwrap();
        let chosen = d.plan.cost as f64 + d.end_estimate;
        let myopic = d.myopic_cost as f64 + d.myopic_estimate;
        assert!(chosen <= myopic, "{}: {chosen} > {myopic}", task.id);
        // The estimate of the end state is the estimator's on that state.
        let again = AwayFromHome
            .estimate(&mut p, std::slice::from_ref(&d.plan.end))
            .unwrap()[0];
        assert_eq!(again, d.end_estimate);
        if !d.added.is_empty() {
            improved += 1;
            assert!(chosen < myopic);
        }
        assert!(d.planned <= d.candidates);
    }
    assert!(improved > 0, "some task gained from anticipation");
    // Deterministic for a seed.
    let a = anticipatory::plan(&mut p, &mut AwayFromHome, &state, 3, &settings).unwrap();
    let b = anticipatory::plan(&mut p, &mut AwayFromHome, &state, 3, &settings).unwrap();
    assert_eq!((a.plan.ops, a.added), (b.plan.ops, b.added));
}

/// A future weight scales V̂ in the objective: each decision beats the myopic plan on
/// cost + w × V̂, and a heavier weight takes more candidates, trading cost now for V̂ later.
#[test]
fn the_future_weight_scales_the_estimate_in_the_objective() {
    let mut p = planning(5);
    let state = states::random_state(&p.env, 9).unwrap();
    let mut taken = Vec::new();
    for w in [1.0, 5.0] {
        let settings = AnticipatorySettings {
            samples: 60,
            future_weight: w,
            ..Default::default()
        };
        let mut count = 0;
        for index in (0..p.tasks()).step_by(7) {
            let d =
                anticipatory::plan(&mut p, &mut AwayFromHome, &state, index, &settings).unwrap();
            let chosen = d.plan.cost as f64 + w * d.end_estimate;
            let myopic = d.myopic_cost as f64 + w * d.myopic_estimate;
            assert!(chosen <= myopic, "w {w}: {chosen} > {myopic}");
            count += usize::from(!d.added.is_empty());
        }
        taken.push(count);
    }
    assert!(
        taken[1] > taken[0],
        "candidates taken at w = 1 and 5: {taken:?}"
    );
}

/// The cost-aware filter plans only candidates whose estimated gain pays for their
/// additions' pick and place: [`AwayFromHome`] gains at most 100 per added placement, never
/// the 200 it costs, so nothing is planned and every decision is myopic, where reference.md's
/// filter plans some candidates from the same samples.
#[test]
fn the_cost_aware_filter_plans_only_candidates_that_could_pay() {
    let mut p = planning(5);
    let state = states::random_state(&p.env, 9).unwrap();
    let plain = AnticipatorySettings {
        samples: 60,
        ..Default::default()
    };
    let aware = AnticipatorySettings {
        cost_aware_filter: true,
        ..plain.clone()
    };
    let mut planned_plain = 0;
    for index in (0..p.tasks()).step_by(7) {
        let a = anticipatory::plan(&mut p, &mut AwayFromHome, &state, index, &plain).unwrap();
        let b = anticipatory::plan(&mut p, &mut AwayFromHome, &state, index, &aware).unwrap();
        planned_plain += a.planned;
        assert_eq!(b.candidates, a.candidates, "the same samples");
        assert_eq!(b.planned, 0);
        assert!(b.added.is_empty());
        assert_eq!(b.plan.cost, b.myopic_cost);
    }
    assert!(planned_plain > 0);
    assert_eq!(
        anticipatory::least_extra_cost(&[Addition::At(0, 1), Addition::Water(0)]),
        250.0
    );
}

/// A cap on planned survivors plans at most that many; one they fit under decides exactly as
/// planning them all, from the same candidates.
#[test]
fn a_cap_on_planned_candidates_plans_at_most_that_many() {
    let mut p = planning(5);
    let state = states::random_state(&p.env, 9).unwrap();
    let all = AnticipatorySettings {
        samples: 60,
        ..Default::default()
    };
    let capped = |k| AnticipatorySettings {
        max_planned: Some(k),
        ..all.clone()
    };
    let mut capped_below = 0;
    for index in (0..p.tasks()).step_by(7) {
        let a = anticipatory::plan(&mut p, &mut AwayFromHome, &state, index, &all).unwrap();
        let b = anticipatory::plan(&mut p, &mut AwayFromHome, &state, index, &capped(2)).unwrap();
        assert_eq!(b.candidates, a.candidates, "the same samples");
        assert!(b.planned <= 2 && b.planned <= a.planned);
        // The cap only removes candidates: the myopic plan or a planned one, never dearer
        // than the myopic plan under the estimator.
        assert!(b.plan.cost as f64 + b.end_estimate <= b.myopic_cost as f64 + b.myopic_estimate);
        capped_below += usize::from(a.planned > 2);
        let c = anticipatory::plan(
            &mut p,
            &mut AwayFromHome,
            &state,
            index,
            &capped(a.candidates.max(1)),
        )
        .unwrap();
        assert_eq!(
            (c.planned, &c.added, c.plan.cost),
            (a.planned, &a.added, a.plan.cost)
        );
    }
    assert!(capped_below > 0, "the cap of 2 bound somewhere");
}

#[test]
fn the_most_promising_survivors_are_the_lowest_scores_in_their_order() {
    let cands = vec![
        vec![Addition::At(0, 1)],
        vec![Addition::Water(2)],
        vec![Addition::At(0, 1), Addition::At(3, 4)],
        vec![Addition::At(5, 6)],
    ];
    // Scores with weight 1: 300 + 200, 400 + 50, 10 + 400, 250 + 200.
    let survivors = [(0, 300.0), (1, 400.0), (2, 10.0), (3, 250.0)];
    let pick = |limit| anticipatory::most_promising(&survivors, &cands, 1.0, limit);
    assert_eq!(pick(None), vec![0, 1, 2, 3]);
    assert_eq!(pick(Some(4)), vec![0, 1, 2, 3]);
    // 410 first, then 450 twice: the earlier survivor of the tie.
    assert_eq!(pick(Some(2)), vec![1, 2]);
    assert_eq!(pick(Some(3)), vec![1, 2, 3]);
    // The weight scales V-hat, not the additions' cost: at 0.1, 40 + 50 ranks first.
    assert_eq!(
        anticipatory::most_promising(&survivors, &cands, 0.1, Some(1)),
        vec![1]
    );
    assert_eq!(
        anticipatory::most_promising(&[(0, 100.0), (3, 100.0)], &cands, 1.0, Some(1)),
        vec![0],
        "ties: the earlier"
    );
}

#[test]
fn the_oracle_lowers_the_true_cost_now_plus_expected_next() {
    let mut p = planning(8);
    let state = states::random_state(&p.env, 2).unwrap();
    let settings = AnticipatorySettings {
        samples: 12,
        max_task_specific: 6,
        ..Default::default()
    };
    // A service task (10× weight), where anticipation matters most.
    let index = (0..p.tasks())
        .find(|&i| p.env.tasks.tasks[i].task.id.starts_with("serve-water"))
        .unwrap();
    let d = anticipatory::plan(&mut p, &mut Oracle::default(), &state, index, &settings).unwrap();
    let myopic = p.plan_task(&state, index).unwrap();
    let exact_myopic = myopic.cost as f64 + p.exact_value(&myopic.end).unwrap();
    let exact_chosen = d.plan.cost as f64 + p.exact_value(&d.plan.end).unwrap();
    assert!(
        exact_chosen <= exact_myopic + 1e-9,
        "{exact_chosen} > {exact_myopic}"
    );
    assert_eq!(d.myopic_estimate, p.exact_value(&myopic.end).unwrap());
}

#[test]
fn preparation_lowers_the_estimate_and_reaches_its_placements() {
    let mut p = planning(11);
    let state = states::random_state(&p.env, 4).unwrap();
    let settings = PrepareSettings {
        steps: 400,
        ..Default::default()
    };
    let prep = prepare(&mut p, &mut AwayFromHome, &state, &settings).unwrap();
    assert!(prep.target_estimate <= prep.start_estimate);
    assert!(prep.accepted > 0);
    let goal = placement_goal(&p.env, &prep.target);
    assert!(goal::holds(&p.env, &prep.plan.end, &goal));
    prep.target.validate(&p.env).unwrap();
}

/// A synthetic estimator that wants jars full and washable items clean: 100 per jar without
/// water and per dirty item.
struct Unserviced;

impl CostEstimator for Unserviced {
    fn name(&self) -> &str {
        "unserviced"
    }
    fn estimate(&mut self, p: &mut Planning, states: &[State]) -> Result<Vec<f64>, PlanError> {
        Ok(states.iter().map(|s| unserviced_cost(&p.env, s)).collect())
    }
}

/// [`Unserviced`]'s estimate of `s`.
fn unserviced_cost(env: &Environment, s: &State) -> f64 {
    hundred_per_object(env, s, |o, st| {
        (o.attributes.jar && st.filled_with != Some(Contents::Water)) || st.dirty
    })
}

/// With `fill_and_clean` the annealing's proposals fill jars and clean dishes, and the plan
/// to the prepared state does it (it reaches the whole preparation goal); without it a
/// preparation only moves things, so no estimator can make it fill or clean.
#[test]
fn preparation_fills_and_cleans_only_when_told() {
    let mut p = planning(11);
    let state = states::random_state(&p.env, 4).unwrap();
    let env = p.env.clone();
    let unserviced = |s: &State| unserviced_cost(&env, s);
    assert!(
        unserviced(&state) > 0.0,
        "seed 4 has a dirty item or an empty jar"
    );
    for fill_and_clean in [false, true] {
        let settings = PrepareSettings {
            steps: 400,
            fill_and_clean,
            ..Default::default()
        };
        let prep = prepare(&mut p, &mut Unserviced, &state, &settings).unwrap();
        prep.target.validate(&p.env).unwrap();
        let services = |s: &State| {
            s.objects
                .iter()
                .map(|o| (o.dirty, o.filled_with))
                .collect::<Vec<_>>()
        };
        if fill_and_clean {
            assert_eq!(
                prep.target_estimate, 0.0,
                "every jar filled, every item clean"
            );
            assert!(prep.complete);
            let goal = preparation_goal(&p.env, &state, &prep.target);
            assert!(goal::holds(&p.env, &prep.plan.end, &goal));
            assert_eq!(unserviced(&prep.plan.end), 0.0);
            assert!(prep.plan.cost > 0);
        } else {
            assert_eq!(services(&prep.target), services(&state));
            assert_eq!(services(&prep.plan.end), services(&state));
        }
    }
}

/// A minimum gain declines exactly the preparations whose reached state the estimator does
/// not put that much below the current one; the others are carried out unchanged.
#[test]
fn preparation_is_declined_below_its_minimum_gain() {
    let mut p = planning(11);
    let state = states::random_state(&p.env, 4).unwrap();
    let settings = |min_gain| PrepareSettings {
        steps: 400,
        min_gain,
        ..Default::default()
    };
    let always = prepare(&mut p, &mut AwayFromHome, &state, &settings(None)).unwrap();
    assert!(!always.declined);
    let reached = AwayFromHome
        .estimate(&mut p, std::slice::from_ref(&always.plan.end))
        .unwrap()[0];
    let gain = always.start_estimate - reached;
    assert!(gain > 0.0, "preparing a random state gains something");
    let enough = prepare(&mut p, &mut AwayFromHome, &state, &settings(Some(gain))).unwrap();
    assert!(!enough.declined);
    assert_eq!(
        (&enough.plan.ops, &enough.target),
        (&always.plan.ops, &always.target)
    );
    let more = prepare(
        &mut p,
        &mut AwayFromHome,
        &state,
        &settings(Some(gain + 1.0)),
    )
    .unwrap();
    assert!(more.declined);
    assert_eq!(more.target, always.target, "the annealing is the same");
    assert!(more.plan.ops.is_empty());
    assert_eq!((more.plan.cost, &more.plan.end), (0, &state));
}

/// A trust region: the prepared state has at most `max_moved` objects elsewhere than the
/// current state, and still gains; without it the same annealing moves more.
#[test]
fn preparation_moves_at_most_max_moved_objects() {
    let mut p = planning(11);
    let state = states::random_state(&p.env, 4).unwrap();
    let moved = |a: &State, b: &State| {
        a.objects
            .iter()
            .zip(&b.objects)
            .filter(|(x, y)| x.location != y.location)
            .count()
    };
    let free = prepare(
        &mut p,
        &mut AwayFromHome,
        &state,
        &PrepareSettings {
            steps: 400,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(moved(&state, &free.target) > 2);
    for most in [1, 2] {
        let settings = PrepareSettings {
            steps: 400,
            max_moved: Some(most),
            ..Default::default()
        };
        let prep = prepare(&mut p, &mut AwayFromHome, &state, &settings).unwrap();
        assert!(moved(&state, &prep.target) <= most);
        assert!(moved(&state, &prep.plan.end) <= most);
        assert!(
            prep.target_estimate < prep.start_estimate,
            "{most}: nothing gained"
        );
    }
}

/// Records every state it is asked to score (then scores it like [`AwayFromHome`]).
#[derive(Default)]
struct Recording {
    seen: Vec<State>,
}

impl CostEstimator for Recording {
    fn name(&self) -> &str {
        "recording"
    }
    fn estimate(&mut self, p: &mut Planning, states: &[State]) -> Result<Vec<f64>, PlanError> {
        self.seen.extend_from_slice(states);
        AwayFromHome.estimate(p, states)
    }
}

/// Annealing scores each distinct state once: the late, cold steps mostly re-propose moves
/// rejected before, and those reuse the first estimate (the same preparation as scoring
/// them again, since the estimator is deterministic).
#[test]
fn preparation_scores_each_state_once() {
    let mut p = planning(11);
    let state = states::random_state(&p.env, 4).unwrap();
    let settings = PrepareSettings {
        steps: 3000,
        ..Default::default()
    };
    let mut recording = Recording::default();
    let prep = prepare(&mut p, &mut recording, &state, &settings).unwrap();
    let distinct: std::collections::HashSet<&State> = recording.seen.iter().collect();
    assert_eq!(
        distinct.len(),
        recording.seen.len(),
        "a state was scored twice"
    );
    assert_eq!(recording.seen.len(), prep.estimated + 1);
    assert!(
        prep.estimated < settings.steps / 2,
        "{} of {} proposals scored",
        prep.estimated,
        settings.steps
    );
    // The same annealing with a fresh estimator gives the same preparation.
    let again = prepare(&mut p, &mut AwayFromHome, &state, &settings).unwrap();
    assert_eq!(
        (again.target, again.accepted, again.plan.ops),
        (prep.target, prep.accepted, prep.plan.ops)
    );
}

/// When the whole placement goal is beyond the planner's limits, preparation places one
/// object at a time and still reaches every placement.
#[test]
fn placements_beyond_one_search_are_reached_one_object_at_a_time() {
    let env = planning(12).env.clone();
    let config = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        preferred_operators: true,
        expansion_limit: Some(60),
        ..Default::default()
    };
    let mut p = Planning::new(env, config, false).unwrap();
    let state = states::random_state(&p.env, 5).unwrap();
    let tidy = states::initial_state(&p.env).unwrap();
    let whole = placement_goal(&p.env, &tidy);
    assert!(
        matches!(
            p.plan_goal(&state, &whole, "tidy"),
            Err(PlanError::Limit { .. })
        ),
        "the whole goal should need more than 60 expansions"
    );
    let (plan, complete) =
        foresight_anticipate::prepare::plan_to_placements(&mut p, &state, &tidy).unwrap();
    assert!(complete);
    assert!(goal::holds(&p.env, &plan.end, &whole));
    assert!(plan.cost > 0 && plan.route[0] == state.robot);
}

#[test]
fn augmentations_perturb_and_extend_goals() {
    let p = planning(5);
    let env = &p.env;
    let state = states::random_state(env, 1).unwrap();
    let o = 0;
    let c = env.objects[o].allowed_containers[0];
    let s = perturb(env, &state, &[Addition::At(o, c)]).unwrap();
    assert_eq!(s.objects[o].location, ObjectLocation::In(c));
    let task = &env.tasks.tasks[0].task;
    let g = augmented_goal(env, &task.goal, &[Addition::At(o, c)]);
    let mut names = BTreeSet::new();
    goal_objects(&g, &mut names);
    assert!(names.contains(&env.objects[o].id));
    let mut own = BTreeSet::new();
    goal_objects(&task.goal, &mut own);
    assert!(own.is_subset(&names));
    assert!(names.iter().all(|n| !n.starts_with('?')));
}

#[test]
fn sequences_run_every_approach_from_the_same_start() {
    use foresight_anticipate::evaluate::{run_sequence, task_sequence, Approach, SequenceSettings};
    let mut p = planning(13);
    let state = states::random_state(&p.env, 3).unwrap();
    let tasks = task_sequence(&p, 4, 21);
    assert_eq!(tasks, task_sequence(&p, 4, 21), "sequences are seeded");
    let settings = SequenceSettings {
        anticipatory: AnticipatorySettings {
            samples: 20,
            ..Default::default()
        },
        prepare: PrepareSettings {
            steps: 100,
            ..Default::default()
        },
        ..Default::default()
    };
    for a in [
        Approach::Myopic,
        Approach::Anticipatory,
        Approach::PrepMyopic,
        Approach::PrepAnticipatory,
    ] {
        let mut est = AwayFromHome;
        let ex = run_sequence(&mut p, Some(&mut est), a, &state, &tasks, &settings).unwrap();
        assert_eq!(ex.len(), 4);
        for (k, e) in ex.iter().enumerate() {
            assert_eq!(e.sequence_index, k);
            assert_eq!(e.task_id, p.env.tasks.tasks[tasks[k]].task.id);
        }
        let prep: u64 = ex.iter().map(|e| e.prep_cost).sum();
        if matches!(a, Approach::PrepMyopic | Approach::PrepAnticipatory) {
            assert!(prep > 0, "{a:?}: preparing a random state moves something");
            // A small restaurant's placements are planned whole within the limit.
            assert!(ex.iter().all(|e| e.prep_complete == Some(true)), "{a:?}");
        } else {
            assert_eq!(prep, 0, "{a:?}");
            assert!(ex.iter().all(|e| e.prep_complete.is_none()), "{a:?}");
        }
    }
    // The learned approaches need an estimator.
    assert!(run_sequence(
        &mut p,
        None,
        Approach::Anticipatory,
        &state,
        &tasks,
        &settings
    )
    .is_err());
}

/// With every preparation declined, preparing before myopic planning is myopic planning.
#[test]
fn declined_preparations_leave_the_sequence_to_myopic_planning() {
    use foresight_anticipate::evaluate::{run_sequence, task_sequence, Approach, SequenceSettings};
    let mut p = planning(13);
    let state = states::random_state(&p.env, 3).unwrap();
    let tasks = task_sequence(&p, 4, 21);
    let settings = SequenceSettings {
        prepare: PrepareSettings {
            steps: 100,
            min_gain: Some(1e9),
            ..Default::default()
        },
        ..Default::default()
    };
    let run = |p: &mut Planning, a| {
        run_sequence(p, Some(&mut AwayFromHome), a, &state, &tasks, &settings).unwrap()
    };
    let myopic = run(&mut p, Approach::Myopic);
    let prepared = run(&mut p, Approach::PrepMyopic);
    assert!(prepared
        .iter()
        .all(|e| e.prep_declined == Some(true) && e.prep_cost == 0));
    assert!(myopic.iter().all(|e| e.prep_declined.is_none()));
    let costs = |ex: &[foresight_anticipate::evaluate::Execution]| {
        ex.iter().map(|e| e.cost).collect::<Vec<_>>()
    };
    assert_eq!(costs(&prepared), costs(&myopic));
}

/// Preparing once before the sequence (the authors' evaluation) is the first task's
/// preparation of the every-task schedule, then myopic planning from where that task left
/// the world, with no preparation after it.
#[test]
fn a_preparation_before_the_sequence_comes_once_then_myopic_planning() {
    use foresight_anticipate::evaluate::{
        run_sequence, task_sequence, Approach, PrepSchedule, SequenceSettings,
    };
    let mut p = planning(13);
    let state = states::random_state(&p.env, 3).unwrap();
    let tasks = task_sequence(&p, 4, 21);
    let every = SequenceSettings {
        prepare: PrepareSettings {
            steps: 400,
            seed: 5,
            ..Default::default()
        },
        ..Default::default()
    };
    let once = SequenceSettings {
        prep_schedule: PrepSchedule::BeforeSequence,
        ..every.clone()
    };
    let run = |p: &mut Planning, a, s: &SequenceSettings, from: &State, tasks: &[usize]| {
        run_sequence(p, Some(&mut AwayFromHome), a, from, tasks, s).unwrap()
    };
    let each = run(&mut p, Approach::PrepMyopic, &every, &state, &tasks);
    let first = run(&mut p, Approach::PrepMyopic, &once, &state, &tasks);
    assert!(each.iter().all(|e| e.prep_complete.is_some()));
    assert_eq!(
        (first[0].cost, first[0].prep_cost),
        (each[0].cost, each[0].prep_cost)
    );
    assert!(first[0].prep_cost > 0, "a random state gets rearranged");
    assert!(first[1..]
        .iter()
        .all(|e| e.prep_cost == 0 && e.prep_complete.is_none() && e.prep_declined.is_none()));
    // The rest is myopic planning from the end of the first task's plan.
    let prep = prepare(&mut p, &mut AwayFromHome, &state, &every.prepare).unwrap();
    assert_eq!(prep.plan.cost, first[0].prep_cost);
    let after_first = p.plan_task(&prep.plan.end, tasks[0]).unwrap();
    let rest = run(
        &mut p,
        Approach::Myopic,
        &every,
        &after_first.end,
        &tasks[1..],
    );
    let costs = |ex: &[foresight_anticipate::evaluate::Execution]| {
        ex.iter().map(|e| e.cost).collect::<Vec<_>>()
    };
    assert_eq!(costs(&first[1..]), costs(&rest));
}

/// The authors' sequences: blocks of 40 with their counts per kind of task, the kinds drawn
/// without replacement never repeated within a block, the same blocks for the same seed.
#[test]
fn the_authors_sequence_mix_keeps_its_counts_per_block() {
    use foresight_anticipate::evaluate::{task_sequence_mixed, SequenceMix};
    use foresight_schema::TaskType;
    let p = planning(13);
    let seq = task_sequence_mixed(&p, 80, 4, SequenceMix::Authors).unwrap();
    assert_eq!(
        seq,
        task_sequence_mixed(&p, 80, 4, SequenceMix::Authors).unwrap()
    );
    assert_ne!(
        seq,
        task_sequence_mixed(&p, 80, 5, SequenceMix::Authors).unwrap()
    );
    let kind = |i: usize| p.env.tasks.tasks[i].task.task_type;
    for block in seq.chunks(40) {
        let count =
            |types: &[TaskType]| block.iter().filter(|&&i| types.contains(&kind(i))).count();
        assert_eq!(count(&[TaskType::ServeWater, TaskType::ServeCoffee]), 20);
        assert_eq!(
            count(&[TaskType::ServeFruitBowl, TaskType::ServeSandwich]),
            3
        );
        assert_eq!(count(&[TaskType::Clean]), 5);
        assert_eq!(count(&[TaskType::ClearSurface]), 3);
        assert_eq!(count(&[TaskType::PutBack]), 9);
        let once: BTreeSet<usize> = block
            .iter()
            .copied()
            .filter(|&i| !matches!(kind(i), TaskType::ServeWater | TaskType::ServeCoffee))
            .collect();
        assert_eq!(once.len(), 20, "no task drawn twice without replacement");
    }
    // Cut at the length asked for; the distribution's draws are the plain sequence.
    assert_eq!(
        task_sequence_mixed(&p, 50, 4, SequenceMix::Authors)
            .unwrap()
            .len(),
        50
    );
    assert_eq!(
        task_sequence_mixed(&p, 7, 4, SequenceMix::Distribution).unwrap(),
        foresight_anticipate::evaluate::task_sequence(&p, 7, 4)
    );
}

#[test]
fn optional_goals_get_a_budget_of_expansions() {
    let mut p = planning(12);
    let state = states::random_state(&p.env, 5).unwrap();
    let tidy = states::initial_state(&p.env).unwrap();
    let whole = placement_goal(&p.env, &tidy);
    let unbounded = p.plan_goal(&state, &whole, "tidy").unwrap();
    assert!(unbounded.expanded > 2);
    // Too few expansions: the goal is dropped as over its limit, not reported unsolvable.
    assert!(matches!(
        p.plan_goal_within(&state, &whole, "tidy", 2),
        Err(PlanError::Limit { .. })
    ));
    // Enough for FF's half of the budget: the same plan as without one, every time.
    let budget = 2 * unbounded.expanded;
    for _ in 0..2 {
        let within = p.plan_goal_within(&state, &whole, "tidy", budget).unwrap();
        assert_eq!(
            (&within.ops, within.cost, within.expanded),
            (&unbounded.ops, unbounded.cost, unbounded.expanded)
        );
    }
}

/// Candidates that want coffee served and every water jar left full: brewing empties a jar,
/// which FF's relaxation keeps full, so weighted A* + FF wanders a plateau and loses such
/// candidates to the expansion budget. Planning goals beyond a task with the balanced FF
/// ([`Planning::balancing_goals`]) plans more of them within the budget, and leaves the
/// distribution's tasks planned as before.
#[test]
fn balanced_goals_plan_candidates_that_refill_a_used_up_jar() {
    let mut ff = planning(3);
    let mut balanced = planning(3).balancing_goals(true);
    let env = ff.env.clone();
    let coffee: Vec<usize> = (0..env.tasks.tasks.len())
        .filter(|&i| env.tasks.tasks[i].task.id.starts_with("serve-coffee/"))
        .collect();
    let jars: Vec<foresight_schema::Goal> = env
        .objects
        .iter()
        .filter(|o| o.id.starts_with("jar|"))
        .map(|jar| {
            foresight_schema::Goal::Atom(foresight_schema::Atom::FilledWith {
                object: jar.id.clone(),
                contents: foresight_schema::Contents::Water,
            })
        })
        .collect();
    let budget = foresight_anticipate::anticipatory::CANDIDATE_EXPANSIONS;
    let (mut tried, mut by_ff, mut by_balanced) = (0, 0, 0);
    for seed in 0..4 {
        let state = states::random_state(&env, seed).unwrap();
        for &task in coffee.iter().step_by(3) {
            let mut parts = vec![env.tasks.tasks[task].task.goal.clone()];
            parts.extend(jars.iter().cloned());
            let goal = foresight_schema::Goal::And(parts);
            tried += 1;
            by_ff += usize::from(ff.plan_goal_within(&state, &goal, "jars", budget).is_ok());
            if let Ok(plan) = balanced.plan_goal_within(&state, &goal, "jars", budget) {
                assert!(goal::holds(&env, &plan.end, &goal), "seed {seed}");
                by_balanced += 1;
            }
            // The task itself: the same plan either way.
            assert_eq!(
                ff.plan_task(&state, task).unwrap().ops,
                balanced.plan_task(&state, task).unwrap().ops
            );
        }
    }
    println!("within {budget} expansions: FF {by_ff} of {tried}, balanced {by_balanced}");
    assert!(
        by_balanced > by_ff,
        "FF {by_ff}, balanced {by_balanced} of {tried}"
    );
}

/// Counts the states it scores in which one object is full of water; worth 100 per filled
/// item that is not a jar (a synthetic estimator).
struct WatchingOneCup {
    cup: usize,
    full_seen: usize,
    scored: usize,
}

impl CostEstimator for WatchingOneCup {
    fn name(&self) -> &str {
        "watching-one-cup"
    }
    fn estimate(&mut self, p: &mut Planning, states: &[State]) -> Result<Vec<f64>, PlanError> {
        for s in states {
            self.scored += 1;
            if s.objects[self.cup].filled_with == Some(Contents::Water) {
                self.full_seen += 1;
            }
        }
        Ok(states
            .iter()
            .map(|s| {
                hundred_per_object(&p.env, s, |o, st| {
                    !o.attributes.jar && st.filled_with.is_some()
                })
            })
            .collect())
    }
}

/// With `consume_served`, anticipation scores each end state as the next task finds it:
/// the cup it served is empty in every state the estimator sees (and the plan still serves
/// it); without, the end states it scores hold the served cup full.
#[test]
fn consumed_orders_are_scored_as_the_next_task_finds_them() {
    let mut p = planning(5);
    let state = states::random_state(&p.env, 9).unwrap();
    let index = (0..p.tasks())
        .find(|&i| p.env.tasks.tasks[i].task.task_type == foresight_schema::TaskType::ServeWater)
        .unwrap();
    let task = p.env.tasks.tasks[index].task.clone();
    let cup = p
        .env
        .object_index(task.id.split('/').nth(1).unwrap())
        .unwrap();
    for consume_served in [false, true] {
        let settings = AnticipatorySettings {
            samples: 20,
            consume_served,
            ..Default::default()
        };
        let mut watching = WatchingOneCup {
            cup,
            full_seen: 0,
            scored: 0,
        };
        let d = anticipatory::plan(&mut p, &mut watching, &state, index, &settings).unwrap();
        assert!(goal::holds(&p.env, &d.plan.end, &task.goal), "{}", task.id);
        assert!(watching.scored > 0);
        if consume_served {
            assert_eq!(watching.full_seen, 0, "{} states scored", watching.scored);
        } else {
            assert!(watching.full_seen > 0);
        }
    }
}
