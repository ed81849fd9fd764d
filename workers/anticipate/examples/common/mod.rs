//! Setup shared by the examples: a restaurant on one of the authors' layouts and the state a
//! myopic robot leaves there after a few tasks of its distribution.
use foresight_anticipate::Planning;
use foresight_planner::search::SearchConfig;
use foresight_schema::State;
use foresight_world::restaurant::{self, LayoutSource, RestaurantSettings};

/// Restaurant `1000 + seed` on a layout from `layouts_path` (already read into `layouts`),
/// its planner, and its random state `seed` after `warmup` myopic tasks drawn with `seed`.
pub fn sequence_state(
    layouts_path: &str,
    layouts: &[restaurant::Layout],
    seed: u64,
    warmup: usize,
    config: SearchConfig,
) -> (Planning, State) {
    let env = restaurant::generate(
        1000 + seed,
        RestaurantSettings::default(),
        LayoutSource::File {
            path: layouts_path,
            layouts,
        },
    )
    .unwrap();
    let mut state = foresight_world::states::random_state(&env, seed).unwrap();
    let mut p = Planning::new(env, config, false).unwrap();
    for task in foresight_anticipate::evaluate::task_sequence(&p, warmup, seed) {
        state = p.plan_task(&state, task).unwrap().end;
    }
    (p, state)
}
