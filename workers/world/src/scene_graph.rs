//! Building the scene graph of a state: building, rooms, containers, objects and the robot,
//! with the edges and raw features `reference.md` describes.
use crate::catalog::generic_name;
use foresight_schema::geometry::{bounding_box, polygon_centroid};
use foresight_schema::scene_graph::edge_distance_attribute;
use foresight_schema::{
    Domain, Edge, Environment, MovableObject, Node, NodeKind, ObjectLocation, Point2, SceneGraph,
    State, SCHEMA_VERSION,
};

/// Attribute bits of restaurant nodes, in bit order (the authors' ten flags).
pub const RESTAURANT_ATTRIBUTES: [&str; 10] = [
    "is-liquid",
    "pickable",
    "spreadable",
    "spread",
    "fillable",
    "dirty",
    "container",
    "jar",
    "slicable",
    "filled",
];
/// Attribute bits of home nodes (the paper's home graphs carry one flag).
pub const HOME_ATTRIBUTES: [&str; 1] = ["pickable"];

/// The generic name of a restaurant category: `coffeemachine` → `coffee machine`.
fn restaurant_name(category: &str) -> String {
    const NAMES: &[(&str, &str)] = &[
        ("coffeemachine", "coffee machine"),
        ("countertop", "countertop"),
        ("breadshelf", "bread shelf"),
        ("coffeeshelf", "coffee shelf"),
        ("spreadshelf", "spread shelf"),
        ("cutleryshelf", "cutlery shelf"),
        ("dishshelf", "dish shelf"),
        ("cupshelf", "cup shelf"),
        ("servingtable", "serving table"),
        ("orangespread", "orange spread"),
        ("coffeegrinds", "coffee grinds"),
        ("sugarjar", "sugar jar"),
        ("jar", "jar of water"),
    ];
    NAMES
        .iter()
        .find(|(k, _)| *k == category)
        .map_or_else(|| category.to_string(), |(_, v)| v.to_string())
}

/// The generic (embeddable) name of a category in a domain.
pub fn category_name(domain: Domain, category: &str) -> String {
    match domain {
        Domain::Restaurant => restaurant_name(category),
        Domain::Home => generic_name(category),
    }
}

fn room_name(room_type: &str) -> String {
    match room_type {
        "ServingRoom" => "serving room".into(),
        t => generic_name(t),
    }
}

fn object_bits(domain: Domain, o: &MovableObject, dirty: bool, filled: bool) -> u32 {
    let a = o.attributes;
    let flags: Vec<bool> = match domain {
        Domain::Restaurant => vec![
            a.liquid,
            a.pickable,
            a.spreadable,
            a.spread,
            a.fillable,
            dirty,
            a.container,
            a.jar,
            a.slicable,
            filled,
        ],
        Domain::Home => vec![a.pickable],
    };
    flags
        .iter()
        .enumerate()
        .fold(0, |bits, (i, &f)| bits | (u32::from(f) << i))
}

/// Every node name a scene graph of either domain can carry, sorted and without repeats:
/// the vocabulary the estimator's name embeddings must cover.
pub fn vocabulary() -> Vec<String> {
    let mut names: Vec<String> = [Domain::Restaurant, Domain::Home]
        .iter()
        .map(|d| d.as_str().to_string())
        .chain(std::iter::once("robot".to_string()))
        .chain(crate::restaurant::ROOM_TYPES.iter().map(|t| room_name(t)))
        .chain(
            crate::restaurant::all_categories()
                .into_iter()
                .map(|c| category_name(Domain::Restaurant, c)),
        )
        .chain(crate::catalog::HOME_ROOM_TYPES.iter().map(|t| room_name(t)))
        .chain(
            crate::catalog::all_home_types()
                .into_iter()
                .map(|t| category_name(Domain::Home, t)),
        )
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The scene graph of `state` in `env`. Positions are in grid units (metres / cell size).
pub fn scene_graph(env: &Environment, state: &State) -> SceneGraph {
    let unit = |p: Point2| [p.x / env.grid.cell_size, p.y / env.grid.cell_size];
    let mut nodes = Vec::new();
    let mut edges = Vec::new();
    let link = |nodes: &Vec<Node>, edges: &mut Vec<Edge>, a: usize, b: usize| {
        let d = edge_distance_attribute(nodes[a].position, nodes[b].position);
        edges.push(Edge {
            source: a as u32,
            target: b as u32,
            distance: d,
        });
        edges.push(Edge {
            source: b as u32,
            target: a as u32,
            distance: d,
        });
    };
    let (lo, hi) = bounding_box(env.rooms.iter().flat_map(|r| r.polygon.iter().copied()))
        .unwrap_or((Point2::new(0.0, 0.0), Point2::new(0.0, 0.0)));
    nodes.push(Node {
        kind: NodeKind::Building,
        entity_id: "building".into(),
        name: env.domain.as_str().into(),
        position: unit(Point2::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0)),
        attributes: 0,
    });
    let room_base = nodes.len();
    for r in &env.rooms {
        nodes.push(Node {
            kind: NodeKind::Room,
            entity_id: r.id.clone(),
            name: room_name(&r.room_type),
            position: unit(polygon_centroid(&r.polygon)),
            attributes: 0,
        });
        let i = nodes.len() - 1;
        link(&nodes, &mut edges, 0, i);
    }
    for d in &env.doors {
        link(
            &nodes,
            &mut edges,
            room_base + d.rooms[0],
            room_base + d.rooms[1],
        );
    }
    let container_base = nodes.len();
    for c in &env.containers {
        nodes.push(Node {
            kind: NodeKind::Container,
            entity_id: c.id.clone(),
            name: category_name(env.domain, &c.category),
            position: unit(c.access_pose),
            attributes: 0,
        });
        let i = nodes.len() - 1;
        link(&nodes, &mut edges, room_base + c.room, i);
    }
    let robot_pos = env.location_position(state.robot);
    let robot_index = container_base + env.containers.len() + env.objects.len();
    let mut held = Vec::new();
    for (o, s) in env.objects.iter().zip(&state.objects) {
        let position = match s.location {
            ObjectLocation::In(c) => unit(env.containers[c].access_pose),
            ObjectLocation::Held => unit(robot_pos),
        };
        nodes.push(Node {
            kind: NodeKind::Object,
            entity_id: o.id.clone(),
            name: category_name(env.domain, &o.category),
            position,
            attributes: object_bits(env.domain, o, s.dirty, s.filled_with.is_some()),
        });
        let i = nodes.len() - 1;
        match s.location {
            ObjectLocation::In(c) => link(&nodes, &mut edges, container_base + c, i),
            ObjectLocation::Held => held.push(i),
        }
    }
    nodes.push(Node {
        kind: NodeKind::Robot,
        entity_id: "robot".into(),
        name: "robot".into(),
        position: unit(robot_pos),
        attributes: 0,
    });
    debug_assert_eq!(nodes.len() - 1, robot_index);
    let robot_room = match state.robot {
        foresight_schema::Location::Container(c) => Some(env.containers[c].room),
        foresight_schema::Location::Start => env.room_at(robot_pos),
    };
    if let Some(r) = robot_room {
        link(&nodes, &mut edges, robot_index, room_base + r);
    }
    // A held object hangs off the robot (the container–object relation has no container).
    for i in held {
        link(&nodes, &mut edges, robot_index, i);
    }
    SceneGraph {
        schema_version: SCHEMA_VERSION,
        domain: env.domain,
        attribute_names: match env.domain {
            Domain::Restaurant => RESTAURANT_ATTRIBUTES
                .iter()
                .map(|s| s.to_string())
                .collect(),
            Domain::Home => HOME_ATTRIBUTES.iter().map(|s| s.to_string()).collect(),
        },
        nodes,
        edges,
    }
}
