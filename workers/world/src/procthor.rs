//! Importing ProcTHOR houses (single JSON files, or `.jsonl` / `.jsonl.gz` collections as
//! ProcTHOR-10K ships them) into environments.
//!
//! Rooms come from `floorPolygon`, doors from `doors[]` (interior ones, placed on their wall
//! by `holePolygon`; paired `empty` walls become open passages), walls from the non-empty
//! `walls[]`, top-level receptacles become containers and their pickable `children`
//! movable objects. Footprints are the category's default size, rotated by the object's yaw
//! and grown to cover its children. Unknown asset types are reported, not fatal.
use crate::assemble::{assemble, ContainerDraft, Draft};
use crate::catalog::{canonical_type, home_catalog, HOME_CAPACITY};
use crate::error::{Result, WorldError};
use crate::home::{allowed_for, container_attributes, default_size, object_attributes};
use foresight_schema::geometry::{point_in_polygon, point_segment_distance};
use foresight_schema::{Domain, Door, Environment, EnvironmentSource, MovableObject, Point2, Room};
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

#[derive(Debug, Deserialize)]
struct Xyz {
    x: f64,
    #[serde(default)]
    y: f64,
    z: f64,
}

/// The parts of a ProcTHOR house JSON the importer reads.
#[derive(Debug, Deserialize)]
pub struct House {
    rooms: Vec<HouseRoom>,
    #[serde(default)]
    doors: Vec<HouseDoor>,
    #[serde(default)]
    walls: Vec<HouseWall>,
    #[serde(default)]
    objects: Vec<HouseObject>,
    #[serde(default)]
    metadata: Option<HouseMetadata>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct HouseRoom {
    id: String,
    room_type: String,
    floor_polygon: Vec<Xyz>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct HouseDoor {
    id: String,
    room0: String,
    room1: String,
    wall0: String,
    hole_polygon: Vec<Xyz>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct HouseWall {
    id: String,
    polygon: Vec<Xyz>,
    #[serde(default)]
    room_id: Option<String>,
    /// An open passage: no physical wall stands here.
    #[serde(default)]
    empty: bool,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
struct HouseObject {
    id: String,
    #[serde(default)]
    asset_id: String,
    position: Xyz,
    #[serde(default)]
    rotation: Option<Xyz>,
    #[serde(default)]
    children: Vec<HouseObject>,
}

#[derive(Debug, Deserialize)]
struct HouseMetadata {
    agent: Option<Agent>,
}

#[derive(Debug, Deserialize)]
struct Agent {
    position: Xyz,
}

/// Reads house `index` from a `.json` file (index must be 0), or line `index` of a `.jsonl`
/// or `.jsonl.gz` collection.
pub fn read_house(path: &Path, index: usize) -> Result<House> {
    let name = path.to_string_lossy();
    let is_gz = name.ends_with(".gz");
    let is_lines = name.ends_with(".jsonl") || name.ends_with(".jsonl.gz");
    let file = std::fs::File::open(path).map_err(|source| {
        WorldError::Schema(foresight_schema::SchemaError::Io {
            path: path.to_owned(),
            source,
        })
    })?;
    let reader: Box<dyn Read> = if is_gz {
        Box::new(flate2::read::GzDecoder::new(file))
    } else {
        Box::new(file)
    };
    let bad = |message: String| WorldError::BadInput {
        path: path.to_owned(),
        message,
    };
    if !is_lines {
        if index != 0 {
            return Err(bad(format!(
                "--index {index} given, but the file holds a single house"
            )));
        }
        let mut bytes = Vec::new();
        BufReader::new(reader)
            .read_to_end(&mut bytes)
            .map_err(|e| bad(format!("cannot read: {e}")))?;
        return Ok(foresight_schema::io::parse_json(path, &bytes)?);
    }
    let mut seen = 0;
    for line in BufReader::new(reader).lines() {
        let line = line.map_err(|e| bad(format!("cannot read line {}: {e}", seen + 1)))?;
        if line.trim().is_empty() {
            continue;
        }
        if seen == index {
            return serde_json::from_str(&line).map_err(|e| {
                bad(format!(
                    "house {index} (line {}), column {}: {e}",
                    seen + 1,
                    e.column()
                ))
            });
        }
        seen += 1;
    }
    Err(bad(format!(
        "--index {index} is out of range: the collection holds {seen} houses"
    )))
}

/// What an import produced beyond the environment: the asset types that were skipped.
#[derive(Debug, Clone, Default)]
pub struct ImportReport {
    /// Asset ids (types) we do not know, with how often each occurred.
    pub unknown: BTreeMap<String, usize>,
}

fn wall_base(wall: &HouseWall) -> Option<(Point2, Point2)> {
    let min_y = wall
        .polygon
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    let base: Vec<Point2> = wall
        .polygon
        .iter()
        .filter(|p| (p.y - min_y).abs() < 1e-6)
        .map(|p| Point2::new(p.x, p.z))
        .collect();
    let (a, b) = (*base.first()?, *base.get(1)?);
    (a.distance(b) > 1e-6).then_some((a, b))
}

/// The start and end of a wall from its id `wall|room|x0|z0|x1|z1`, when its record is absent.
fn wall_from_id(id: &str) -> Option<(Point2, Point2)> {
    let parts: Vec<&str> = id.split('|').collect();
    if parts.len() < 6 {
        return None;
    }
    let n: Vec<f64> = parts[parts.len() - 4..]
        .iter()
        .filter_map(|s| s.parse().ok())
        .collect();
    (n.len() == 4).then(|| (Point2::new(n[0], n[1]), Point2::new(n[2], n[3])))
}

/// A wall segment's end points at millimetre precision, smaller end first.
type SegmentKey = ((i64, i64), (i64, i64));

/// Converts a parsed house into an environment (id `env_id`, tasks seeded by `task_seed`).
pub fn import_house(
    house: &House,
    env_id: &str,
    source_file: &str,
    index: usize,
    task_seed: u64,
) -> Result<(Environment, ImportReport)> {
    let bad = |message: String| WorldError::BadInput {
        path: source_file.into(),
        message,
    };
    let rooms: Vec<Room> = house
        .rooms
        .iter()
        .map(|r| Room {
            id: r.id.clone(),
            room_type: r.room_type.clone(),
            polygon: r
                .floor_polygon
                .iter()
                .map(|p| Point2::new(p.x, p.z))
                .collect(),
        })
        .collect();
    if rooms.is_empty() {
        return Err(bad("house has no rooms".into()));
    }
    if let Some(r) = rooms.iter().find(|r| r.polygon.len() < 3) {
        return Err(bad(format!("room {} has fewer than 3 floor points", r.id)));
    }
    let room_index: BTreeMap<&str, usize> = rooms
        .iter()
        .enumerate()
        .map(|(i, r)| (r.id.as_str(), i))
        .collect();
    let walls: BTreeMap<&str, &HouseWall> =
        house.walls.iter().map(|w| (w.id.as_str(), w)).collect();
    let mut doors = Vec::new();
    for d in &house.doors {
        if d.room0 == d.room1 {
            continue; // an exterior door
        }
        let (Some(&r0), Some(&r1)) = (
            room_index.get(d.room0.as_str()),
            room_index.get(d.room1.as_str()),
        ) else {
            return Err(bad(format!(
                "door {} joins unknown rooms {} and {}",
                d.id, d.room0, d.room1
            )));
        };
        let (a, b) = walls
            .get(d.wall0.as_str())
            .and_then(|w| wall_base(w))
            .or_else(|| wall_from_id(&d.wall0))
            .ok_or_else(|| {
                bad(format!(
                    "door {} is on wall {}, which is missing",
                    d.id, d.wall0
                ))
            })?;
        if d.hole_polygon.len() < 2 {
            return Err(bad(format!("door {} has no hole polygon", d.id)));
        }
        let len = a.distance(b);
        let (ux, uy) = ((b.x - a.x) / len, (b.y - a.y) / len);
        let (t0, t1) = (
            d.hole_polygon[0].x.min(d.hole_polygon[1].x),
            d.hole_polygon[0].x.max(d.hole_polygon[1].x),
        );
        doors.push(Door {
            id: d.id.clone(),
            rooms: [r0, r1],
            opening: [
                Point2::new(a.x + ux * t0, a.y + uy * t0),
                Point2::new(a.x + ux * t1, a.y + uy * t1),
            ],
        });
    }
    // Physical walls, each once; paired empty walls of two rooms are open passages.
    let key = |p: Point2| ((p.x * 1000.0).round() as i64, (p.y * 1000.0).round() as i64);
    let mut wall_keys = BTreeSet::new();
    let mut walls = Vec::new();
    let mut open_sides: BTreeMap<SegmentKey, Vec<(usize, Point2, Point2)>> = BTreeMap::new();
    for w in &house.walls {
        let Some((a, b)) = wall_base(w) else { continue };
        let k = if key(a) < key(b) {
            (key(a), key(b))
        } else {
            (key(b), key(a))
        };
        if w.empty {
            if let Some(&r) = w.room_id.as_deref().and_then(|r| room_index.get(r)) {
                open_sides.entry(k).or_default().push((r, a, b));
            }
        } else if wall_keys.insert(k) {
            walls.push([a, b]);
        }
    }
    for sides in open_sides.values() {
        for (n, pair) in sides.windows(2).enumerate() {
            let ((r0, a, b), (r1, _, _)) = (pair[0], pair[1]);
            if r0 != r1 {
                doors.push(Door {
                    id: format!("open|{}|{}|{n}", rooms[r0].id, rooms[r1].id),
                    rooms: [r0, r1],
                    opening: [a, b],
                });
            }
        }
    }
    let catalog = home_catalog();
    let mut report = ImportReport::default();
    let mut containers: Vec<ContainerDraft> = Vec::new();
    let mut pending: Vec<(String, String, usize)> = Vec::new();
    let mut ids = BTreeSet::new();
    for o in &house.objects {
        let Some(t) = canonical_type(&o.id, &o.asset_id) else {
            *report.unknown.entry(o.asset_id.clone()).or_default() += 1;
            continue;
        };
        if !catalog.is_receptacle(&t) {
            continue;
        }
        if !ids.insert(o.id.clone()) {
            return Err(bad(format!("duplicate object id {}", o.id)));
        }
        let ci = containers.len();
        let center = Point2::new(o.position.x, o.position.z);
        let room = room_at(&rooms, center);
        let yaw = o.rotation.as_ref().map_or(0.0, |r| r.y);
        let footprint = covering_footprint(center, default_size(&t), -yaw, &o.children);
        containers.push(ContainerDraft {
            id: o.id.clone(),
            category: t.clone(),
            room,
            footprint,
            capacity: Some(HOME_CAPACITY),
            attributes: container_attributes(&t),
        });
        let mut stack: Vec<&HouseObject> = o.children.iter().collect();
        while let Some(child) = stack.pop() {
            stack.extend(child.children.iter());
            match canonical_type(&child.id, &child.asset_id) {
                Some(ct) if catalog.is_pickable(&ct) => pending.push((child.id.clone(), ct, ci)),
                Some(_) => {}
                None => *report.unknown.entry(child.asset_id.clone()).or_default() += 1,
            }
        }
    }
    let categories: Vec<&str> = containers.iter().map(|c| c.category.as_str()).collect();
    let mut objects = Vec::new();
    for (id, t, ci) in pending {
        if !ids.insert(id.clone()) {
            return Err(bad(format!("duplicate object id {id}")));
        }
        let mut allowed = allowed_for(&t, &categories);
        if !allowed.contains(&ci) {
            // ProcTHOR put it there, so it fits there, whatever the table says.
            allowed.push(ci);
            allowed.sort_unstable();
        }
        objects.push(MovableObject {
            id,
            category: t.clone(),
            attributes: object_attributes(&t),
            home: Some(ci),
            allowed_containers: allowed,
        });
    }
    let robot_hint = house
        .metadata
        .as_ref()
        .and_then(|m| m.agent.as_ref())
        .map(|a| Point2::new(a.position.x, a.position.z))
        .unwrap_or_else(|| foresight_schema::geometry::polygon_centroid(&rooms[0].polygon));
    let draft = Draft {
        id: env_id.to_string(),
        domain: Domain::Home,
        source: EnvironmentSource::Procthor {
            file: source_file.to_string(),
            index,
            unknown_assets: report.unknown.keys().cloned().collect(),
        },
        rooms,
        doors,
        walls: Some(walls),
        containers,
        objects,
        robot_hint,
        task_seed,
    };
    Ok((assemble(draft)?, report))
}

/// Reads and imports house `index` of `path`.
pub fn import(path: &Path, index: usize, task_seed: u64) -> Result<(Environment, ImportReport)> {
    let house = read_house(path, index)?;
    let stem = path
        .file_name()
        .map(|s| {
            s.to_string_lossy()
                .split('.')
                .next()
                .unwrap_or("house")
                .to_string()
        })
        .unwrap_or_else(|| "house".into());
    let id = if index == 0 {
        format!("procthor-{stem}")
    } else {
        format!("procthor-{stem}-{index}")
    };
    import_house(&house, &id, &path.to_string_lossy(), index, task_seed)
}

/// The room containing `p`, or the one whose outline is nearest.
fn room_at(rooms: &[Room], p: Point2) -> usize {
    if let Some(i) = rooms.iter().position(|r| point_in_polygon(p, &r.polygon)) {
        return i;
    }
    let dist = |r: &Room| {
        let m = r.polygon.len();
        (0..m)
            .map(|k| point_segment_distance(p, r.polygon[k], r.polygon[(k + 1) % m]).0)
            .fold(f64::INFINITY, f64::min)
    };
    (0..rooms.len())
        .min_by(|&a, &b| dist(&rooms[a]).total_cmp(&dist(&rooms[b])))
        .unwrap_or(0)
}

/// A rectangle of at least `size` around `center`, rotated by `rotation_deg`, grown (in its own
/// frame) to cover the floor positions of the children resting on it.
fn covering_footprint(
    center: Point2,
    size: (f64, f64),
    rotation_deg: f64,
    children: &[HouseObject],
) -> Vec<Point2> {
    let (s, c) = rotation_deg.to_radians().sin_cos();
    let (mut hw, mut hd) = (size.0 / 2.0, size.1 / 2.0);
    for ch in children {
        let (dx, dy) = (ch.position.x - center.x, ch.position.z - center.y);
        // Into the rectangle's frame (inverse rotation).
        let (lx, ly) = (dx * c + dy * s, -dx * s + dy * c);
        hw = hw.max(lx.abs() + 0.05);
        hd = hd.max(ly.abs() + 0.05);
    }
    foresight_schema::geometry::rectangle(center, (2.0 * hw, 2.0 * hd), rotation_deg)
}
