//! The learned estimator's reuse of kept forward passes (`estimate_near`) changes nothing:
//! on a generated home, with a model of random weights, preparation and anticipatory
//! planning decide exactly as with every state scored by a fresh full pass, and scores near
//! any base, through accepted and rejected proposals and a change of environment, are the
//! full pass's.
use foresight_anticipate::evaluate::evaluation_search;
use foresight_anticipate::prepare::prepare;
use foresight_anticipate::{
    anticipatory, AnticipatorySettings, CostEstimator, Learned, PlanError, Planning,
    PrepareSettings,
};
use foresight_gnn::{Estimator, FeatureLayout};
use foresight_schema::{Domain, Location, ObjectLocation, State};
use foresight_world::scene_graph::{vocabulary, HOME_ATTRIBUTES};
use foresight_world::{home, states};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn model() -> Estimator {
    let layout = FeatureLayout {
        embedding_dim: 24,
        attribute_names: HOME_ATTRIBUTES.iter().map(|s| s.to_string()).collect(),
    };
    Estimator::random(
        Domain::Home,
        layout,
        vocabulary(),
        vec![256, 128, 32, 8],
        11,
    )
}

fn planning(seed: u64, rooms: u32) -> Planning {
    let env = home::generate(seed, home::HomeSettings { rooms: Some(rooms) }).unwrap();
    Planning::new(env, evaluation_search(10.0, false), false).unwrap()
}

/// The same model with every call a fresh batched pass (the trait's default
/// `estimate_near`).
struct FullPasses(Learned);

impl CostEstimator for FullPasses {
    fn name(&self) -> &str {
        "full"
    }
    fn estimate(&mut self, p: &mut Planning, states: &[State]) -> Result<Vec<f64>, PlanError> {
        self.0.estimate(p, states)
    }
}

#[test]
fn preparation_and_anticipatory_plans_are_those_of_full_passes() {
    let mut p = planning(3, 4);
    let start = states::random_state(&p.env, 1).unwrap();
    let settings = PrepareSettings {
        steps: 400,
        seed: 5,
        ..Default::default()
    };
    let mut reusing = Learned::new(model());
    let mut full = FullPasses(Learned::new(model()));
    let a = prepare(&mut p, &mut reusing, &start, &settings).unwrap();
    let b = prepare(&mut p, &mut full, &start, &settings).unwrap();
    assert!(
        a.accepted > 10 && a.estimated > 50,
        "{} {}",
        a.accepted,
        a.estimated
    );
    assert_eq!(a.target, b.target);
    assert_eq!(a.target_estimate, b.target_estimate);
    assert_eq!((a.accepted, a.estimated), (b.accepted, b.estimated));
    let settings = AnticipatorySettings::default();
    for index in 0..p.env.tasks.tasks.len().min(3) {
        let x = anticipatory::plan(&mut p, &mut reusing, &a.target, index, &settings).unwrap();
        let y = anticipatory::plan(&mut p, &mut full, &a.target, index, &settings).unwrap();
        assert_eq!(x.plan.ops, y.plan.ops);
        assert_eq!(x.end_estimate, y.end_estimate);
        assert_eq!(x.myopic_estimate, y.myopic_estimate);
        assert_eq!((x.candidates, x.planned), (y.candidates, y.planned));
    }
}

/// A random one-object move with the robot going along.
fn moved(p: &Planning, s: &State, rng: &mut ChaCha8Rng) -> State {
    let mut n = s.clone();
    let o = rng.random_range(0..p.env.objects.len());
    let allowed = &p.env.objects[o].allowed_containers;
    if allowed.is_empty() {
        return n;
    }
    let c = allowed[rng.random_range(0..allowed.len())];
    n.objects[o].location = ObjectLocation::In(c);
    n.robot = Location::Container(c);
    n
}

#[test]
fn scores_near_any_base_are_full_pass_scores() {
    let mut homes = [planning(7, 3), planning(8, 5)];
    let mut learned = Learned::new(model());
    let mut full = FullPasses(Learned::new(model()));
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for round in 0..4 {
        let p = &mut homes[round % 2];
        let mut base = states::random_state(&p.env, round as u64).unwrap();
        for _ in 0..30 {
            let batch: Vec<State> = (0..rng.random_range(1..4))
                .map(|_| moved(p, &base, &mut rng))
                .collect();
            let near = learned.estimate_near(p, &base, &batch).unwrap();
            assert_eq!(near, full.estimate(p, &batch).unwrap());
            // The next base: the last state scored (an accepted proposal), another of the
            // batch, a state never scored, or the same base again.
            base = match rng.random_range(0..4) {
                0 => batch.last().unwrap().clone(),
                1 => batch[0].clone(),
                2 => moved(p, &moved(p, &base, &mut rng), &mut rng),
                _ => base,
            };
        }
    }
}

/// The preparation approaches share preparations of the same state at the same index
/// (`PreparationMemo`), with executions equal to those of each approach run alone.
#[test]
fn shared_preparations_change_no_execution() {
    use foresight_anticipate::evaluate::{
        run_sequence, run_sequence_sharing, task_sequence, Approach, PreparationMemo,
        SequenceSettings,
    };
    let mut p = planning(4, 3);
    let initial = states::random_state(&p.env, 2).unwrap();
    let tasks = task_sequence(&p, 3, 9);
    let settings = SequenceSettings {
        anticipatory: AnticipatorySettings {
            samples: 20,
            ..Default::default()
        },
        prepare: PrepareSettings {
            steps: 150,
            ..Default::default()
        },
        ..Default::default()
    };
    // The two approaches from one state, then one of them from another state (whose
    // preparations must not be taken for the first state's).
    let other = states::random_state(&p.env, 3).unwrap();
    let runs = [
        (Approach::PrepMyopic, &initial),
        (Approach::PrepAnticipatory, &initial),
        (Approach::PrepMyopic, &other),
    ];
    let mut est = Learned::new(model());
    let mut memo = PreparationMemo::default();
    let mut shared = Vec::new();
    for (a, start) in runs {
        let run = run_sequence_sharing(
            &mut p,
            Some(&mut est),
            a,
            start,
            &tasks,
            &settings,
            &mut memo,
        );
        shared.extend(run.unwrap());
    }
    // Index 0 starts from the same state in the first two.
    assert!(memo.reused() >= 1);
    let mut alone = Vec::new();
    for (a, start) in runs {
        let mut fresh = Learned::new(model());
        alone.extend(run_sequence(&mut p, Some(&mut fresh), a, start, &tasks, &settings).unwrap());
    }
    let without_time = |x: &[foresight_anticipate::evaluate::Execution]| {
        x.iter()
            .map(|e| {
                let mut e = e.clone();
                e.planning_ms = 0.0;
                e
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(without_time(&shared), without_time(&alone));
}
