//! The home generator: ProcTHOR-like houses of 1 to 14 rooms from a seed. Floor plans by
//! recursive splitting, doors on a spanning tree of adjacent rooms, receptacles typical of
//! each room type, and pickable objects on compatible receptacles (capacity 7).
use crate::assemble::{generate_with_attempts, ContainerDraft, Draft};
use crate::catalog::{
    home_catalog, FILLABLE, HOME_CAPACITY, MOVABLE_RECEPTACLES, SLICABLE, WASHABLE,
};
use crate::error::{Result, WorldError};
use crate::placement::{place, KeepClear, Placement};
use crate::restaurant::longest_shared_wall;
use crate::rng::WorldRng;
use foresight_schema::geometry::{polygon_area, polygon_centroid};
use foresight_schema::{
    ContainerAttributes, Domain, Door, Environment, EnvironmentSource, MovableObject,
    ObjectAttributes, Point2, Room,
};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Most rooms a house may have (ProcTHOR-10K's largest).
pub const MAX_ROOMS: u32 = 14;
/// Width of interior doors, metres.
pub const DOOR_WIDTH: f64 = 1.0;

/// Settings of the home generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomeSettings {
    /// Number of rooms, 1 to 14; `None` draws it from the seed.
    pub rooms: Option<u32>,
}

/// One kind of furniture a room type gets.
struct Furniture {
    category: &'static str,
    size: (f64, f64),
    placement: Placement,
    count: (u32, u32),
    probability: f64,
}

const fn f(
    category: &'static str,
    w: f64,
    d: f64,
    wall: bool,
    min: u32,
    max: u32,
    p: f64,
) -> Furniture {
    Furniture {
        category,
        size: (w, d),
        placement: if wall {
            Placement::AgainstWall
        } else {
            Placement::FreeStanding
        },
        count: (min, max),
        probability: p,
    }
}

const KITCHEN: &[Furniture] = &[
    f("CounterTop", 1.8, 0.65, true, 1, 2, 1.0),
    f("Fridge", 0.8, 0.75, true, 1, 1, 1.0),
    f("Sink", 0.8, 0.6, true, 1, 1, 1.0),
    f("StoveBurner", 0.7, 0.6, true, 1, 1, 0.7),
    f("DiningTable", 1.4, 0.9, false, 1, 1, 0.6),
    f("GarbageCan", 0.4, 0.4, true, 1, 1, 0.9),
    f("CoffeeMachine", 0.45, 0.4, true, 1, 1, 0.6),
    f("Microwave", 0.6, 0.45, true, 1, 1, 0.5),
    f("Cabinet", 0.8, 0.5, true, 1, 2, 0.6),
    f("ShelvingUnit", 1.0, 0.4, true, 1, 1, 0.3),
    f("Chair", 0.5, 0.5, false, 1, 2, 0.4),
];
const LIVING_ROOM: &[Furniture] = &[
    f("Sofa", 2.0, 0.9, true, 1, 1, 1.0),
    f("CoffeeTable", 1.1, 0.6, false, 1, 1, 0.8),
    f("TVStand", 1.4, 0.45, true, 1, 1, 0.9),
    f("ArmChair", 0.85, 0.85, true, 1, 2, 0.6),
    f("SideTable", 0.5, 0.5, true, 1, 2, 0.7),
    f("ShelvingUnit", 1.0, 0.4, true, 1, 1, 0.5),
    f("DiningTable", 1.4, 0.9, false, 1, 1, 0.3),
    f("Ottoman", 0.6, 0.6, false, 1, 1, 0.3),
    f("GarbageCan", 0.4, 0.4, true, 1, 1, 0.5),
    f("Box", 0.5, 0.4, true, 1, 1, 0.2),
    f("Desk", 1.2, 0.6, true, 1, 1, 0.2),
];
const BEDROOM: &[Furniture] = &[
    f("Bed", 1.6, 2.0, true, 1, 1, 1.0),
    f("Dresser", 1.2, 0.5, true, 1, 1, 0.9),
    f("SideTable", 0.5, 0.5, true, 1, 2, 0.8),
    f("Desk", 1.2, 0.6, true, 1, 1, 0.5),
    f("Chair", 0.5, 0.5, false, 1, 1, 0.3),
    f("ArmChair", 0.85, 0.85, true, 1, 1, 0.3),
    f("ShelvingUnit", 1.0, 0.4, true, 1, 1, 0.4),
    f("GarbageCan", 0.4, 0.4, true, 1, 1, 0.5),
    f("LaundryHamper", 0.5, 0.5, true, 1, 1, 0.4),
    f("Safe", 0.5, 0.5, true, 1, 1, 0.15),
];
const BATHROOM: &[Furniture] = &[
    f("Toilet", 0.45, 0.7, true, 1, 1, 1.0),
    f("Sink", 0.6, 0.5, true, 1, 1, 1.0),
    f("TowelHolder", 0.5, 0.2, true, 1, 1, 0.8),
    f("ToiletPaperHanger", 0.25, 0.15, true, 1, 1, 0.7),
    f("HandTowelHolder", 0.3, 0.15, true, 1, 1, 0.5),
    f("GarbageCan", 0.35, 0.35, true, 1, 1, 0.6),
    f("BathtubBasin", 1.6, 0.75, true, 1, 1, 0.5),
    f("CounterTop", 1.0, 0.55, true, 1, 1, 0.4),
    f("Cabinet", 0.6, 0.4, true, 1, 1, 0.4),
];

/// The furniture list of a room type.
fn furniture_of(room_type: &str) -> &'static [Furniture] {
    match room_type {
        "Kitchen" => KITCHEN,
        "LivingRoom" => LIVING_ROOM,
        "Bedroom" => BEDROOM,
        _ => BATHROOM,
    }
}

/// Default footprint size of a receptacle category (used by the ProcTHOR importer too).
pub fn default_size(category: &str) -> (f64, f64) {
    [KITCHEN, LIVING_ROOM, BEDROOM, BATHROOM]
        .iter()
        .flat_map(|l| l.iter())
        .find(|f| f.category == category)
        .map_or((0.6, 0.6), |f| f.size)
}

/// Static attributes of a home object type.
pub fn object_attributes(t: &str) -> ObjectAttributes {
    ObjectAttributes {
        pickable: true,
        washable: WASHABLE.contains(&t),
        fillable: FILLABLE.contains(&t),
        container: MOVABLE_RECEPTACLES.contains(&t),
        slicable: SLICABLE.contains(&t),
        ..Default::default()
    }
}

/// Static capabilities of a home receptacle category.
pub fn container_attributes(category: &str) -> ContainerAttributes {
    ContainerAttributes {
        water_source: category == "Sink",
        coffee_machine: category == "CoffeeMachine",
        dishwasher: category == "Sink",
        prep_surface: category == "CounterTop",
        serving: category == "DiningTable",
        openable: matches!(
            category,
            "Fridge" | "Cabinet" | "Drawer" | "Microwave" | "Safe" | "Box"
        ),
    }
}

/// Containers (indices) compatible with an object type.
pub fn allowed_for(t: &str, categories: &[&str]) -> Vec<usize> {
    let cat = home_catalog();
    categories
        .iter()
        .enumerate()
        .filter(|(_, c)| cat.compatible(t, c))
        .map(|(i, _)| i)
        .collect()
}

const ATTEMPTS: u64 = 24;

/// Generates a house from `seed`; the same inputs give the same environment.
pub fn generate(seed: u64, settings: HomeSettings) -> Result<Environment> {
    if let Some(r) = settings.rooms {
        if !(1..=MAX_ROOMS).contains(&r) {
            return Err(WorldError::Generation(format!(
                "rooms must be 1..={MAX_ROOMS}, got {r}"
            )));
        }
    }
    let settings_json = serde_json::to_value(settings).expect("settings serialise");
    generate_with_attempts(seed, "home", ATTEMPTS, |rng| {
        let n_rooms = settings
            .rooms
            .unwrap_or_else(|| rng.random_range(1..=MAX_ROOMS));
        let source = EnvironmentSource::Generated {
            generator: "home".into(),
            seed,
            settings: settings_json.clone(),
        };
        draft_house(rng, seed, n_rooms as usize, source)
    })
}

#[derive(Clone, Copy)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn area(&self) -> f64 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }
    fn polygon(&self) -> Vec<Point2> {
        vec![
            Point2::new(self.x0, self.y0),
            Point2::new(self.x1, self.y0),
            Point2::new(self.x1, self.y1),
            Point2::new(self.x0, self.y1),
        ]
    }
}

/// Splits a house rectangle into `n` rooms, always cutting the largest room across its longer
/// side between 35% and 65% (rooms of 14–22 m² on average stay 2.5–6 m across).
fn floor_plan(rng: &mut WorldRng, n: usize) -> Vec<Rect> {
    let area = n as f64 * rng.random_range(14.0..22.0);
    let aspect = rng.random_range(1.0..1.6);
    let w = (area * aspect).sqrt();
    let h = area / w;
    let mut rects = vec![Rect {
        x0: 0.0,
        y0: 0.0,
        x1: w,
        y1: h,
    }];
    while rects.len() < n {
        rects.sort_by(|a, b| b.area().total_cmp(&a.area()));
        let r = rects.remove(0);
        let t = rng.random_range(0.35..0.65);
        let (a, b) = if r.x1 - r.x0 >= r.y1 - r.y0 {
            let x = r.x0 + t * (r.x1 - r.x0);
            (Rect { x1: x, ..r }, Rect { x0: x, ..r })
        } else {
            let y = r.y0 + t * (r.y1 - r.y0);
            (Rect { y1: y, ..r }, Rect { y0: y, ..r })
        };
        rects.push(a);
        rects.push(b);
    }
    rects.sort_by(|a, b| {
        (a.y0, a.x0)
            .partial_cmp(&(b.y0, b.x0))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rects
}

/// Room types: the largest is the living room, then a kitchen, a bedroom and a bathroom,
/// then bedrooms and bathrooms mostly.
fn room_types(rng: &mut WorldRng, rects: &[Rect]) -> Vec<&'static str> {
    let mut order: Vec<usize> = (0..rects.len()).collect();
    order.sort_by(|&a, &b| rects[b].area().total_cmp(&rects[a].area()).then(a.cmp(&b)));
    let mut types = vec![""; rects.len()];
    let first = ["LivingRoom", "Kitchen", "Bedroom", "Bathroom"];
    for (k, &i) in order.iter().enumerate() {
        types[i] = if rects.len() == 1 {
            *["Kitchen", "LivingRoom", "Bedroom"]
                .choose(rng)
                .expect("non-empty")
        } else if k < first.len() {
            first[k]
        } else {
            let p: f64 = rng.random();
            if p < 0.5 {
                "Bedroom"
            } else if p < 0.8 {
                "Bathroom"
            } else if p < 0.95 {
                "LivingRoom"
            } else {
                "Kitchen"
            }
        };
    }
    types
}

fn room_id_name(t: &str) -> &'static str {
    match t {
        "Kitchen" => "kitchen",
        "LivingRoom" => "livingroom",
        "Bedroom" => "bedroom",
        _ => "bathroom",
    }
}

fn draft_house(
    rng: &mut WorldRng,
    seed: u64,
    n: usize,
    source: EnvironmentSource,
) -> Result<Draft> {
    let rects = floor_plan(rng, n);
    let types = room_types(rng, &rects);
    let rooms: Vec<Room> = rects
        .iter()
        .zip(&types)
        .enumerate()
        .map(|(i, (r, t))| Room {
            id: format!("room|{i}|{}", room_id_name(t)),
            room_type: t.to_string(),
            polygon: r.polygon(),
        })
        .collect();
    // Adjacent pairs with enough shared wall for a door.
    let mut adjacent = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if let Some((s, e)) = longest_shared_wall(&rooms[i].polygon, &rooms[j].polygon) {
                if s.distance(e) >= DOOR_WIDTH + 0.6 {
                    adjacent.push((i, j, s, e));
                }
            }
        }
    }
    // A random spanning tree (Kruskal on shuffled edges), plus a few extra doors.
    adjacent.shuffle(rng);
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        p[x] = r;
        r
    }
    let mut doors = Vec::new();
    for &(i, j, s, e) in &adjacent {
        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
        let extra = ri == rj && rng.random::<f64>() < 0.15;
        if ri != rj || extra {
            parent[ri] = rj;
            let len = s.distance(e);
            let (ux, uy) = ((e.x - s.x) / len, (e.y - s.y) / len);
            let t = rng.random_range(0.3 + DOOR_WIDTH / 2.0..=len - 0.3 - DOOR_WIDTH / 2.0);
            let half = DOOR_WIDTH / 2.0;
            doors.push(Door {
                id: format!("door|{i}|{j}"),
                rooms: [i, j],
                opening: [
                    Point2::new(s.x + ux * (t - half), s.y + uy * (t - half)),
                    Point2::new(s.x + ux * (t + half), s.y + uy * (t + half)),
                ],
            });
        }
    }
    let root = find(&mut parent, 0);
    if (0..n).any(|i| find(&mut parent, i) != root) {
        return Err(WorldError::Generation("floor plan is not connected".into()));
    }
    doors.sort_by_key(|d| d.rooms);
    let mut containers: Vec<ContainerDraft> = Vec::new();
    let mut taken_by_room: Vec<Vec<Vec<Point2>>> = vec![Vec::new(); n];
    for (ri, room) in rooms.iter().enumerate() {
        let zones: Vec<KeepClear> = doors
            .iter()
            .filter(|d| d.rooms.contains(&ri))
            .map(|d| KeepClear {
                center: Point2::new(
                    (d.opening[0].x + d.opening[1].x) / 2.0,
                    (d.opening[0].y + d.opening[1].y) / 2.0,
                ),
                radius: DOOR_WIDTH / 2.0 + 0.5,
            })
            .collect();
        let mut count_by_category = std::collections::BTreeMap::<&str, u32>::new();
        for item in furniture_of(&room.room_type) {
            if rng.random::<f64>() >= item.probability {
                continue;
            }
            let count = rng.random_range(item.count.0..=item.count.1);
            for _ in 0..count {
                let taken = &taken_by_room[ri];
                let Some(fp) = place(
                    rng,
                    &room.polygon,
                    item.size,
                    item.placement,
                    taken,
                    0.3,
                    &zones,
                    150,
                ) else {
                    if item.probability >= 1.0 {
                        return Err(WorldError::Generation(format!(
                            "cannot fit the {} in {} ({:.1} m²)",
                            item.category,
                            room.id,
                            polygon_area(&room.polygon)
                        )));
                    }
                    continue;
                };
                taken_by_room[ri].push(fp.clone());
                let k = count_by_category.entry(item.category).or_default();
                containers.push(ContainerDraft {
                    id: format!("{}|{ri}|{k}", item.category),
                    category: item.category.to_string(),
                    room: ri,
                    footprint: fp,
                    capacity: Some(HOME_CAPACITY),
                    attributes: container_attributes(item.category),
                });
                *k += 1;
            }
        }
    }
    let objects = place_objects(rng, &containers);
    let living = types.iter().position(|t| *t == "LivingRoom").unwrap_or(0);
    Ok(Draft {
        id: format!("home-s{seed}"),
        domain: Domain::Home,
        source,
        robot_hint: polygon_centroid(&rooms[living].polygon),
        rooms,
        doors,
        walls: None,
        containers,
        objects,
        task_seed: seed,
    })
}

/// How many objects a receptacle starts with: 0–4, 1.2 on average (ProcTHOR's houses have
/// about 1.4 per receptacle).
const OBJECT_COUNT_WEIGHTS: [f64; 5] = [0.35, 0.3, 0.2, 0.1, 0.05];

fn place_objects(rng: &mut WorldRng, containers: &[ContainerDraft]) -> Vec<MovableObject> {
    let cat = home_catalog();
    let categories: Vec<&str> = containers.iter().map(|c| c.category.as_str()).collect();
    let mut objects = Vec::new();
    let mut per_type = std::collections::BTreeMap::<String, u32>::new();
    for (ci, c) in containers.iter().enumerate() {
        let Some(entry) = cat.receptacles.get(&c.category) else {
            continue;
        };
        let choices: Vec<(&String, f64)> = entry.objects.iter().map(|(k, v)| (k, *v)).collect();
        let total: f64 = choices.iter().map(|c| c.1).sum();
        let mut u: f64 = rng.random();
        let mut k = 0;
        while k + 1 < OBJECT_COUNT_WEIGHTS.len() && u >= OBJECT_COUNT_WEIGHTS[k] {
            u -= OBJECT_COUNT_WEIGHTS[k];
            k += 1;
        }
        for _ in 0..k.min(c.capacity.unwrap_or(u32::MAX) as usize) {
            add_object(
                rng,
                ci,
                &choices,
                total,
                &categories,
                &mut per_type,
                &mut objects,
            );
        }
    }
    // Small houses get more objects until their placements reach the distribution's minimum
    // (or every receptacle is full), so that every house has at least 50 tasks where it can.
    let placements = |objects: &[MovableObject]| {
        objects
            .iter()
            .map(|o| o.allowed_containers.len())
            .sum::<usize>()
    };
    let mut load = vec![0u32; containers.len()];
    for o in &objects {
        load[o.home.expect("generated objects have homes")] += 1;
    }
    while placements(&objects) < crate::tasks::MIN_TASKS {
        let open: Vec<usize> = (0..containers.len())
            .filter(|&ci| {
                cat.receptacles.contains_key(&containers[ci].category) && load[ci] < HOME_CAPACITY
            })
            .collect();
        if open.is_empty() {
            break;
        }
        let ci = open[rng.random_range(0..open.len())];
        let entry = &cat.receptacles[&containers[ci].category];
        let choices: Vec<(&String, f64)> = entry.objects.iter().map(|(k, v)| (k, *v)).collect();
        let total: f64 = choices.iter().map(|c| c.1).sum();
        add_object(
            rng,
            ci,
            &choices,
            total,
            &categories,
            &mut per_type,
            &mut objects,
        );
        load[ci] += 1;
    }
    objects
}

/// Adds one object on container `ci`, its type drawn by weight from `choices`.
fn add_object(
    rng: &mut WorldRng,
    ci: usize,
    choices: &[(&String, f64)],
    total: f64,
    categories: &[&str],
    per_type: &mut std::collections::BTreeMap<String, u32>,
    objects: &mut Vec<MovableObject>,
) {
    let mut pick = rng.random::<f64>() * total;
    let mut t = choices[0].0;
    for (name, w) in choices {
        t = name;
        if pick < *w {
            break;
        }
        pick -= w;
    }
    let n = per_type.entry(t.clone()).or_default();
    objects.push(MovableObject {
        id: format!("{t}|{ci}|{n}"),
        category: t.clone(),
        attributes: object_attributes(t),
        home: Some(ci),
        allowed_containers: allowed_for(t, categories),
    });
    *n += 1;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourteen_rooms_connected_and_valid() {
        let env = generate(11, HomeSettings { rooms: Some(14) }).unwrap();
        assert_eq!(env.rooms.len(), 14);
        assert!(env.doors.len() >= 13);
        env.validate().unwrap();
        assert!(env.objects.iter().all(|o| !o.allowed_containers.is_empty()));
    }

    #[test]
    fn single_room_house() {
        let env = generate(2, HomeSettings { rooms: Some(1) }).unwrap();
        assert_eq!(env.rooms.len(), 1);
        env.validate().unwrap();
    }

    #[test]
    fn out_of_range_rooms_rejected() {
        assert!(generate(2, HomeSettings { rooms: Some(15) }).is_err());
        assert!(generate(2, HomeSettings { rooms: Some(0) }).is_err());
    }
}
