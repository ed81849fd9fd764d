//! Turning a drafted floor plan (rooms, doors, furniture, objects) into a complete
//! [`Environment`]: grid, access poses, robot start, move costs and task distribution.
use crate::error::{Result, WorldError};
use crate::grid::OccupancyGrid;
use crate::rng::{derived_rng, WorldRng};
use crate::tasks;
use foresight_schema::{
    Container, ContainerAttributes, Domain, Door, Environment, EnvironmentSource, MovableObject,
    Point2, Room, TaskDistribution, SCHEMA_VERSION,
};

/// A container before its access pose is known.
#[derive(Debug, Clone)]
pub struct ContainerDraft {
    /// Stable identifier.
    pub id: String,
    /// Category in the domain's vocabulary.
    pub category: String,
    /// Index of its room.
    pub room: usize,
    /// Footprint outline, metres.
    pub footprint: Vec<Point2>,
    /// Capacity, `None` when unbounded.
    pub capacity: Option<u32>,
    /// What can be done here.
    pub attributes: ContainerAttributes,
}

/// Everything a generator or importer decides; [`assemble`] computes the rest.
#[derive(Debug, Clone)]
pub struct Draft {
    /// Environment id.
    pub id: String,
    /// Home or restaurant.
    pub domain: Domain,
    /// Provenance.
    pub source: EnvironmentSource,
    /// Rooms.
    pub rooms: Vec<Room>,
    /// Doors and open passages.
    pub doors: Vec<Door>,
    /// Wall segments; `None` means the room outlines.
    pub walls: Option<Vec<[Point2; 2]>>,
    /// Containers.
    pub containers: Vec<ContainerDraft>,
    /// Movable objects.
    pub objects: Vec<MovableObject>,
    /// Where the robot should start; snapped to the nearest free cell.
    pub robot_hint: Point2,
    /// Seed of the task distribution's selection.
    pub task_seed: u64,
}

/// How far from its hint the robot start may be snapped, metres.
const START_SNAP_RADIUS: f64 = 3.0;

/// Builds the grid, finds the robot start and every access pose, computes all-pairs move
/// costs and the task distribution. A container that cannot be reached is an error naming it.
pub fn assemble(draft: Draft) -> Result<Environment> {
    let footprints: Vec<&[Point2]> = draft
        .containers
        .iter()
        .map(|c| c.footprint.as_slice())
        .collect();
    let walls = draft
        .walls
        .unwrap_or_else(|| crate::grid::walls_from_outlines(&draft.rooms));
    let grid = OccupancyGrid::build(&draft.rooms, &walls, &draft.doors, &footprints)?;
    let start_cell = grid
        .nearest_free_cell(draft.robot_hint, START_SNAP_RADIUS, None)
        .ok_or_else(|| WorldError::Unreachable {
            location: "start".into(),
            reason: format!(
                "no free cell within {START_SNAP_RADIUS} m of ({:.2}, {:.2})",
                draft.robot_hint.x, draft.robot_hint.y
            ),
        })?;
    let reachable = grid.component_of(start_cell);
    let mut cells = vec![start_cell];
    let mut containers = Vec::with_capacity(draft.containers.len());
    for c in draft.containers {
        let cell = grid
            .access_cell(&c.footprint, c.room, &reachable)
            .ok_or_else(|| WorldError::Unreachable {
                location: c.id.clone(),
                reason: format!(
                    "no free cell reachable from the start within {} m of its footprint in room {}",
                    crate::grid::ACCESS_MAX_RING,
                    draft.rooms[c.room].id
                ),
            })?;
        let (x, y) = (cell as u32 % grid.spec.width, cell as u32 / grid.spec.width);
        cells.push(cell);
        containers.push(Container {
            id: c.id,
            category: c.category,
            room: c.room,
            footprint: c.footprint,
            access_pose: grid.spec.cell_center(x, y),
            capacity: c.capacity,
            attributes: c.attributes,
        });
    }
    let names: Vec<String> = std::iter::once("start".to_string())
        .chain(containers.iter().map(|c| c.id.clone()))
        .collect();
    let move_costs = grid.move_costs(&cells, &names)?;
    let (sx, sy) = (
        start_cell as u32 % grid.spec.width,
        start_cell as u32 / grid.spec.width,
    );
    let mut env = Environment {
        schema_version: SCHEMA_VERSION,
        id: draft.id,
        domain: draft.domain,
        source: draft.source,
        rooms: draft.rooms,
        doors: draft.doors,
        walls,
        containers,
        objects: draft.objects,
        robot_start: grid.spec.cell_center(sx, sy),
        grid: grid.spec,
        move_costs,
        tasks: TaskDistribution::default(),
    };
    env.tasks = tasks::generate(&env, draft.task_seed);
    Ok(env)
}

/// Drafts and assembles with a fresh random stream per attempt (derived from `seed` and the
/// attempt number) until one succeeds: a draft that cannot be furnished or an environment
/// with an unreachable location is retried, any other error ends the search.
pub fn generate_with_attempts(
    seed: u64,
    generator: &str,
    attempts: u64,
    mut draft: impl FnMut(&mut WorldRng) -> Result<Draft>,
) -> Result<Environment> {
    let mut last_error = None;
    for attempt in 0..attempts {
        let mut rng = derived_rng(seed, &[generator, &attempt.to_string()]);
        match draft(&mut rng).and_then(assemble) {
            Ok(env) => return Ok(env),
            Err(e @ (WorldError::Unreachable { .. } | WorldError::Generation(_))) => {
                last_error = Some(e)
            }
            Err(e) => return Err(e),
        }
    }
    Err(WorldError::Generation(format!(
        "no valid {generator} for seed {seed} after {attempts} attempts; last problem: {}",
        last_error.map(|e| e.to_string()).unwrap_or_default()
    )))
}
