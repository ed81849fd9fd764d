//! The static world: rooms, doors, containers, movable objects, grid and move costs.
use crate::geometry::Point2;
use crate::task::TaskDistribution;
use serde::{Deserialize, Serialize};

/// Which family of worlds an environment belongs to; it selects the PDDL domain and features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// A ProcTHOR-like house of 1 to 14 rooms.
    Home,
    /// A kitchen and a serving room.
    Restaurant,
}

impl Domain {
    /// The lowercase name used in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Domain::Home => "home",
            Domain::Restaurant => "restaurant",
        }
    }
}

/// Where an environment came from, so that it can be regenerated or traced to its source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EnvironmentSource {
    /// Built by one of our procedural generators.
    Generated {
        /// Generator name, e.g. `restaurant` or `home`.
        generator: String,
        /// The seed every random choice flowed from.
        seed: u64,
        /// The generator's settings, as given.
        settings: serde_json::Value,
    },
    /// Built from a layout in the authors' restaurant layout file.
    Layout {
        /// The layout file as given on the command line.
        file: String,
        /// Index of the layout in that file.
        index: usize,
        /// The seed of the furnishing choices.
        seed: u64,
        /// The generator's settings, as given.
        settings: serde_json::Value,
    },
    /// Imported from a ProcTHOR house JSON.
    Procthor {
        /// The house file as given on the command line.
        file: String,
        /// Index within a `.jsonl`/`.jsonl.gz` collection (0 for a single house).
        index: usize,
        /// Asset types the importer did not know and skipped.
        unknown_assets: Vec<String>,
    },
}

/// A room: its type and its floor outline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Room {
    /// Stable identifier, e.g. `room|4` or `kitchen`.
    pub id: String,
    /// Room type in ProcTHOR's vocabulary: `Kitchen`, `LivingRoom`, `Bedroom`, `Bathroom`, or
    /// the restaurant's `ServingRoom`.
    pub room_type: String,
    /// Floor outline, metres, counter-clockwise or clockwise.
    pub polygon: Vec<Point2>,
}

/// A walkable opening between two rooms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Door {
    /// Stable identifier.
    pub id: String,
    /// Indices into [`Environment::rooms`] of the two rooms it joins.
    pub rooms: [usize; 2],
    /// The opening on the wall, as a segment from one jamb to the other.
    pub opening: [Point2; 2],
}

/// Static capabilities of a container that actions depend on.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct ContainerAttributes {
    /// Items can be filled with water here (restaurant fountain, home sink).
    #[serde(default)]
    pub water_source: bool,
    /// Coffee can be made here.
    #[serde(default)]
    pub coffee_machine: bool,
    /// Dirty items can be washed here.
    #[serde(default)]
    pub dishwasher: bool,
    /// Food can be prepared here (fruit bowls, sandwiches).
    #[serde(default)]
    pub prep_surface: bool,
    /// Guests are served here.
    #[serde(default)]
    pub serving: bool,
    /// Has a door or lid (fridge, cabinet).
    #[serde(default)]
    pub openable: bool,
}

/// A static receptacle that movable objects rest on or in, and that the robot moves between.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Container {
    /// Stable identifier, e.g. `Dresser|4|0` or `servingtable|1`.
    pub id: String,
    /// Category in the domain's vocabulary, e.g. `CounterTop`, `coffeemachine`.
    pub category: String,
    /// Index into [`Environment::rooms`].
    pub room: usize,
    /// Footprint outline on the floor, metres (occupied in the grid).
    pub footprint: Vec<Point2>,
    /// Where the robot stands to reach it: the nearest free grid cell centre outside the
    /// footprint grown by 0.2 m, in the container's room.
    pub access_pose: Point2,
    /// How many objects it can hold; `None` when unbounded.
    pub capacity: Option<u32>,
    /// What can be done here.
    pub attributes: ContainerAttributes,
}

/// Static properties of a movable object.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct ObjectAttributes {
    /// The robot can pick it up.
    #[serde(default)]
    pub pickable: bool,
    /// It can get dirty and be washed.
    #[serde(default)]
    pub washable: bool,
    /// It can hold a liquid.
    #[serde(default)]
    pub fillable: bool,
    /// It is a jar (holds water to refill others; not served from).
    #[serde(default)]
    pub jar: bool,
    /// It is a container for food (a bowl).
    #[serde(default)]
    pub container: bool,
    /// It can be sliced (fruit).
    #[serde(default)]
    pub slicable: bool,
    /// It is a spread (applied to bread).
    #[serde(default)]
    pub spread: bool,
    /// Spread can be applied to it (bread).
    #[serde(default)]
    pub spreadable: bool,
    /// It is itself a liquid ingredient (coffee grinds are not; milk would be).
    #[serde(default)]
    pub liquid: bool,
}

/// A movable object: something the robot can carry between containers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MovableObject {
    /// Stable identifier, e.g. `cup|1` or `Apple|6|3`.
    pub id: String,
    /// Category in the domain's vocabulary, e.g. `cup`, `Apple`.
    pub category: String,
    /// Static properties.
    pub attributes: ObjectAttributes,
    /// Where it belongs (index into [`Environment::containers`]), for "put it back" tasks.
    pub home: Option<usize>,
    /// Containers it may be placed on or in (indices into [`Environment::containers`]),
    /// from the domain's compatibility table.
    pub allowed_containers: Vec<usize>,
}

/// Parameters of the occupancy grid the move costs were computed on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GridSpec {
    /// Cell edge length, metres (0.1).
    pub cell_size: f64,
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: Point2,
    /// Number of columns.
    pub width: u32,
    /// Number of rows.
    pub height: u32,
}

impl GridSpec {
    /// The cell containing world point `p`, if inside the grid.
    pub fn cell_of(&self, p: Point2) -> Option<(u32, u32)> {
        let cx = ((p.x - self.origin.x) / self.cell_size).floor();
        let cy = ((p.y - self.origin.y) / self.cell_size).floor();
        if cx < 0.0 || cy < 0.0 || cx >= self.width as f64 || cy >= self.height as f64 {
            return None;
        }
        Some((cx as u32, cy as u32))
    }

    /// World position of the centre of cell `(cx, cy)`.
    pub fn cell_center(&self, cx: u32, cy: u32) -> Point2 {
        Point2::new(
            self.origin.x + (cx as f64 + 0.5) * self.cell_size,
            self.origin.y + (cy as f64 + 0.5) * self.cell_size,
        )
    }
}

/// A place the robot can be: its start pose or a container's access pose.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Location {
    /// The robot's start pose, where nothing can be picked or placed.
    Start,
    /// The access pose of a container (index into [`Environment::containers`]).
    Container(usize),
}

impl Location {
    /// Row/column of this location in [`MoveCosts`]: the start pose is 0, container `i` is `i+1`.
    pub fn matrix_index(self) -> usize {
        match self {
            Location::Start => 0,
            Location::Container(i) => i + 1,
        }
    }
}

/// All-pairs move costs between locations, in grid cells (rounded shortest 8-connected path
/// length), symmetric with a zero diagonal. Index 0 is the start pose, `i + 1` container `i`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MoveCosts {
    /// Number of locations (containers + 1).
    pub size: usize,
    /// Row-major `size × size` costs.
    pub costs: Vec<u32>,
}

impl MoveCosts {
    /// Cost of moving between two locations.
    pub fn between(&self, a: Location, b: Location) -> u32 {
        self.costs[a.matrix_index() * self.size + b.matrix_index()]
    }
}

/// A complete static world and the task distribution it is evaluated under.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// File format version; see [`crate::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Stable identifier, e.g. `restaurant-s7`.
    pub id: String,
    /// Home or restaurant.
    pub domain: Domain,
    /// Provenance.
    pub source: EnvironmentSource,
    /// Rooms.
    pub rooms: Vec<Room>,
    /// Doors and open passages between rooms.
    pub doors: Vec<Door>,
    /// Wall segments (the room outlines for generated worlds; ProcTHOR's non-empty walls).
    pub walls: Vec<[Point2; 2]>,
    /// Static receptacles.
    pub containers: Vec<Container>,
    /// Movable objects.
    pub objects: Vec<MovableObject>,
    /// Where the robot starts: a free cell centre where nothing can be picked or placed.
    pub robot_start: Point2,
    /// Occupancy grid parameters.
    pub grid: GridSpec,
    /// All-pairs move costs between the start pose and every container's access pose.
    pub move_costs: MoveCosts,
    /// The tasks this environment is evaluated under.
    pub tasks: TaskDistribution,
}

impl Environment {
    /// World position of a location.
    pub fn location_position(&self, loc: Location) -> Point2 {
        match loc {
            Location::Start => self.robot_start,
            Location::Container(i) => self.containers[i].access_pose,
        }
    }

    /// The human-readable id of a location (`start` or the container's id).
    pub fn location_id(&self, loc: Location) -> &str {
        match loc {
            Location::Start => "start",
            Location::Container(i) => &self.containers[i].id,
        }
    }

    /// Index of the room containing point `p`, if any.
    pub fn room_at(&self, p: Point2) -> Option<usize> {
        self.rooms
            .iter()
            .position(|r| crate::geometry::point_in_polygon(p, &r.polygon))
    }

    /// Index of the container with this id.
    pub fn container_index(&self, id: &str) -> Option<usize> {
        self.containers.iter().position(|c| c.id == id)
    }

    /// Index of the movable object with this id.
    pub fn object_index(&self, id: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.id == id)
    }

    /// Checks the internal consistency a reader relies on: the version, every index in range,
    /// the cost matrix shape, symmetry and zero diagonal, unique ids.
    pub fn validate(&self) -> Result<(), String> {
        if self.schema_version != crate::SCHEMA_VERSION {
            return Err(format!(
                "schema_version {} is not supported (this build reads {})",
                self.schema_version,
                crate::SCHEMA_VERSION
            ));
        }
        let (nr, nc) = (self.rooms.len(), self.containers.len());
        if nr == 0 {
            return Err("environment has no rooms".into());
        }
        for r in &self.rooms {
            if r.polygon.len() < 3 {
                return Err(format!("room {} has fewer than 3 vertices", r.id));
            }
        }
        for d in &self.doors {
            if d.rooms.iter().any(|&r| r >= nr) {
                return Err(format!(
                    "door {} refers to a room that does not exist",
                    d.id
                ));
            }
        }
        let mut ids = std::collections::BTreeSet::new();
        for c in &self.containers {
            if c.room >= nr {
                return Err(format!(
                    "container {} is in room {} of {}",
                    c.id, c.room, nr
                ));
            }
            if !ids.insert(c.id.as_str()) {
                return Err(format!("duplicate container id {}", c.id));
            }
        }
        let mut object_ids = std::collections::BTreeSet::new();
        for o in &self.objects {
            if !object_ids.insert(o.id.as_str()) {
                return Err(format!("duplicate object id {}", o.id));
            }
            if o.home.is_some_and(|h| h >= nc) || o.allowed_containers.iter().any(|&c| c >= nc) {
                return Err(format!(
                    "object {} refers to a container that does not exist",
                    o.id
                ));
            }
        }
        let m = &self.move_costs;
        if m.size != nc + 1 || m.costs.len() != m.size * m.size {
            return Err(format!(
                "move_costs is {}×{} with {} entries; {} containers need {}×{}",
                m.size,
                m.size,
                m.costs.len(),
                nc,
                nc + 1,
                nc + 1
            ));
        }
        for i in 0..m.size {
            if m.costs[i * m.size + i] != 0 {
                return Err(format!("move_costs diagonal entry {i} is not zero"));
            }
            for j in 0..i {
                if m.costs[i * m.size + j] != m.costs[j * m.size + i] {
                    return Err(format!("move_costs is not symmetric at ({i}, {j})"));
                }
            }
        }
        self.tasks.validate(self)
    }
}
