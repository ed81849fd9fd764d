//! Grounded states decode back to the world states they came from, and the end state of a
//! plan (operators applied, then decoded) satisfies the task's goal in the world model.
use foresight_planner::heuristics::HeuristicKind;
use foresight_planner::search::{Outcome, SearchConfig, SearchKind};
use foresight_planner::world::EnvPlanner;
use foresight_world::home::{self, HomeSettings};
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};
use foresight_world::{goal, states};
use proptest::prelude::*;

fn envs() -> Vec<foresight_schema::Environment> {
    vec![
        restaurant::generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap(),
        home::generate(4, HomeSettings { rooms: Some(5) }).unwrap(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn decode_inverts_encode(seed in any::<u64>(), which in 0usize..2) {
        let env = &envs()[which];
        let state = states::random_state(env, seed).unwrap();
        let mut planner = EnvPlanner::new(env).unwrap();
        let bits = planner.search_state(env, &state);
        prop_assert_eq!(planner.decode(env, &bits), state);
    }
}

#[test]
fn plan_end_states_satisfy_their_goals() {
    let config = SearchConfig {
        kind: SearchKind::WeightedAstar(2.0),
        heuristic: HeuristicKind::Ff,
        ..Default::default()
    };
    for env in envs() {
        let state = states::random_state(&env, 7).unwrap();
        let mut planner = EnvPlanner::new(&env).unwrap();
        for t in env.tasks.tasks.iter().take(25) {
            let (outcome, _) = planner.solve(&env, &state, &t.task.goal, &config).unwrap();
            let Outcome::Solved { plan, .. } = outcome else {
                panic!("{}: {outcome:?}", t.task.id)
            };
            let init = planner.search_state(&env, &state);
            let end = planner.decode(&env, &planner.apply(&init, &plan));
            end.validate(&env).unwrap();
            assert!(goal::holds(&env, &end, &t.task.goal), "{}", t.task.id);
            if !plan.is_empty() {
                assert_ne!(
                    end, state,
                    "{}: a non-empty plan changes the state",
                    t.task.id
                );
            }
        }
    }
}
