//! The occupancy grid (0.1 m cells), access poses and all-pairs move costs by Dijkstra.
//!
//! Free cells lie inside a room and away from its outline; walls are the room outlines
//! thickened by [`WALL_HALF_THICKNESS`]; door openings are cleared; container footprints are
//! occupied. Moves are 8-connected (a diagonal may not cut a blocked corner) with integer
//! weights 1000 (straight) and 1414 (diagonal), so that every distance is an exact sum and the
//! cost matrix is symmetric by construction.
use crate::error::{Result, WorldError};
use foresight_schema::geometry::{bounding_box, point_in_polygon, point_segment_distance};
use foresight_schema::{Door, GridSpec, MoveCosts, Point2, Room};
use rayon::prelude::*;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Grid cell edge length, metres.
pub const CELL_SIZE: f64 = 0.1;
/// Cells whose centre is closer than this to a room outline are wall, metres.
pub const WALL_HALF_THICKNESS: f64 = 0.075;
/// Container footprints are grown by this much before searching for an access pose, metres.
pub const ACCESS_CLEARANCE: f64 = 0.2;
/// First access-pose search ring, metres from the footprint.
pub const ACCESS_FIRST_RING: f64 = 0.25;
/// Step between access-pose search rings, metres.
pub const ACCESS_RING_STEP: f64 = 0.05;
/// Farthest ring searched before a container is declared unreachable, metres.
pub const ACCESS_MAX_RING: f64 = 2.0;
/// Weight of a straight move.
const STRAIGHT: u32 = 1000;
/// Weight of a diagonal move (√2 · 1000, rounded).
const DIAGONAL: u32 = 1414;
/// Sentinel for "not inside any room".
const NO_ROOM: u16 = u16::MAX;

/// What occupies a grid cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Walkable.
    Free,
    /// Wall or outside every room.
    Wall,
    /// Inside a container footprint.
    Occupied,
}

/// A rasterised floor plan.
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    /// Size and placement of the grid.
    pub spec: GridSpec,
    cells: Vec<Cell>,
    rooms: Vec<u16>,
}

impl OccupancyGrid {
    /// Rasterises rooms, walls, doors and container footprints.
    pub fn build(
        rooms: &[Room],
        walls: &[[Point2; 2]],
        doors: &[Door],
        footprints: &[&[Point2]],
    ) -> Result<Self> {
        let (lo, hi) = bounding_box(rooms.iter().flat_map(|r| r.polygon.iter().copied()))
            .ok_or_else(|| WorldError::Generation("no rooms".into()))?;
        let pad = 0.3;
        let origin = Point2::new(lo.x - pad, lo.y - pad);
        let width = ((hi.x - lo.x + 2.0 * pad) / CELL_SIZE).ceil() as u32;
        let height = ((hi.y - lo.y + 2.0 * pad) / CELL_SIZE).ceil() as u32;
        if (width as u64) * (height as u64) > 64_000_000 {
            return Err(WorldError::Generation(format!(
                "floor plan of {:.0} × {:.0} m is too large for a 0.1 m grid",
                hi.x - lo.x,
                hi.y - lo.y
            )));
        }
        let spec = GridSpec {
            cell_size: CELL_SIZE,
            origin,
            width,
            height,
        };
        let n = (width * height) as usize;
        let mut grid = OccupancyGrid {
            spec,
            cells: vec![Cell::Wall; n],
            rooms: vec![NO_ROOM; n],
        };
        for (ri, room) in rooms.iter().enumerate() {
            grid.for_cells_near(&room.polygon, 0.0, |g, idx, p| {
                if g.rooms[idx] == NO_ROOM && point_in_polygon(p, &room.polygon) {
                    g.rooms[idx] = ri as u16;
                    g.cells[idx] = Cell::Free;
                }
            });
        }
        for &[a, b] in walls {
            grid.for_cells_near(&[a, b], WALL_HALF_THICKNESS, |g, idx, p| {
                if point_segment_distance(p, a, b).0 < WALL_HALF_THICKNESS {
                    g.cells[idx] = Cell::Wall;
                }
            });
        }
        let door_clear = WALL_HALF_THICKNESS + CELL_SIZE;
        for door in doors {
            let [a, b] = door.opening;
            grid.for_cells_near(&[a, b], door_clear, |g, idx, p| {
                let (d, t) = point_segment_distance(p, a, b);
                if d < door_clear && t > 0.0 && t < 1.0 {
                    g.cells[idx] = Cell::Free;
                    if g.rooms[idx] == NO_ROOM {
                        g.rooms[idx] = door.rooms[0] as u16;
                    }
                }
            });
        }
        for fp in footprints {
            grid.for_cells_near(fp, 0.0, |g, idx, p| {
                if point_in_polygon(p, fp) {
                    g.cells[idx] = Cell::Occupied;
                }
            });
        }
        Ok(grid)
    }

    /// Calls `f(grid, index, centre)` for every cell whose centre is within `margin` of the
    /// bounding box of `points`.
    fn for_cells_near(
        &mut self,
        points: &[Point2],
        margin: f64,
        mut f: impl FnMut(&mut Self, usize, Point2),
    ) {
        let Some((lo, hi)) = bounding_box(points.iter().copied()) else {
            return;
        };
        let s = self.spec;
        let to_cell = |v: f64, o: f64, max: u32| {
            (((v - o) / s.cell_size).floor().max(0.0) as u32).min(max.saturating_sub(1))
        };
        let (x0, x1) = (
            to_cell(lo.x - margin, s.origin.x, s.width),
            to_cell(hi.x + margin, s.origin.x, s.width),
        );
        let (y0, y1) = (
            to_cell(lo.y - margin, s.origin.y, s.height),
            to_cell(hi.y + margin, s.origin.y, s.height),
        );
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let idx = (cy * s.width + cx) as usize;
                let p = s.cell_center(cx, cy);
                f(self, idx, p);
            }
        }
    }

    /// The content of cell `(cx, cy)`.
    pub fn cell(&self, cx: u32, cy: u32) -> Cell {
        self.cells[(cy * self.spec.width + cx) as usize]
    }

    /// The room a cell belongs to, if any.
    pub fn room_of(&self, cx: u32, cy: u32) -> Option<usize> {
        let r = self.rooms[(cy * self.spec.width + cx) as usize];
        (r != NO_ROOM).then_some(r as usize)
    }

    /// Number of free cells.
    pub fn free_cells(&self) -> usize {
        self.cells.iter().filter(|&&c| c == Cell::Free).count()
    }

    fn index(&self, cx: u32, cy: u32) -> usize {
        (cy * self.spec.width + cx) as usize
    }

    fn coords(&self, idx: usize) -> (u32, u32) {
        (idx as u32 % self.spec.width, idx as u32 / self.spec.width)
    }

    /// The 8-connected free neighbours of a free cell with their move weights; a diagonal
    /// needs both cells it passes between to be free.
    fn neighbours(&self, idx: usize, out: &mut [(usize, u32); 8]) -> usize {
        let (w, h) = (self.spec.width as i64, self.spec.height as i64);
        let (x, y) = (idx as i64 % w, idx as i64 / w);
        let free = |x: i64, y: i64| {
            x >= 0 && y >= 0 && x < w && y < h && self.cells[(y * w + x) as usize] == Cell::Free
        };
        let mut n = 0;
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let (nx, ny) = (x + dx, y + dy);
            if !free(nx, ny) {
                continue;
            }
            let weight = if dx != 0 && dy != 0 {
                if !free(x + dx, y) || !free(x, y + dy) {
                    continue;
                }
                DIAGONAL
            } else {
                STRAIGHT
            };
            out[n] = ((ny * w + nx) as usize, weight);
            n += 1;
        }
        n
    }

    /// Free cells 8-connected to `start` (a cell index), as a membership mask.
    pub fn component_of(&self, start: usize) -> Vec<bool> {
        let mut seen = vec![false; self.cells.len()];
        if self.cells[start] != Cell::Free {
            return seen;
        }
        let mut queue = VecDeque::from([start]);
        seen[start] = true;
        let mut buf = [(0, 0); 8];
        while let Some(i) = queue.pop_front() {
            let k = self.neighbours(i, &mut buf);
            for &(j, _) in &buf[..k] {
                if !seen[j] {
                    seen[j] = true;
                    queue.push_back(j);
                }
            }
        }
        seen
    }

    /// The free cell nearest to `p` (by centre distance, ties by index), optionally restricted
    /// to `mask`, searching out to `max_radius` metres.
    pub fn nearest_free_cell(
        &self,
        p: Point2,
        max_radius: f64,
        mask: Option<&[bool]>,
    ) -> Option<usize> {
        let s = self.spec;
        let r = (max_radius / s.cell_size).ceil() as i64;
        let cx = ((p.x - s.origin.x) / s.cell_size).floor() as i64;
        let cy = ((p.y - s.origin.y) / s.cell_size).floor() as i64;
        let mut best: Option<(f64, usize)> = None;
        for y in (cy - r).max(0)..=(cy + r).min(s.height as i64 - 1) {
            for x in (cx - r).max(0)..=(cx + r).min(s.width as i64 - 1) {
                let idx = self.index(x as u32, y as u32);
                if self.cells[idx] != Cell::Free || mask.is_some_and(|m| !m[idx]) {
                    continue;
                }
                let d = s.cell_center(x as u32, y as u32).distance(p);
                if d <= max_radius && best.is_none_or(|(bd, bi)| (d, idx) < (bd, bi)) {
                    best = Some((d, idx));
                }
            }
        }
        best.map(|(_, i)| i)
    }

    /// The access pose of a container: the free cell in `room` and in `reachable` that lies in
    /// the nearest ring (from 0.25 m outwards in 0.05 m steps) outside the footprint grown by
    /// 0.2 m; within a ring the cell nearest the footprint's centre wins, then the lowest index.
    pub fn access_cell(
        &self,
        footprint: &[Point2],
        room: usize,
        reachable: &[bool],
    ) -> Option<usize> {
        let centre = foresight_schema::geometry::polygon_centroid(footprint);
        let (lo, hi) = bounding_box(footprint.iter().copied())?;
        let s = self.spec;
        let margin = ACCESS_MAX_RING + s.cell_size;
        let lo_c = s.cell_of(Point2::new(lo.x - margin, lo.y - margin));
        let hi_c = s.cell_of(Point2::new(hi.x + margin, hi.y + margin));
        let (x0, y0) = lo_c.unwrap_or((0, 0));
        let (x1, y1) = hi_c.unwrap_or((s.width - 1, s.height - 1));
        let mut best: Option<(u32, f64, usize)> = None;
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let idx = self.index(cx, cy);
                if self.cells[idx] != Cell::Free
                    || !reachable[idx]
                    || self.room_of(cx, cy) != Some(room)
                {
                    continue;
                }
                let p = s.cell_center(cx, cy);
                let d = distance_to_polygon(p, footprint);
                if d <= ACCESS_CLEARANCE || d > ACCESS_MAX_RING {
                    continue;
                }
                let ring = ((d - ACCESS_FIRST_RING) / ACCESS_RING_STEP - 1e-9)
                    .ceil()
                    .max(0.0) as u32;
                let key = (ring, p.distance(centre), idx);
                if best.is_none_or(|b| (key.0, key.1, key.2) < (b.0, b.1, b.2)) {
                    best = Some(key);
                }
            }
        }
        best.map(|b| b.2)
    }

    /// Shortest-path distances (weight units, 1000 per cell) from `source` to every cell index
    /// in `targets`; `None` where a target cannot be reached. Stops once all are settled.
    pub fn distances_to(&self, source: usize, targets: &[usize]) -> Vec<Option<u64>> {
        let dist = self.dijkstra(source, targets, None);
        targets
            .iter()
            .map(|&t| (dist[t] != u64::MAX).then_some(dist[t]))
            .collect()
    }

    fn dijkstra(
        &self,
        source: usize,
        targets: &[usize],
        mut parents: Option<&mut Vec<usize>>,
    ) -> Vec<u64> {
        let mut dist = vec![u64::MAX; self.cells.len()];
        let mut remaining: usize = targets.len();
        let mut is_target = vec![false; self.cells.len()];
        for &t in targets {
            if !is_target[t] {
                is_target[t] = true;
            } else {
                remaining -= 1;
            }
        }
        let mut heap = BinaryHeap::new();
        dist[source] = 0;
        heap.push(Reverse((0u64, source)));
        let mut buf = [(0, 0); 8];
        while let Some(Reverse((d, i))) = heap.pop() {
            if d > dist[i] {
                continue;
            }
            if is_target[i] {
                is_target[i] = false;
                remaining -= 1;
                if remaining == 0 {
                    break;
                }
            }
            let k = self.neighbours(i, &mut buf);
            for &(j, w) in &buf[..k] {
                let nd = d + w as u64;
                if nd < dist[j] {
                    dist[j] = nd;
                    if let Some(p) = parents.as_deref_mut() {
                        p[j] = i;
                    }
                    heap.push(Reverse((nd, j)));
                }
            }
        }
        dist
    }

    /// The cells of a shortest path from `from` to `to` (both cell indices), inclusive, as
    /// world points; `None` when unreachable.
    pub fn shortest_path(&self, from: usize, to: usize) -> Option<Vec<Point2>> {
        let mut parents = vec![usize::MAX; self.cells.len()];
        let dist = self.dijkstra(from, &[to], Some(&mut parents));
        if dist[to] == u64::MAX {
            return None;
        }
        let mut path = vec![to];
        let mut cur = to;
        while cur != from {
            cur = parents[cur];
            path.push(cur);
        }
        path.reverse();
        Some(
            path.into_iter()
                .map(|i| {
                    let (x, y) = self.coords(i);
                    self.spec.cell_center(x, y)
                })
                .collect(),
        )
    }

    /// The cell index containing world point `p`.
    pub fn cell_index_of(&self, p: Point2) -> Option<usize> {
        self.spec.cell_of(p).map(|(x, y)| self.index(x, y))
    }

    /// All-pairs move costs between `locations` (cell indices, named by `names` for errors),
    /// in cells rounded to the nearest integer. Errors name the first unreachable location.
    pub fn move_costs(&self, locations: &[usize], names: &[String]) -> Result<MoveCosts> {
        let n = locations.len();
        let rows: Vec<Vec<Option<u64>>> = (0..n)
            .into_par_iter()
            .map(|i| self.distances_to(locations[i], &locations[i..]))
            .collect();
        let mut costs = vec![0u32; n * n];
        for i in 0..n {
            for (k, d) in rows[i].iter().enumerate() {
                let j = i + k;
                let d = d.ok_or_else(|| WorldError::Unreachable {
                    location: names[j].clone(),
                    reason: format!("no path on the grid from {}", names[i]),
                })?;
                let c = ((d + STRAIGHT as u64 / 2) / STRAIGHT as u64) as u32;
                costs[i * n + j] = c;
                costs[j * n + i] = c;
            }
        }
        Ok(MoveCosts { size: n, costs })
    }
}

/// The outline edges of every room, each shared edge once (compared at millimetre precision).
pub fn walls_from_outlines(rooms: &[Room]) -> Vec<[Point2; 2]> {
    let key = |p: Point2| ((p.x * 1000.0).round() as i64, (p.y * 1000.0).round() as i64);
    let mut seen = std::collections::BTreeSet::new();
    let mut walls = Vec::new();
    for r in rooms {
        let m = r.polygon.len();
        for k in 0..m {
            let (a, b) = (r.polygon[k], r.polygon[(k + 1) % m]);
            let (ka, kb) = (key(a), key(b));
            if ka == kb || !seen.insert(if ka < kb { (ka, kb) } else { (kb, ka) }) {
                continue;
            }
            walls.push([a, b]);
        }
    }
    walls
}

/// Distance from `p` to a polygon: 0 inside, else to the nearest edge.
pub fn distance_to_polygon(p: Point2, polygon: &[Point2]) -> f64 {
    if point_in_polygon(p, polygon) {
        return 0.0;
    }
    let m = polygon.len();
    (0..m)
        .map(|k| point_segment_distance(p, polygon[k], polygon[(k + 1) % m]).0)
        .fold(f64::INFINITY, f64::min)
}

/// Rebuilds the occupancy grid an environment's move costs were computed on.
pub fn environment_grid(env: &foresight_schema::Environment) -> Result<OccupancyGrid> {
    let footprints: Vec<&[Point2]> = env
        .containers
        .iter()
        .map(|c| c.footprint.as_slice())
        .collect();
    OccupancyGrid::build(&env.rooms, &env.walls, &env.doors, &footprints)
}

/// The grid path (cell centres) through `locations` in order, as the robot would drive it.
pub fn path_through(
    env: &foresight_schema::Environment,
    grid: &OccupancyGrid,
    locations: &[foresight_schema::Location],
) -> Result<Vec<Point2>> {
    let mut out: Vec<Point2> = Vec::new();
    for pair in locations.windows(2) {
        let cell = |l: foresight_schema::Location| {
            grid.cell_index_of(env.location_position(l))
                .ok_or_else(|| WorldError::Unreachable {
                    location: env.location_id(l).to_string(),
                    reason: "outside the grid".into(),
                })
        };
        let (a, b) = (cell(pair[0])?, cell(pair[1])?);
        let leg = grid
            .shortest_path(a, b)
            .ok_or_else(|| WorldError::Unreachable {
                location: env.location_id(pair[1]).to_string(),
                reason: format!("no path from {}", env.location_id(pair[0])),
            })?;
        let skip = usize::from(!out.is_empty());
        out.extend(leg.into_iter().skip(skip));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_schema::geometry::rectangle;

    fn room(id: &str, x0: f64, y0: f64, x1: f64, y1: f64) -> Room {
        Room {
            id: id.into(),
            room_type: "Kitchen".into(),
            polygon: vec![
                Point2::new(x0, y0),
                Point2::new(x1, y0),
                Point2::new(x1, y1),
                Point2::new(x0, y1),
            ],
        }
    }

    #[test]
    fn straight_corridor_costs_cell_count() {
        let rooms = [room("a", 0.0, 0.0, 5.0, 1.0)];
        let g = OccupancyGrid::build(&rooms, &walls_from_outlines(&rooms), &[], &[]).unwrap();
        let a = g.cell_index_of(Point2::new(0.55, 0.55)).unwrap();
        let b = g.cell_index_of(Point2::new(4.55, 0.55)).unwrap();
        let m = g.move_costs(&[a, b], &["a".into(), "b".into()]).unwrap();
        assert_eq!(m.costs, vec![0, 40, 40, 0]);
    }

    #[test]
    fn diagonal_costs_root_two() {
        let rooms = [room("a", 0.0, 0.0, 5.0, 5.0)];
        let g = OccupancyGrid::build(&rooms, &walls_from_outlines(&rooms), &[], &[]).unwrap();
        let a = g.cell_index_of(Point2::new(0.55, 0.55)).unwrap();
        let b = g.cell_index_of(Point2::new(3.55, 3.55)).unwrap();
        let m = g.move_costs(&[a, b], &["a".into(), "b".into()]).unwrap();
        assert_eq!(m.costs[1], (30.0 * 2f64.sqrt()).round() as u32);
    }

    #[test]
    fn wall_without_door_is_unreachable_and_named() {
        let rooms = [room("a", 0.0, 0.0, 3.0, 3.0), room("b", 3.0, 0.0, 6.0, 3.0)];
        let g = OccupancyGrid::build(&rooms, &walls_from_outlines(&rooms), &[], &[]).unwrap();
        let a = g.cell_index_of(Point2::new(1.0, 1.0)).unwrap();
        let b = g.cell_index_of(Point2::new(5.0, 1.0)).unwrap();
        let err = g
            .move_costs(&[a, b], &["start".into(), "table".into()])
            .unwrap_err();
        assert!(err.to_string().contains("table"), "{err}");
    }

    #[test]
    fn door_opens_the_wall() {
        let rooms = [room("a", 0.0, 0.0, 3.0, 3.0), room("b", 3.0, 0.0, 6.0, 3.0)];
        let doors = [Door {
            id: "d".into(),
            rooms: [0, 1],
            opening: [Point2::new(3.0, 1.0), Point2::new(3.0, 2.0)],
        }];
        let g = OccupancyGrid::build(&rooms, &walls_from_outlines(&rooms), &doors, &[]).unwrap();
        let a = g.cell_index_of(Point2::new(1.05, 1.55)).unwrap();
        let b = g.cell_index_of(Point2::new(5.05, 1.55)).unwrap();
        let m = g.move_costs(&[a, b], &["a".into(), "b".into()]).unwrap();
        assert_eq!(m.costs[1], 40);
        let path = g.shortest_path(a, b).unwrap();
        assert_eq!(path.len(), 41);
    }

    #[test]
    fn access_pose_is_just_outside_grown_footprint() {
        let rooms = [room("a", 0.0, 0.0, 4.0, 4.0)];
        let fp = rectangle(Point2::new(2.0, 2.0), (0.6, 0.6), 0.0);
        let g = OccupancyGrid::build(&rooms, &walls_from_outlines(&rooms), &[], &[&fp]).unwrap();
        let start = g.cell_index_of(Point2::new(0.5, 0.5)).unwrap();
        let reach = g.component_of(start);
        let cell = g.access_cell(&fp, 0, &reach).unwrap();
        let (x, y) = g.coords(cell);
        let d = distance_to_polygon(g.spec.cell_center(x, y), &fp);
        assert!(
            d > ACCESS_CLEARANCE && d <= ACCESS_FIRST_RING + 1e-9,
            "d = {d}"
        );
    }
}
