//! Maps of foresight environments.
//!
//! [`render_map`] draws rooms (tinted by type, labelled), walls, doors and open passages,
//! containers with their ids, the objects resting on each (by generic name), access poses
//! joined to their container, the robot's start and optionally a robot path, plus a title and
//! a legend, onto a [`canvas::Canvas`]: SVG text or a PNG raster.
#![deny(missing_docs)]

pub mod canvas;
pub mod plot;

use canvas::{text_width, Canvas, PngCanvas, Rgba, Style, SvgCanvas};
use foresight_schema::geometry::{bounding_box, polygon_centroid};
use foresight_schema::{Environment, ObjectLocation, Point2, State};
use foresight_world::scene_graph::category_name;

/// The output format of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A raster image.
    Png,
    /// A vector drawing.
    Svg,
}

impl Format {
    /// SVG when the file name ends in `.svg`, PNG otherwise.
    pub fn from_path(path: &std::path::Path) -> Self {
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
        {
            Format::Svg
        } else {
            Format::Png
        }
    }
}

/// Rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image would be empty or too large.
    #[error("cannot make a {0}×{1} pixel image")]
    Size(u32, u32),
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

const WALL: Rgba = Rgba(40, 40, 48, 255);
const DOOR: Rgba = Rgba(230, 140, 30, 255);
const CONTAINER: Rgba = Rgba(196, 160, 110, 255);
const CONTAINER_EDGE: Rgba = Rgba(110, 80, 40, 255);
const OBJECT: Rgba = Rgba(40, 120, 200, 255);
const ACCESS: Rgba = Rgba(30, 150, 60, 255);
const ROBOT: Rgba = Rgba(210, 30, 40, 255);
const TEXT: Rgba = Rgba(20, 20, 20, 255);
const MARGIN: f32 = 30.0;
const TITLE_HEIGHT: f32 = 40.0;
const LEGEND_HEIGHT: f32 = 28.0;

fn room_tint(room_type: &str) -> Rgba {
    match room_type {
        "Kitchen" => Rgba(255, 243, 205, 255),
        "LivingRoom" => Rgba(220, 238, 255, 255),
        "Bedroom" => Rgba(232, 225, 250, 255),
        "Bathroom" => Rgba(210, 245, 240, 255),
        "ServingRoom" => Rgba(225, 245, 215, 255),
        _ => Rgba(240, 240, 240, 255),
    }
}

/// Draws `env` in `state` (objects where the state puts them; none when `None`) with an
/// optional robot `path`, in the given format.
pub fn render_map(
    env: &Environment,
    state: Option<&State>,
    path: Option<&[Point2]>,
    format: Format,
) -> Result<Vec<u8>, RenderError> {
    let (lo, hi) = bounding_box(env.rooms.iter().flat_map(|r| r.polygon.iter().copied()))
        .unwrap_or((Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)));
    let span = (hi.x - lo.x).max(hi.y - lo.y).max(1.0);
    let ppm = (1400.0 / span).clamp(40.0, 110.0) as f32;
    let width = ((hi.x - lo.x) as f32 * ppm + 2.0 * MARGIN).max(560.0) as u32;
    let height = ((hi.y - lo.y) as f32 * ppm + 2.0 * MARGIN + TITLE_HEIGHT + LEGEND_HEIGHT) as u32;
    let map = Mapper { lo, hi, ppm };
    match format {
        Format::Svg => {
            let mut c = SvgCanvas::new(width, height);
            draw(&mut c, &map, env, state, path, width);
            Ok(c.finish().into_bytes())
        }
        Format::Png => {
            let mut c = PngCanvas::new(width, height).ok_or(RenderError::Size(width, height))?;
            draw(&mut c, &map, env, state, path, width);
            c.finish().map_err(RenderError::Encode)
        }
    }
}

/// World metres to pixels (y flipped so that north is up).
struct Mapper {
    lo: Point2,
    hi: Point2,
    ppm: f32,
}

impl Mapper {
    fn px(&self, p: Point2) -> (f32, f32) {
        (
            MARGIN + (p.x - self.lo.x) as f32 * self.ppm,
            TITLE_HEIGHT + MARGIN + (self.hi.y - p.y) as f32 * self.ppm,
        )
    }
    fn poly(&self, pts: &[Point2]) -> Vec<(f32, f32)> {
        pts.iter().map(|&p| self.px(p)).collect()
    }
}

fn centered_text(c: &mut dyn Canvas, (x, y): (f32, f32), text: &str, scale: u32, color: Rgba) {
    c.text((x - text_width(text, scale) / 2.0, y), text, scale, color);
}

fn draw(
    c: &mut dyn Canvas,
    m: &Mapper,
    env: &Environment,
    state: Option<&State>,
    path: Option<&[Point2]>,
    width: u32,
) {
    for r in &env.rooms {
        c.polygon(
            &m.poly(&r.polygon),
            Style {
                fill: Some(room_tint(&r.room_type)),
                stroke: None,
            },
        );
    }
    for &[a, b] in &env.walls {
        c.polyline(&[m.px(a), m.px(b)], WALL, 4.0);
    }
    for d in &env.doors {
        let seg = [m.px(d.opening[0]), m.px(d.opening[1])];
        c.polyline(&seg, room_tint(&env.rooms[d.rooms[0]].room_type), 6.0);
        c.polyline(&seg, DOOR, 2.0);
    }
    for r in &env.rooms {
        let (x, y) = m.px(polygon_centroid(&r.polygon));
        centered_text(
            c,
            (x, y - 8.0),
            &format!("{} ({})", r.room_type, r.id),
            1,
            Rgba(90, 90, 110, 255),
        );
    }
    // Containers, with access poses joined to them.
    for ct in &env.containers {
        let centre = m.px(polygon_centroid(&ct.footprint));
        let access = m.px(ct.access_pose);
        c.polyline(&[centre, access], ACCESS, 1.0);
        c.polygon(
            &m.poly(&ct.footprint),
            Style {
                fill: Some(CONTAINER),
                stroke: Some((CONTAINER_EDGE, 1.5)),
            },
        );
        c.circle(
            access,
            3.5,
            Style {
                fill: Some(ACCESS),
                stroke: None,
            },
        );
    }
    if let Some(state) = state {
        let mut per_container: Vec<Vec<String>> = vec![Vec::new(); env.containers.len()];
        for (o, s) in env.objects.iter().zip(&state.objects) {
            if let ObjectLocation::In(ci) = s.location {
                let mut name = category_name(env.domain, &o.category);
                if s.dirty {
                    name.push_str(" (dirty)");
                }
                if let Some(f) = s.filled_with {
                    name.push_str(&format!(" ({})", f.as_str()));
                }
                per_container[ci].push(name);
            }
        }
        for (ci, names) in per_container.iter().enumerate() {
            let (x, y) = m.px(polygon_centroid(&env.containers[ci].footprint));
            for (k, _) in names.iter().enumerate() {
                let dx = (k as f32 - (names.len() as f32 - 1.0) / 2.0) * 7.0;
                c.circle(
                    (x + dx, y),
                    2.8,
                    Style {
                        fill: Some(OBJECT),
                        stroke: Some((Rgba(255, 255, 255, 255), 0.8)),
                    },
                );
            }
            let shown: Vec<&String> = names.iter().take(4).collect();
            for (k, n) in shown.iter().enumerate() {
                centered_text(c, (x, y + 14.0 + k as f32 * 9.0), n, 1, OBJECT);
            }
            if names.len() > 4 {
                centered_text(
                    c,
                    (x, y + 14.0 + 4.0 * 9.0),
                    &format!("+{} more", names.len() - 4),
                    1,
                    OBJECT,
                );
            }
        }
    }
    for ct in &env.containers {
        let (x, y) = m.px(polygon_centroid(&ct.footprint));
        centered_text(c, (x, y - 12.0), &ct.id, 1, TEXT);
    }
    if let Some(path) = path {
        let pts: Vec<(f32, f32)> = path.iter().map(|&p| m.px(p)).collect();
        c.polyline(&pts, ROBOT, 2.5);
    }
    let start = m.px(env.robot_start);
    c.polygon(
        &[
            (start.0, start.1 - 8.0),
            (start.0 - 7.0, start.1 + 6.0),
            (start.0 + 7.0, start.1 + 6.0),
        ],
        Style {
            fill: Some(ROBOT),
            stroke: Some((Rgba(255, 255, 255, 255), 1.0)),
        },
    );
    centered_text(c, (start.0, start.1 + 9.0), "robot start", 1, ROBOT);
    c.text(
        (MARGIN, 6.0),
        &format!("{} ({})", env.id, env.domain.as_str()),
        2,
        TEXT,
    );
    let title = format!(
        "{} rooms, {} doors, {} containers, {} objects, {} tasks",
        env.rooms.len(),
        env.doors.len(),
        env.containers.len(),
        env.objects.len(),
        env.tasks.tasks.len()
    );
    c.text((MARGIN, 26.0), &title, 1, TEXT);
    // Legend along the bottom.
    let y = (m.px(Point2::new(m.lo.x, m.lo.y)).1 + MARGIN - 6.0).max(0.0);
    let mut x = MARGIN;
    let entries: [(&str, Rgba); 6] = [
        ("container", CONTAINER),
        ("access pose", ACCESS),
        ("object", OBJECT),
        ("door", DOOR),
        ("wall", WALL),
        ("robot", ROBOT),
    ];
    for (label, color) in entries {
        c.circle(
            (x + 5.0, y + 4.0),
            5.0,
            Style {
                fill: Some(color),
                stroke: None,
            },
        );
        c.text((x + 14.0, y), label, 1, TEXT);
        x += 28.0 + text_width(label, 1);
        if x > width as f32 - 60.0 {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_world::restaurant::{generate, LayoutSource, RestaurantSettings};

    #[test]
    fn png_and_svg_are_well_formed() {
        let env = generate(1, RestaurantSettings::default(), LayoutSource::Procedural).unwrap();
        let state = foresight_world::states::initial_state(&env).unwrap();
        let png = render_map(&env, Some(&state), None, Format::Png).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg =
            String::from_utf8(render_map(&env, Some(&state), None, Format::Svg).unwrap()).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("coffeemachine|0") && svg.contains("cup"));
    }
}
