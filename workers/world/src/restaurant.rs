//! The restaurant generator: a kitchen and a serving room joined by a 2 m door, kitchen
//! appliances and shelves along the walls, serving tables, and the authors' movable items
//! with a scale knob for large restaurants.
use crate::assemble::{generate_with_attempts, ContainerDraft, Draft};
use crate::error::{Result, WorldError};
use crate::placement::{place, KeepClear, Placement};
use crate::rng::WorldRng;
use foresight_schema::geometry::{polygon_area, polygon_centroid};
use foresight_schema::{
    ContainerAttributes, Domain, Door, Environment, EnvironmentSource, MovableObject,
    ObjectAttributes, Point2, Room,
};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Width of the kitchen–serving-room door, metres.
pub const DOOR_WIDTH: f64 = 2.0;
/// Clearance kept free of furniture beyond the door's jambs, metres.
pub const DOOR_CLEARANCE: f64 = 1.0;
/// Gap kept between containers, metres.
pub const CONTAINER_GAP: f64 = 0.2;
/// Smallest and largest container side, metres.
pub const CONTAINER_SIDE: (f64, f64) = (0.5, 1.0);
/// Most categories a restaurant can have (the paper's 25).
pub const MAX_CATEGORIES: usize = 25;

/// The kitchen's containers (category, attributes), one of each, in placement order.
const KITCHEN: [(&str, ContainerAttributes); 10] = [
    ("fountain", attrs(true, false, false, false)),
    ("coffeemachine", attrs(false, true, false, false)),
    ("countertop", attrs(false, false, false, true)),
    ("breadshelf", attrs(false, false, false, false)),
    ("coffeeshelf", attrs(false, false, false, false)),
    ("spreadshelf", attrs(false, false, false, false)),
    ("cutleryshelf", attrs(false, false, false, false)),
    ("dishshelf", attrs(false, false, false, false)),
    ("cupshelf", attrs(false, false, false, false)),
    ("dishwasher", attrs(false, false, true, false)),
];

const fn attrs(water: bool, coffee: bool, wash: bool, prep: bool) -> ContainerAttributes {
    ContainerAttributes {
        water_source: water,
        coffee_machine: coffee,
        dishwasher: wash,
        prep_surface: prep,
        serving: false,
        openable: false,
    }
}

/// One movable category: name, flags, the container category it belongs on, and whether the
/// scale knob's `copies` multiplies it.
struct ItemKind {
    category: &'static str,
    attributes: ObjectAttributes,
    home: &'static str,
    base_count: u32,
    scales: bool,
}

const fn item(
    category: &'static str,
    home: &'static str,
    base_count: u32,
    scales: bool,
    flags: [bool; 9],
) -> ItemKind {
    let [pickable, washable, fillable, jar, container, slicable, spread, spreadable, liquid] =
        flags;
    ItemKind {
        category,
        attributes: ObjectAttributes {
            pickable,
            washable,
            fillable,
            jar,
            container,
            slicable,
            spread,
            spreadable,
            liquid,
        },
        home,
        base_count,
        scales,
    }
}

// Flags: pickable, washable, fillable, jar, container, slicable, spread, spreadable, liquid.
/// The authors' 12 items (`../shared/data/restaurant/movables.json`) as 8 categories.
const BASE_ITEMS: [ItemKind; 8] = [
    item(
        "bowl",
        "dishshelf",
        1,
        true,
        [true, true, false, false, true, false, false, false, false],
    ),
    item(
        "mug",
        "cupshelf",
        2,
        true,
        [true, true, true, false, false, false, false, false, false],
    ),
    item(
        "jar",
        "fountain",
        2,
        true,
        [true, false, true, true, false, false, false, false, false],
    ),
    item(
        "orangespread",
        "spreadshelf",
        1,
        false,
        [true, false, false, false, false, false, true, false, false],
    ),
    item(
        "knife",
        "cutleryshelf",
        1,
        true,
        [true, true, false, false, false, false, false, false, false],
    ),
    item(
        "cup",
        "cupshelf",
        2,
        true,
        [true, true, true, false, false, false, false, false, false],
    ),
    item(
        "coffeegrinds",
        "coffeeshelf",
        1,
        false,
        [true, false, false, false, false, false, false, false, false],
    ),
    item(
        "bread",
        "breadshelf",
        1,
        false,
        [true, false, false, false, false, false, false, true, false],
    ),
];
/// The apple is listed apart so that the 12 authors' items keep their order in ids.
const APPLE: ItemKind = item(
    "apple",
    "countertop",
    1,
    false,
    [true, false, false, false, false, true, false, false, false],
);
/// Further categories, added in this order by `extra_categories` (up to 25 in all).
const EXTRA_ITEMS: [ItemKind; 16] = [
    item(
        "plate",
        "dishshelf",
        1,
        true,
        [true, true, false, false, true, false, false, false, false],
    ),
    item(
        "fork",
        "cutleryshelf",
        1,
        true,
        [true, true, false, false, false, false, false, false, false],
    ),
    item(
        "spoon",
        "cutleryshelf",
        1,
        true,
        [true, true, false, false, false, false, false, false, false],
    ),
    item(
        "glass",
        "cupshelf",
        1,
        true,
        [true, true, true, false, false, false, false, false, false],
    ),
    item(
        "banana",
        "countertop",
        1,
        false,
        [true, false, false, false, false, true, false, false, false],
    ),
    item(
        "orange",
        "countertop",
        1,
        false,
        [true, false, false, false, false, true, false, false, false],
    ),
    item(
        "butter",
        "spreadshelf",
        1,
        false,
        [true, false, false, false, false, false, true, false, false],
    ),
    item(
        "jam",
        "spreadshelf",
        1,
        false,
        [true, false, false, false, false, false, true, false, false],
    ),
    item(
        "bagel",
        "breadshelf",
        1,
        false,
        [true, false, false, false, false, false, false, true, false],
    ),
    item(
        "milk",
        "coffeeshelf",
        1,
        false,
        [true, false, false, false, false, false, false, false, true],
    ),
    item(
        "sugarjar",
        "coffeeshelf",
        1,
        false,
        [true, false, false, false, false, false, false, false, false],
    ),
    item(
        "teapot",
        "cupshelf",
        1,
        false,
        [true, true, true, false, false, false, false, false, false],
    ),
    item(
        "tray",
        "dishshelf",
        1,
        false,
        [true, true, false, false, false, false, false, false, false],
    ),
    item(
        "saucer",
        "dishshelf",
        1,
        true,
        [true, true, false, false, false, false, false, false, false],
    ),
    item(
        "napkin",
        "cutleryshelf",
        1,
        false,
        [true, false, false, false, false, false, false, false, false],
    ),
    item(
        "pitcher",
        "fountain",
        1,
        false,
        [true, true, true, false, false, false, false, false, false],
    ),
];

/// Movable categories with no extras: the authors' 12 items come in 9 categories.
pub const BASE_CATEGORIES: usize = BASE_ITEMS.len() + 1;

/// The scale knob of the restaurant generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestaurantSettings {
    /// Number of serving tables (the authors: 3).
    pub serving_tables: u32,
    /// Copies of each scalable item kind (cups, mugs, bowls, knives, jars, ...); 1 = the
    /// authors' 12 items.
    pub copies: u32,
    /// Extra movable categories beyond the authors' 9 (at most 16, for 25 in all).
    pub extra_categories: u32,
}

impl Default for RestaurantSettings {
    fn default() -> Self {
        Self {
            serving_tables: 3,
            copies: 1,
            extra_categories: 0,
        }
    }
}

impl RestaurantSettings {
    /// A large-scale restaurant: 8 tables, 3 copies, all 25 categories.
    pub fn large() -> Self {
        Self {
            serving_tables: 8,
            copies: 3,
            extra_categories: EXTRA_ITEMS.len() as u32,
        }
    }

    fn check(&self) -> Result<()> {
        if self.serving_tables == 0 || self.serving_tables > 64 {
            return Err(WorldError::Generation(format!(
                "serving_tables must be 1..=64, got {}",
                self.serving_tables
            )));
        }
        if self.copies == 0 || self.copies > 16 {
            return Err(WorldError::Generation(format!(
                "copies must be 1..=16, got {}",
                self.copies
            )));
        }
        if self.extra_categories as usize > EXTRA_ITEMS.len() {
            return Err(WorldError::Generation(format!(
                "extra_categories must be at most {} ({} categories in all), got {}",
                EXTRA_ITEMS.len(),
                MAX_CATEGORIES,
                self.extra_categories
            )));
        }
        Ok(())
    }
}

/// One restaurant layout in the authors' format: kitchen and serving-room outlines.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Kitchen outline, metres.
    pub kitchen: Vec<Point2>,
    /// Serving-room outline, metres.
    pub serving: Vec<Point2>,
}

#[derive(Deserialize)]
struct XyzPoint {
    x: f64,
    #[allow(dead_code)]
    y: f64,
    z: f64,
}

/// Reads a layout file in the authors' format: `[[kitchen_polygon, serving_polygon], ...]`,
/// points `{x, y, z}` in metres with x/z the floor plane.
pub fn load_layouts(path: &Path) -> Result<Vec<Layout>> {
    let raw: Vec<Vec<Vec<XyzPoint>>> = foresight_schema::read_json_file(path)?;
    let bad = |message: String| WorldError::BadInput {
        path: path.to_owned(),
        message,
    };
    if raw.is_empty() {
        return Err(bad("the file holds no layouts".into()));
    }
    raw.into_iter()
        .enumerate()
        .map(|(i, rooms)| {
            if rooms.len() != 2 {
                return Err(bad(format!(
                    "layout {i} has {} polygons, expected 2 (kitchen, serving room)",
                    rooms.len()
                )));
            }
            let mut polys = rooms.into_iter().map(|poly| {
                poly.into_iter()
                    .map(|p| Point2::new(p.x, p.z))
                    .collect::<Vec<_>>()
            });
            let (kitchen, serving) = (
                polys.next().unwrap_or_default(),
                polys.next().unwrap_or_default(),
            );
            for (name, poly) in [("kitchen", &kitchen), ("serving room", &serving)] {
                if poly.len() < 3 || polygon_area(poly) < 1.0 {
                    return Err(bad(format!("layout {i}: the {name} polygon is degenerate")));
                }
                if poly.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
                    return Err(bad(format!(
                        "layout {i}: the {name} polygon has a non-finite point"
                    )));
                }
            }
            Ok(Layout { kitchen, serving })
        })
        .collect()
}

/// Where layouts come from.
pub enum LayoutSource<'a> {
    /// Drawn procedurally from the seed.
    Procedural,
    /// Sampled (by the seed) from a loaded layout file.
    File {
        /// The file as given by the user (recorded in the environment's source).
        path: &'a str,
        /// Its layouts.
        layouts: &'a [Layout],
    },
}

/// Attempts per seed before giving up (each attempt draws a new layout or furnishing).
const ATTEMPTS: u64 = 24;

/// Generates a restaurant from `seed`; the same inputs give the same environment.
pub fn generate(
    seed: u64,
    settings: RestaurantSettings,
    layouts: LayoutSource<'_>,
) -> Result<Environment> {
    settings.check()?;
    let settings_json = serde_json::to_value(settings).expect("settings serialise");
    generate_with_attempts(seed, "restaurant", ATTEMPTS, |rng| {
        let (layout, source) = match &layouts {
            LayoutSource::Procedural => (
                procedural_layout(rng, settings),
                EnvironmentSource::Generated {
                    generator: "restaurant".into(),
                    seed,
                    settings: settings_json.clone(),
                },
            ),
            LayoutSource::File { path, layouts } => {
                let index = rng.random_range(0..layouts.len());
                (
                    layouts[index].clone(),
                    EnvironmentSource::Layout {
                        file: path.to_string(),
                        index,
                        seed,
                        settings: settings_json.clone(),
                    },
                )
            }
        };
        furnish(rng, seed, &layout, settings, source)
    })
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point2> {
    vec![
        Point2::new(x0, y0),
        Point2::new(x1, y0),
        Point2::new(x1, y1),
        Point2::new(x0, y1),
    ]
}

/// A kitchen rectangle with the serving room to its east, sharing at least 3 m of wall; the
/// serving room grows with the number of tables.
fn procedural_layout(rng: &mut WorldRng, settings: RestaurantSettings) -> Layout {
    let kw: f64 = rng.random_range(4.5..7.0);
    let kd: f64 = rng.random_range(5.5..8.5);
    let need = 8.0 + 3.2 * settings.serving_tables as f64;
    let sd = rng.random_range(4.5f64..kd.max(4.6)).max(3.5);
    let sw = (need / sd).max(rng.random_range(3.5..6.0));
    let sd = sd.max(need.sqrt().min(kd));
    let overlap_min = 3.0f64.min(sd).min(kd);
    let off = rng.random_range(-(sd - overlap_min).max(0.0)..=(kd - overlap_min).max(0.0));
    Layout {
        kitchen: rect(0.0, 0.0, kw, kd),
        serving: rect(kw, off, kw + sw, off + sd),
    }
}

/// The longest stretch of wall the two outlines share, as a segment.
pub fn longest_shared_wall(a: &[Point2], b: &[Point2]) -> Option<(Point2, Point2)> {
    const TOL: f64 = 0.02;
    let mut best: Option<(f64, Point2, Point2)> = None;
    for i in 0..a.len() {
        let (p, q) = (a[i], a[(i + 1) % a.len()]);
        let len = p.distance(q);
        if len < 1e-9 {
            continue;
        }
        let (ux, uy) = ((q.x - p.x) / len, (q.y - p.y) / len);
        for j in 0..b.len() {
            let (r, s) = (b[j], b[(j + 1) % b.len()]);
            // Both ends of the other edge must lie on this edge's line.
            let off = |v: Point2| ((v.x - p.x) * uy - (v.y - p.y) * ux).abs();
            if off(r) > TOL || off(s) > TOL {
                continue;
            }
            let proj = |v: Point2| (v.x - p.x) * ux + (v.y - p.y) * uy;
            let (t0, t1) = {
                let (x, y) = (proj(r), proj(s));
                (x.min(y).max(0.0), x.max(y).min(len))
            };
            if t1 - t0 > best.map_or(1e-6, |b| b.0) {
                let at = |t: f64| Point2::new(p.x + ux * t, p.y + uy * t);
                best = Some((t1 - t0, at(t0), at(t1)));
            }
        }
    }
    best.map(|(_, s, e)| (s, e))
}

fn furnish(
    rng: &mut WorldRng,
    seed: u64,
    layout: &Layout,
    settings: RestaurantSettings,
    source: EnvironmentSource,
) -> Result<Draft> {
    let rooms = vec![
        Room {
            id: "kitchen".into(),
            room_type: "Kitchen".into(),
            polygon: layout.kitchen.clone(),
        },
        Room {
            id: "servingroom".into(),
            room_type: "ServingRoom".into(),
            polygon: layout.serving.clone(),
        },
    ];
    let (s, e) = longest_shared_wall(&layout.kitchen, &layout.serving)
        .ok_or_else(|| WorldError::Generation("kitchen and serving room share no wall".into()))?;
    let wall = s.distance(e);
    let width = DOOR_WIDTH.min(wall - 0.3);
    if width < 0.8 {
        return Err(WorldError::Generation(format!(
            "shared wall of {wall:.2} m is too short for a door"
        )));
    }
    let mid = Point2::new((s.x + e.x) / 2.0, (s.y + e.y) / 2.0);
    let (ux, uy) = ((e.x - s.x) / wall, (e.y - s.y) / wall);
    let half = width / 2.0;
    let door = Door {
        id: "door|kitchen|servingroom".into(),
        rooms: [0, 1],
        opening: [
            Point2::new(mid.x - ux * half, mid.y - uy * half),
            Point2::new(mid.x + ux * half, mid.y + uy * half),
        ],
    };
    let keep_clear = [KeepClear {
        center: mid,
        radius: half + DOOR_CLEARANCE,
    }];
    let mut containers: Vec<ContainerDraft> = Vec::new();
    let mut taken: Vec<Vec<Point2>> = Vec::new();
    let mut side = || rng.random_range(CONTAINER_SIDE.0..=CONTAINER_SIDE.1);
    let mut sizes: Vec<(f64, f64)> = Vec::new();
    for _ in 0..KITCHEN.len() + settings.serving_tables as usize {
        let w = side();
        let d = side();
        sizes.push((w, d));
    }
    for (k, (category, attributes)) in KITCHEN.iter().enumerate() {
        let fp = place(
            rng,
            &layout.kitchen,
            sizes[k],
            Placement::AgainstWall,
            &taken,
            CONTAINER_GAP,
            &keep_clear,
            400,
        )
        .ok_or_else(|| {
            WorldError::Generation(format!("cannot fit the {category} in the kitchen"))
        })?;
        taken.push(fp.clone());
        containers.push(ContainerDraft {
            id: format!("{category}|0"),
            category: category.to_string(),
            room: 0,
            footprint: fp,
            capacity: None,
            attributes: *attributes,
        });
    }
    for t in 0..settings.serving_tables as usize {
        let size = sizes[KITCHEN.len() + t];
        let fp = place(
            rng,
            &layout.serving,
            size,
            Placement::FreeStanding,
            &taken,
            1.0,
            &keep_clear,
            400,
        )
        .or_else(|| {
            place(
                rng,
                &layout.serving,
                size,
                Placement::AgainstWall,
                &taken,
                CONTAINER_GAP + 0.4,
                &keep_clear,
                400,
            )
        })
        .ok_or_else(|| {
            WorldError::Generation(format!(
                "cannot fit serving table {} of {}",
                t + 1,
                settings.serving_tables
            ))
        })?;
        taken.push(fp.clone());
        containers.push(ContainerDraft {
            id: format!("servingtable|{}", t + 1),
            category: "servingtable".into(),
            room: 1,
            footprint: fp,
            capacity: None,
            attributes: ContainerAttributes {
                serving: true,
                ..Default::default()
            },
        });
    }
    let objects = items(&containers, settings);
    // The centroid may fall outside an L-shaped room or on a table: `assemble` snaps it to
    // the nearest free cell.
    let robot_hint = polygon_centroid(&layout.serving);
    Ok(Draft {
        id: format!("restaurant-s{seed}"),
        domain: Domain::Restaurant,
        source,
        rooms,
        doors: vec![door],
        walls: None,
        containers,
        objects,
        robot_hint,
        task_seed: seed,
    })
}

/// Which containers an item may rest on: appliances take only what they work on.
fn allowed(kind: &ItemKind, containers: &[ContainerDraft]) -> Vec<usize> {
    let a = kind.attributes;
    containers
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            if c.attributes.coffee_machine {
                // Cups and mugs to fill, a jar of water and the grinds to brew with.
                a.fillable || kind.category == "coffeegrinds"
            } else if c.attributes.dishwasher {
                a.washable
            } else if c.attributes.water_source {
                a.fillable
            } else {
                true
            }
        })
        .map(|(i, _)| i)
        .collect()
}

fn items(containers: &[ContainerDraft], settings: RestaurantSettings) -> Vec<MovableObject> {
    let kinds = BASE_ITEMS
        .iter()
        .chain(std::iter::once(&APPLE))
        .chain(EXTRA_ITEMS.iter().take(settings.extra_categories as usize));
    let mut out = Vec::new();
    for kind in kinds {
        let count = kind.base_count * if kind.scales { settings.copies } else { 1 };
        let home = containers.iter().position(|c| c.category == kind.home);
        let allowed = allowed(kind, containers);
        for n in 1..=count {
            out.push(MovableObject {
                id: format!("{}|{n}", kind.category),
                category: kind.category.to_string(),
                attributes: kind.attributes,
                home,
                allowed_containers: allowed.clone(),
            });
        }
    }
    out
}

/// Every category a restaurant can contain: the kitchen's containers, the serving table and
/// all movable categories (with every extra); the scene-graph vocabulary is built from these.
pub fn all_categories() -> Vec<&'static str> {
    KITCHEN
        .iter()
        .map(|(c, _)| *c)
        .chain(std::iter::once("servingtable"))
        .chain(
            BASE_ITEMS
                .iter()
                .chain(std::iter::once(&APPLE))
                .chain(EXTRA_ITEMS.iter())
                .map(|k| k.category),
        )
        .collect()
}

/// The room types of a restaurant.
pub const ROOM_TYPES: [&str; 2] = ["Kitchen", "ServingRoom"];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_restaurant_has_the_authors_twelve_items() {
        let env = generate(3, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
        assert_eq!(env.objects.len(), 12);
        assert_eq!(env.containers.len(), 13);
        assert_eq!(env.rooms.len(), 2);
        env.validate().unwrap();
    }

    #[test]
    fn large_restaurant_has_25_categories() {
        let env = generate(5, RestaurantSettings::large(), LayoutSource::Procedural).unwrap();
        let cats: std::collections::BTreeSet<_> = env.objects.iter().map(|o| &o.category).collect();
        assert_eq!(cats.len(), MAX_CATEGORIES);
        assert!(env.containers.len() >= 18 && env.objects.len() >= 40);
    }

    #[test]
    fn shared_wall_of_adjacent_rectangles() {
        let (s, e) =
            longest_shared_wall(&rect(0.0, 0.0, 4.0, 6.0), &rect(4.0, 1.0, 8.0, 5.0)).unwrap();
        assert!((s.distance(e) - 4.0).abs() < 1e-9);
        assert!((s.x - 4.0).abs() < 1e-9 && (e.x - 4.0).abs() < 1e-9);
    }

    #[test]
    fn bad_settings_are_rejected() {
        let s = RestaurantSettings {
            extra_categories: 40,
            ..Default::default()
        };
        assert!(generate(1, s, LayoutSource::Procedural).is_err());
    }
}
