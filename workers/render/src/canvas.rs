//! A small drawing surface with two back ends: SVG text and a PNG raster (tiny-skia, with the
//! public-domain 8×8 bitmap font so that labels need no system fonts).
use font8x8::UnicodeFonts;
use std::fmt::Write;
use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// An RGBA colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgba(pub u8, pub u8, pub u8, pub u8);

impl Rgba {
    fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
    fn opacity(self) -> f32 {
        self.3 as f32 / 255.0
    }
}

/// Fill and outline of a shape.
#[derive(Debug, Clone, Copy)]
pub struct Style {
    /// Interior colour, if filled.
    pub fill: Option<Rgba>,
    /// Outline colour and width in pixels, if outlined.
    pub stroke: Option<(Rgba, f32)>,
}

/// What the map drawer needs from a back end; coordinates are pixels, y down.
pub trait Canvas {
    /// A closed polygon.
    fn polygon(&mut self, points: &[(f32, f32)], style: Style);
    /// An open polyline.
    fn polyline(&mut self, points: &[(f32, f32)], color: Rgba, width: f32);
    /// A circle.
    fn circle(&mut self, center: (f32, f32), radius: f32, style: Style);
    /// Text with its top-left corner at `pos`, glyphs `8 * scale` pixels tall, on a light
    /// backing box so that it stays legible over lines.
    fn text(&mut self, pos: (f32, f32), text: &str, scale: u32, color: Rgba);
}

/// Width in pixels of `text` at `scale`.
pub fn text_width(text: &str, scale: u32) -> f32 {
    (text.chars().count() as u32 * 8 * scale) as f32
}

/// Builds an SVG document.
pub struct SvgCanvas {
    body: String,
    width: u32,
    height: u32,
}

impl SvgCanvas {
    /// An empty document of the given size.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            body: String::new(),
            width,
            height,
        }
    }

    /// The finished document.
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }

    fn style_attrs(style: Style) -> String {
        let mut s = String::new();
        match style.fill {
            Some(c) => write!(
                s,
                " fill=\"{}\" fill-opacity=\"{:.2}\"",
                c.hex(),
                c.opacity()
            )
            .unwrap(),
            None => s.push_str(" fill=\"none\""),
        }
        if let Some((c, w)) = style.stroke {
            write!(s, " stroke=\"{}\" stroke-opacity=\"{:.2}\" stroke-width=\"{w:.1}\" stroke-linejoin=\"round\"", c.hex(), c.opacity()).unwrap();
        }
        s
    }
}

fn points_attr(points: &[(f32, f32)]) -> String {
    points
        .iter()
        .map(|(x, y)| format!("{x:.1},{y:.1}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl Canvas for SvgCanvas {
    fn polygon(&mut self, points: &[(f32, f32)], style: Style) {
        writeln!(
            self.body,
            "<polygon points=\"{}\"{}/>",
            points_attr(points),
            Self::style_attrs(style)
        )
        .unwrap();
    }
    fn polyline(&mut self, points: &[(f32, f32)], color: Rgba, width: f32) {
        let style = Style {
            fill: None,
            stroke: Some((color, width)),
        };
        writeln!(
            self.body,
            "<polyline points=\"{}\"{} stroke-linecap=\"round\"/>",
            points_attr(points),
            Self::style_attrs(style)
        )
        .unwrap();
    }
    fn circle(&mut self, (x, y): (f32, f32), radius: f32, style: Style) {
        writeln!(
            self.body,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{radius:.1}\"{}/>",
            Self::style_attrs(style)
        )
        .unwrap();
    }
    fn text(&mut self, (x, y): (f32, f32), text: &str, scale: u32, color: Rgba) {
        let size = 8 * scale;
        let w = text_width(text, scale);
        writeln!(
            self.body,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{}\" fill=\"#ffffff\" fill-opacity=\"0.75\"/>",
            x - 1.0,
            y - 1.0,
            w + 2.0,
            size + 2
        )
        .unwrap();
        writeln!(
            self.body,
            "<text x=\"{x:.1}\" y=\"{:.1}\" font-family=\"monospace\" font-size=\"{}\" textLength=\"{w:.1}\" fill=\"{}\">{}</text>",
            y + size as f32 * 0.85,
            size,
            color.hex(),
            escape(text)
        )
        .unwrap();
    }
}

/// Rasterises onto a pixmap.
pub struct PngCanvas {
    pixmap: Pixmap,
}

impl PngCanvas {
    /// A white image of the given size; `None` when the size is zero or too large.
    pub fn new(width: u32, height: u32) -> Option<Self> {
        let mut pixmap = Pixmap::new(width, height)?;
        pixmap.fill(tiny_skia::Color::WHITE);
        Some(Self { pixmap })
    }

    /// The PNG file bytes.
    pub fn finish(self) -> Result<Vec<u8>, String> {
        self.pixmap.encode_png().map_err(|e| e.to_string())
    }

    fn paint(color: Rgba) -> Paint<'static> {
        let mut p = Paint::default();
        p.set_color_rgba8(color.0, color.1, color.2, color.3);
        p.anti_alias = true;
        p
    }

    fn path(points: &[(f32, f32)], close: bool) -> Option<tiny_skia::Path> {
        let mut pb = PathBuilder::new();
        let (&first, rest) = points.split_first()?;
        pb.move_to(first.0, first.1);
        for &(x, y) in rest {
            pb.line_to(x, y);
        }
        if close {
            pb.close();
        }
        pb.finish()
    }

    fn draw(&mut self, path: &tiny_skia::Path, style: Style) {
        if let Some(c) = style.fill {
            self.pixmap.fill_path(
                path,
                &Self::paint(c),
                FillRule::EvenOdd,
                Transform::identity(),
                None,
            );
        }
        if let Some((c, w)) = style.stroke {
            let stroke = Stroke {
                width: w,
                line_join: tiny_skia::LineJoin::Round,
                line_cap: tiny_skia::LineCap::Round,
                ..Default::default()
            };
            self.pixmap
                .stroke_path(path, &Self::paint(c), &stroke, Transform::identity(), None);
        }
    }
}

impl Canvas for PngCanvas {
    fn polygon(&mut self, points: &[(f32, f32)], style: Style) {
        if let Some(p) = Self::path(points, true) {
            self.draw(&p, style);
        }
    }
    fn polyline(&mut self, points: &[(f32, f32)], color: Rgba, width: f32) {
        if let Some(p) = Self::path(points, false) {
            self.draw(
                &p,
                Style {
                    fill: None,
                    stroke: Some((color, width)),
                },
            );
        }
    }
    fn circle(&mut self, (x, y): (f32, f32), radius: f32, style: Style) {
        if let Some(p) = PathBuilder::from_circle(x, y, radius) {
            self.draw(&p, style);
        }
    }
    fn text(&mut self, (x, y): (f32, f32), text: &str, scale: u32, color: Rgba) {
        let s = scale as f32;
        let w = text_width(text, scale);
        if let Some(r) = Rect::from_xywh(x - 1.0, y - 1.0, w + 2.0, 8.0 * s + 2.0) {
            self.pixmap.fill_rect(
                r,
                &Self::paint(Rgba(255, 255, 255, 190)),
                Transform::identity(),
                None,
            );
        }
        let mut paint = Self::paint(color);
        paint.anti_alias = false;
        for (i, ch) in text.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS
                .get(ch)
                .or_else(|| font8x8::BASIC_FONTS.get('?'));
            let Some(rows) = glyph else { continue };
            let gx = x + (i as f32) * 8.0 * s;
            for (row, bits) in rows.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        if let Some(r) =
                            Rect::from_xywh(gx + col as f32 * s, y + row as f32 * s, s, s)
                        {
                            self.pixmap
                                .fill_rect(r, &paint, Transform::identity(), None);
                        }
                    }
                }
            }
        }
    }
}
