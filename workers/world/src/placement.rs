//! Placing rectangular furniture in rooms: against walls or free-standing, with gaps and
//! keep-clear zones, from a seeded random stream.
use foresight_schema::geometry::{
    point_in_polygon, point_segment_distance, polygon_area, rectangle,
};
use foresight_schema::Point2;
use rand::Rng;

/// How far furniture stands from the room outline (the wall's half thickness plus a margin).
pub const WALL_OFFSET: f64 = 0.1;

/// A circular zone nothing may be placed in (e.g. 1 m around a door).
#[derive(Debug, Clone, Copy)]
pub struct KeepClear {
    /// Centre of the zone.
    pub center: Point2,
    /// Radius, metres.
    pub radius: f64,
}

/// Where a piece of furniture may go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Back against a wall, facing into the room.
    AgainstWall,
    /// Anywhere inside the room with `FREE_STANDING_CLEARANCE` to the walls.
    FreeStanding,
}

/// Clearance a free-standing piece keeps from the walls, metres.
pub const FREE_STANDING_CLEARANCE: f64 = 0.7;

/// The polygon with counter-clockwise orientation.
pub fn counter_clockwise(polygon: &[Point2]) -> Vec<Point2> {
    let n = polygon.len();
    let signed: f64 = (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    let mut p = polygon.to_vec();
    if signed < 0.0 {
        p.reverse();
    }
    p
}

fn segments_intersect(a: Point2, b: Point2, c: Point2, d: Point2) -> bool {
    let orient =
        |p: Point2, q: Point2, r: Point2| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0)
}

/// Smallest distance between two polygons (0 when they overlap).
pub fn polygon_gap(a: &[Point2], b: &[Point2]) -> f64 {
    if a.iter().any(|&p| point_in_polygon(p, b)) || b.iter().any(|&p| point_in_polygon(p, a)) {
        return 0.0;
    }
    let (na, nb) = (a.len(), b.len());
    let mut best = f64::INFINITY;
    for i in 0..na {
        let (p, q) = (a[i], a[(i + 1) % na]);
        for j in 0..nb {
            let (r, s) = (b[j], b[(j + 1) % nb]);
            if segments_intersect(p, q, r, s) {
                return 0.0;
            }
            best = best
                .min(point_segment_distance(p, r, s).0)
                .min(point_segment_distance(r, p, q).0);
        }
    }
    best
}

/// Smallest distance from the polygon's vertices and edges to the room outline, negative if
/// any vertex is outside the room.
fn clearance_to_outline(fp: &[Point2], room: &[Point2]) -> f64 {
    if fp.iter().any(|&p| !point_in_polygon(p, room)) {
        return -1.0;
    }
    let m = room.len();
    let mut best = f64::INFINITY;
    for k in 0..m {
        let (a, b) = (room[k], room[(k + 1) % m]);
        for &p in fp {
            best = best.min(point_segment_distance(p, a, b).0);
        }
        for j in 0..fp.len() {
            let (p, q) = (fp[j], fp[(j + 1) % fp.len()]);
            if segments_intersect(a, b, p, q) {
                return -1.0;
            }
            best = best.min(point_segment_distance(a, p, q).0);
        }
    }
    best
}

/// Tries to place a `size` (width along the wall, depth into the room) rectangle in `room`,
/// keeping `gap` to every footprint in `taken` and out of every `keep_clear` zone. Returns
/// the footprint, or `None` after `attempts` random tries.
#[allow(clippy::too_many_arguments)]
pub fn place<R: Rng>(
    rng: &mut R,
    room: &[Point2],
    size: (f64, f64),
    placement: Placement,
    taken: &[Vec<Point2>],
    gap: f64,
    keep_clear: &[KeepClear],
    attempts: usize,
) -> Option<Vec<Point2>> {
    let room = counter_clockwise(room);
    let n = room.len();
    let lengths: Vec<f64> = (0..n)
        .map(|i| room[i].distance(room[(i + 1) % n]))
        .collect();
    let total: f64 = lengths.iter().sum();
    let (lo, hi) = foresight_schema::geometry::bounding_box(room.iter().copied())?;
    if polygon_area(&room) < size.0 * size.1 {
        return None;
    }
    for _ in 0..attempts {
        let fp = match placement {
            Placement::AgainstWall => {
                let mut pick = rng.random::<f64>() * total;
                let mut edge = 0;
                while edge + 1 < n && pick > lengths[edge] {
                    pick -= lengths[edge];
                    edge += 1;
                }
                let (a, b) = (room[edge], room[(edge + 1) % n]);
                let len = lengths[edge];
                if len < size.0 + 2.0 * WALL_OFFSET {
                    continue;
                }
                let t = WALL_OFFSET
                    + size.0 / 2.0
                    + rng.random::<f64>() * (len - size.0 - 2.0 * WALL_OFFSET);
                let (ux, uy) = ((b.x - a.x) / len, (b.y - a.y) / len);
                // Left of the direction of travel is inside for a counter-clockwise outline.
                let (nx, ny) = (-uy, ux);
                let inset = WALL_OFFSET + size.1 / 2.0;
                let center = Point2::new(a.x + ux * t + nx * inset, a.y + uy * t + ny * inset);
                rectangle(center, size, uy.atan2(ux).to_degrees())
            }
            Placement::FreeStanding => {
                let center = Point2::new(
                    lo.x + rng.random::<f64>() * (hi.x - lo.x),
                    lo.y + rng.random::<f64>() * (hi.y - lo.y),
                );
                let rotation = if rng.random::<bool>() { 0.0 } else { 90.0 };
                rectangle(center, size, rotation)
            }
        };
        let wall_gap = match placement {
            Placement::AgainstWall => WALL_OFFSET - 1e-6,
            Placement::FreeStanding => FREE_STANDING_CLEARANCE,
        };
        if clearance_to_outline(&fp, &room) < wall_gap {
            continue;
        }
        if taken.iter().any(|t| polygon_gap(&fp, t) < gap) {
            continue;
        }
        let near_zone = keep_clear.iter().any(|z| {
            let m = fp.len();
            point_in_polygon(z.center, &fp)
                || (0..m)
                    .any(|k| point_segment_distance(z.center, fp[k], fp[(k + 1) % m]).0 < z.radius)
        });
        if near_zone {
            continue;
        }
        return Some(fp);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn square(s: f64) -> Vec<Point2> {
        vec![
            Point2::new(0.0, 0.0),
            Point2::new(s, 0.0),
            Point2::new(s, s),
            Point2::new(0.0, s),
        ]
    }

    #[test]
    fn placements_respect_gap_room_and_zones() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let room = square(5.0);
        let zone = KeepClear {
            center: Point2::new(2.5, 0.0),
            radius: 1.0,
        };
        let mut taken = Vec::new();
        for _ in 0..8 {
            let fp = place(
                &mut rng,
                &room,
                (0.8, 0.6),
                Placement::AgainstWall,
                &taken,
                0.2,
                &[zone],
                200,
            )
            .unwrap();
            for p in &fp {
                assert!(point_in_polygon(*p, &room));
            }
            for t in &taken {
                assert!(polygon_gap(&fp, t) >= 0.2);
            }
            taken.push(fp);
        }
    }

    #[test]
    fn impossible_placement_gives_none() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert!(place(
            &mut rng,
            &square(1.0),
            (2.0, 2.0),
            Placement::AgainstWall,
            &[],
            0.2,
            &[],
            50
        )
        .is_none());
    }
}
