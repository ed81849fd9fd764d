//! Plane geometry primitives shared by the schema and the world builders.
use serde::{Deserialize, Serialize};

/// A point on the floor plane in metres (ProcTHOR's x/z plane; `y` here is ProcTHOR's `z`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Point2 {
    /// East-west coordinate, metres.
    pub x: f64,
    /// North-south coordinate, metres.
    pub y: f64,
}

impl Point2 {
    /// Builds a point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance to `other`.
    pub fn distance(self, other: Point2) -> f64 {
        ((self.x - other.x).powi(2) + (self.y - other.y).powi(2)).sqrt()
    }
}

/// Area-weighted centroid of a simple polygon (falls back to the vertex mean when degenerate).
pub fn polygon_centroid(polygon: &[Point2]) -> Point2 {
    let n = polygon.len();
    if n == 0 {
        return Point2::new(0.0, 0.0);
    }
    let (mut area2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let cross = a.x * b.y - b.x * a.y;
        area2 += cross;
        cx += (a.x + b.x) * cross;
        cy += (a.y + b.y) * cross;
    }
    if area2.abs() < 1e-12 {
        let sx: f64 = polygon.iter().map(|p| p.x).sum();
        let sy: f64 = polygon.iter().map(|p| p.y).sum();
        return Point2::new(sx / n as f64, sy / n as f64);
    }
    Point2::new(cx / (3.0 * area2), cy / (3.0 * area2))
}

/// Absolute area of a simple polygon (shoelace formula).
pub fn polygon_area(polygon: &[Point2]) -> f64 {
    let n = polygon.len();
    let mut area2 = 0.0;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        area2 += a.x * b.y - b.x * a.y;
    }
    area2.abs() / 2.0
}

/// Whether `p` lies inside the polygon (even-odd rule; points on an edge may go either way).
pub fn point_in_polygon(p: Point2, polygon: &[Point2]) -> bool {
    let n = polygon.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x_cross = (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x;
            if p.x < x_cross {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Distance from `p` to the segment `a`–`b`, and the segment parameter of the nearest point.
pub fn point_segment_distance(p: Point2, a: Point2, b: Point2) -> (f64, f64) {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    let t = if len2 < 1e-18 {
        0.0
    } else {
        (((p.x - a.x) * dx + (p.y - a.y) * dy) / len2).clamp(0.0, 1.0)
    };
    let q = Point2::new(a.x + t * dx, a.y + t * dy);
    (p.distance(q), t)
}

/// Axis-aligned bounding box of a point set as (min, max); `None` when empty.
pub fn bounding_box(points: impl IntoIterator<Item = Point2>) -> Option<(Point2, Point2)> {
    let mut it = points.into_iter();
    let first = it.next()?;
    let (mut lo, mut hi) = (first, first);
    for p in it {
        lo.x = lo.x.min(p.x);
        lo.y = lo.y.min(p.y);
        hi.x = hi.x.max(p.x);
        hi.y = hi.y.max(p.y);
    }
    Some((lo, hi))
}

/// The four corners of a rectangle of `size` (width along x, depth along y before rotation)
/// centred at `center` and rotated by `rotation_deg` counter-clockwise.
pub fn rectangle(center: Point2, size: (f64, f64), rotation_deg: f64) -> Vec<Point2> {
    let (hw, hd) = (size.0 / 2.0, size.1 / 2.0);
    let (s, c) = rotation_deg.to_radians().sin_cos();
    [(-hw, -hd), (hw, -hd), (hw, hd), (-hw, hd)]
        .iter()
        .map(|&(dx, dy)| Point2::new(center.x + dx * c - dy * s, center.y + dx * s + dy * c))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Point2> {
        vec![
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(2.0, 2.0),
            Point2::new(0.0, 2.0),
        ]
    }

    #[test]
    fn centroid_and_area_of_square() {
        let c = polygon_centroid(&square());
        assert!((c.x - 1.0).abs() < 1e-12 && (c.y - 1.0).abs() < 1e-12);
        assert!((polygon_area(&square()) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn inside_test() {
        assert!(point_in_polygon(Point2::new(1.0, 1.0), &square()));
        assert!(!point_in_polygon(Point2::new(3.0, 1.0), &square()));
    }

    #[test]
    fn segment_distance_clamps() {
        let (d, t) = point_segment_distance(
            Point2::new(3.0, 1.0),
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
        );
        assert_eq!(t, 1.0);
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn rotated_rectangle_keeps_area() {
        let r = rectangle(Point2::new(1.0, 1.0), (2.0, 1.0), 30.0);
        assert!((polygon_area(&r) - 2.0).abs() < 1e-9);
    }
}
