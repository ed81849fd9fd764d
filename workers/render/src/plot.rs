//! Charts as PNG: scatter plots (predicted vs true cost) and line charts (cost per task index),
//! with axes, ticks, labels and a legend drawn in the bitmap font.
use crate::canvas::{text_width, Canvas, PngCanvas, Rgba, Style};
use crate::RenderError;

/// Colours given to series in order.
pub const PALETTE: [Rgba; 6] = [
    Rgba(31, 119, 180, 255),
    Rgba(255, 127, 14, 255),
    Rgba(44, 160, 44, 255),
    Rgba(214, 39, 40, 255),
    Rgba(148, 103, 189, 255),
    Rgba(140, 86, 75, 255),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Unconnected dots.
    Dots,
    /// A polyline through the points in order, with a dot at each.
    Line,
}

/// One named series of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Dots or a line.
    pub mark: Mark,
}

/// A chart: title, axis labels, series, and optionally the y = x diagonal.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label of the y axis (drawn above it).
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Draw y = x (for predicted-vs-true plots); the axes then share one range.
    pub diagonal: bool,
}

const WIDTH: u32 = 900;
const HEIGHT: u32 = 680;
const LEFT: f32 = 90.0;
const RIGHT: f32 = 30.0;
const TOP: f32 = 60.0;
const BOTTOM: f32 = 70.0;

/// Round tick positions covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 7.0)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + step * 1e-9 {
        out.push(t);
        t += step;
    }
    out
}

fn tick_label(v: f64) -> String {
    if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-2) {
        format!("{v:.1e}")
    } else if v.fract().abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(hi.abs().max(1.0) * 1e-6);
    (lo - pad, hi + pad)
}

impl Chart {
    /// The chart as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        let mut c = PngCanvas::new(WIDTH, HEIGHT).ok_or(RenderError::Size(WIDTH, HEIGHT))?;
        self.draw(&mut c);
        c.finish().map_err(RenderError::Encode)
    }

    /// Draws onto any canvas of WIDTH × HEIGHT pixels.
    fn draw(&self, c: &mut dyn Canvas) {
        let pts = || self.series.iter().flat_map(|s| s.points.iter().copied());
        let fold = |f: fn(&(f64, f64)) -> f64| {
            pts()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(f(&p)), hi.max(f(&p)))
                })
        };
        let (mut x0, mut x1) = padded(fold(|p| p.0).0, fold(|p| p.0).1);
        let (mut y0, mut y1) = padded(fold(|p| p.1).0, fold(|p| p.1).1);
        if self.diagonal {
            let (lo, hi) = (x0.min(y0), x1.max(y1));
            (x0, x1, y0, y1) = (lo, hi, lo, hi);
        }
        let (pw, ph) = (WIDTH as f32 - LEFT - RIGHT, HEIGHT as f32 - TOP - BOTTOM);
        let sx = move |x: f64| LEFT + ((x - x0) / (x1 - x0)) as f32 * pw;
        let sy = move |y: f64| TOP + ph - ((y - y0) / (y1 - y0)) as f32 * ph;
        let ink = Rgba(40, 40, 40, 255);
        let grid = Rgba(225, 225, 225, 255);
        c.text((LEFT, 18.0), &self.title, 2, ink);
        for t in ticks(x0, x1) {
            let x = sx(t);
            c.polyline(&[(x, TOP), (x, TOP + ph)], grid, 1.0);
            let label = tick_label(t);
            c.text(
                (x - text_width(&label, 1) / 2.0, TOP + ph + 8.0),
                &label,
                1,
                ink,
            );
        }
        for t in ticks(y0, y1) {
            let y = sy(t);
            c.polyline(&[(LEFT, y), (LEFT + pw, y)], grid, 1.0);
            let label = tick_label(t);
            c.text(
                (LEFT - 8.0 - text_width(&label, 1), y - 4.0),
                &label,
                1,
                ink,
            );
        }
        c.polygon(
            &[
                (LEFT, TOP),
                (LEFT + pw, TOP),
                (LEFT + pw, TOP + ph),
                (LEFT, TOP + ph),
            ],
            Style {
                fill: None,
                stroke: Some((ink, 1.5)),
            },
        );
        let xl = &self.x_label;
        c.text(
            (
                LEFT + pw / 2.0 - text_width(xl, 2) / 2.0,
                HEIGHT as f32 - 32.0,
            ),
            xl,
            2,
            ink,
        );
        c.text((8.0, TOP - 22.0), &self.y_label, 1, ink);
        if self.diagonal {
            c.polyline(
                &[(sx(x0), sy(x0)), (sx(x1), sy(x1))],
                Rgba(120, 120, 120, 200),
                1.5,
            );
        }
        for (i, s) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let points: Vec<(f32, f32)> = s
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y)| (sx(x), sy(y)))
                .collect();
            let dot = Style {
                fill: Some(Rgba(color.0, color.1, color.2, 150)),
                stroke: None,
            };
            if s.mark == Mark::Line {
                c.polyline(&points, color, 2.0);
            }
            let radius = if s.mark == Mark::Line { 3.0 } else { 2.5 };
            for &p in &points {
                c.circle(p, radius, dot);
            }
            let ly = TOP + 10.0 + 16.0 * i as f32;
            let lx = LEFT + 12.0;
            c.circle((lx, ly + 4.0), 4.0, dot);
            c.text((lx + 10.0, ly), &s.name, 1, ink);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = ticks(0.0, 1139.1);
        assert!(t.len() >= 4 && t.len() <= 8, "{t:?}");
        assert!(t.iter().all(|v| (v / 200.0).fract().abs() < 1e-9), "{t:?}");
        assert!(t[0] >= 0.0 && *t.last().unwrap() <= 1139.1);
    }

    #[test]
    fn a_chart_encodes_as_png() {
        let chart = Chart {
            title: "predicted vs true".into(),
            x_label: "true".into(),
            y_label: "predicted".into(),
            series: vec![Series {
                name: "validation".into(),
                points: vec![(1.0, 1.1), (2.0, 1.9), (3.0, f64::NAN)],
                mark: Mark::Dots,
            }],
            diagonal: true,
        };
        let png = chart.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
