//! Paints a [`FigureLayout`] into a PNG with plotters' bitmap backend and the embedded font. All
//! decisions (what goes where, which colour, which text) are in the layout; this module only maps
//! data coordinates to pixels, clips lines to their panel, cuts dash patterns and rasterises.
//!
//! The picture is painted at [`SUPERSAMPLE`] times the layout's size into memory and averaged down
//! (a box filter in integers): lines and markers come out anti-aliased, and the whole-pixel glyph
//! placement of plotters' text renderer shrinks to a fraction of a pixel. The output depends on
//! nothing but the layout, so the same layout gives the same bytes.

use std::path::Path;

use anyhow::Context as _;
use plotters::backend::{DrawingBackend, RGBPixel};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontDesc, FontFamily, FontStyle, FontTransform};

use super::layout::{
    ColorBar, DataPoint, FigureLayout, HAlign, Label, Legend, Mark, Panel, PixelRect, Swatch,
    TICK_LEN_PX, VAlign,
};
use super::style::{self, Dash, FONT, FRAME, GRID, Marker, Rgb, Shape, Stroke, register_font};

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
type Px = (f64, f64);

/// Linear oversampling factor of the painting.
pub(crate) const SUPERSAMPLE: u32 = 2;

/// Paints `layout` into the PNG file at `path` (`width_px` x `height_px`).
pub fn draw(path: &Path, layout: &FigureLayout) -> anyhow::Result<()> {
    register_font();
    let (w, h) = (layout.width_px, layout.height_px);
    let (big_w, big_h) = (w * SUPERSAMPLE, h * SUPERSAMPLE);
    let mut big = vec![255u8; 3 * big_w as usize * big_h as usize];
    {
        let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut big, (big_w, big_h))
            .map_err(fail)?;
        let root = backend.into_drawing_area();
        let painter = Painter {
            root: &root,
            scale: f64::from(SUPERSAMPLE),
        };
        painter
            .figure(layout)
            .with_context(|| format!("drawing {}", path.display()))?;
        root.present().map_err(fail)?;
    }
    let small = downsample(&big, w, h, SUPERSAMPLE);
    let mut out = BitMapBackend::new(path, (w, h));
    out.blit_bitmap((0, 0), (w, h), &small)
        .map_err(fail)
        .with_context(|| format!("drawing {}", path.display()))?;
    out.present()
        .map_err(fail)
        .with_context(|| format!("writing {}", path.display()))
}

/// Averages `factor` x `factor` blocks of an RGB image of `w * factor` x `h * factor` pixels.
fn downsample(big: &[u8], w: u32, h: u32, factor: u32) -> Vec<u8> {
    let (w, h, f) = (w as usize, h as usize, factor as usize);
    let big_w = w * f;
    let n = (f * f) as u32;
    let mut out = vec![255u8; 3 * w * h];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..f {
                    for dx in 0..f {
                        let idx = 3 * ((y * f + dy) * big_w + x * f + dx) + c;
                        sum += u32::from(big.get(idx).copied().unwrap_or(255));
                    }
                }
                if let Some(px) = out.get_mut(3 * (y * w + x) + c) {
                    // The rounded mean of bytes is a byte.
                    *px = ((sum + n / 2) / n) as u8;
                }
            }
        }
    }
    out
}

fn fail<E: std::fmt::Debug>(err: E) -> anyhow::Error {
    anyhow::format_err!("{err:?}")
}

fn rgb(colour: Rgb) -> RGBColor {
    RGBColor(colour.0, colour.1, colour.2)
}

/// Paints layout pixels (f64, 1x) onto the oversampled area.
struct Painter<'a, 'b> {
    root: &'a Area<'b>,
    scale: f64,
}

impl Painter<'_, '_> {
    fn px(&self, v: f64) -> i32 {
        (v * self.scale).round() as i32
    }

    fn pt(&self, (x, y): Px) -> (i32, i32) {
        (self.px(x), self.px(y))
    }

    fn ipt(&self, x: i32, y: i32) -> (i32, i32) {
        self.pt((f64::from(x), f64::from(y)))
    }

    fn width(&self, width_px: u32) -> u32 {
        (f64::from(width_px) * self.scale).round() as u32
    }

    fn figure(&self, layout: &FigureLayout) -> anyhow::Result<()> {
        self.root.fill(&WHITE).map_err(fail)?;
        for panel in &layout.panels {
            self.panel(panel)?;
        }
        for bar in &layout.color_bars {
            self.color_bar(bar)?;
        }
        for legend in &layout.legends {
            self.legend(legend)?;
        }
        self.text(&layout.title)?;
        for note in &layout.notes {
            self.text(note)?;
        }
        Ok(())
    }

    /// A rectangle in layout pixels, filled or outlined.
    fn rect(&self, r: PixelRect, style: ShapeStyle) -> anyhow::Result<()> {
        self.root
            .draw(&Rectangle::new(
                [self.ipt(r.left, r.top), self.ipt(r.right, r.bottom)],
                style,
            ))
            .map_err(fail)
    }

    /// A solid segment in layout pixels, `width_px` wide at 1x.
    fn segment(
        &self,
        a: (i32, i32),
        b: (i32, i32),
        colour: Rgb,
        width_px: u32,
    ) -> anyhow::Result<()> {
        self.root
            .draw(&PathElement::new(
                [self.ipt(a.0, a.1), self.ipt(b.0, b.1)],
                rgb(colour).stroke_width(self.width(width_px)),
            ))
            .map_err(fail)
    }
}

impl Painter<'_, '_> {
    fn panel(&self, panel: &Panel) -> anyhow::Result<()> {
        let frame = panel.frame;
        let grid = Stroke::solid(GRID, 1);
        for tick in panel.x.ticks.iter().filter(|_| panel.x.grid) {
            if let Some(x) = panel.x_px(tick.value) {
                let line = [(x, f64::from(frame.top)), (x, f64::from(frame.bottom))];
                self.polyline(&line, grid, frame)?;
            }
        }
        for tick in panel.y.ticks.iter().filter(|_| panel.y.grid) {
            if let Some(y) = panel.y_px(tick.value) {
                let line = [(f64::from(frame.left), y), (f64::from(frame.right), y)];
                self.polyline(&line, grid, frame)?;
            }
        }
        for mark in &panel.marks {
            self.mark(panel, mark)?;
        }
        self.rect(frame, rgb(FRAME).stroke_width(self.width(1)))?;
        for tick in &panel.x.ticks {
            if let Some(x) = panel.x_px(tick.value) {
                let x = x.round() as i32;
                self.segment((x, frame.bottom), (x, frame.bottom + TICK_LEN_PX), FRAME, 1)?;
            }
        }
        for tick in &panel.y.ticks {
            if let Some(y) = panel.y_px(tick.value) {
                let y = y.round() as i32;
                self.segment((frame.left - TICK_LEN_PX, y), (frame.left, y), FRAME, 1)?;
            }
        }
        for label in panel.labels() {
            self.text(&label)?;
        }
        Ok(())
    }

    fn mark(&self, panel: &Panel, mark: &Mark) -> anyhow::Result<()> {
        let frame = panel.frame;
        let to_px = |p: &DataPoint| panel.to_px(p.x, p.y);
        match mark {
            Mark::Line { points, stroke } => {
                let px: Vec<Px> = points.iter().filter_map(to_px).collect();
                self.polyline(&px, *stroke, frame)?;
            }
            Mark::Markers { points, marker } => {
                for p in points.iter().filter_map(to_px) {
                    self.marker(p, *marker)?;
                }
            }
            Mark::Fill {
                polygon,
                colour,
                opacity,
            } => {
                let clamp = |(x, y): Px| {
                    self.pt((
                        x.clamp(f64::from(frame.left), f64::from(frame.right)),
                        y.clamp(f64::from(frame.top), f64::from(frame.bottom)),
                    ))
                };
                let px: Vec<(i32, i32)> = polygon.iter().filter_map(to_px).map(clamp).collect();
                if px.len() >= 3 {
                    self.root
                        .draw(&Polygon::new(px, rgb(*colour).mix(*opacity).filled()))
                        .map_err(fail)?;
                }
            }
            Mark::VLine { x, stroke } => {
                if let Some(x) = panel.x_px(*x) {
                    let line = [(x, f64::from(frame.bottom)), (x, f64::from(frame.top))];
                    self.polyline(&line, *stroke, frame)?;
                }
            }
            Mark::HLine { y, stroke } => {
                if let Some(y) = panel.y_px(*y) {
                    let line = [(f64::from(frame.left), y), (f64::from(frame.right), y)];
                    self.polyline(&line, *stroke, frame)?;
                }
            }
            Mark::Whisker {
                x,
                low,
                high,
                stroke,
            } => {
                if let (Some(x), Some(lo), Some(hi)) =
                    (panel.x_px(*x), panel.y_px(*low), panel.y_px(*high))
                {
                    self.polyline(&[(x, lo), (x, hi)], *stroke, frame)?;
                    let solid = Stroke {
                        dash: Dash::Solid,
                        ..*stroke
                    };
                    for y in [lo, hi] {
                        self.polyline(&[(x - 4.0, y), (x + 4.0, y)], solid, frame)?;
                    }
                }
            }
            Mark::Cell {
                from,
                to,
                fill,
                text: cell_text,
                text_colour,
                crossed,
            } => {
                if let (Some(a), Some(b)) = (to_px(from), to_px(to)) {
                    let cell = PixelRect::new(
                        a.0.min(b.0).round() as i32,
                        a.1.min(b.1).round() as i32,
                        a.0.max(b.0).round() as i32,
                        a.1.max(b.1).round() as i32,
                    );
                    self.rect(cell, rgb(*fill).filled())?;
                    self.rect(cell, WHITE.stroke_width(self.width(2)))?;
                    if *crossed {
                        let line = [
                            (f64::from(cell.left + 4), f64::from(cell.bottom - 4)),
                            (f64::from(cell.right - 4), f64::from(cell.top + 4)),
                        ];
                        self.polyline(&line, Stroke::solid(style::MUTED, 1), cell)?;
                    }
                    if let Some(cell_text) = cell_text {
                        let label = Label::new(
                            cell_text.clone(),
                            (cell.left + cell.right) / 2,
                            (cell.top + cell.bottom) / 2,
                            style::CELL_PX,
                        )
                        .coloured(*text_colour);
                        self.text(&label)?;
                    }
                }
            }
        }
        Ok(())
    }

    fn marker(&self, (x, y): Px, marker: Marker) -> anyhow::Result<()> {
        let r = f64::from(marker.radius_px);
        let fill = rgb(marker.colour).filled();
        let polygon = |points: &[Px]| -> Vec<(i32, i32)> {
            points
                .iter()
                .map(|(dx, dy)| self.pt((x + dx, y + dy)))
                .collect()
        };
        match marker.shape {
            Shape::Circle => self
                .root
                .draw(&Circle::new(self.pt((x, y)), self.px(r), fill))
                .map_err(fail),
            Shape::Square => {
                let h = 0.85 * r;
                self.root
                    .draw(&Rectangle::new(
                        [self.pt((x - h, y - h)), self.pt((x + h, y + h))],
                        fill,
                    ))
                    .map_err(fail)
            }
            Shape::Triangle => self
                .root
                .draw(&Polygon::new(
                    polygon(&[(0.0, -1.2 * r), (-1.1 * r, 0.8 * r), (1.1 * r, 0.8 * r)]),
                    fill,
                ))
                .map_err(fail),
            Shape::Diamond => self
                .root
                .draw(&Polygon::new(
                    polygon(&[(0.0, -1.25 * r), (r, 0.0), (0.0, 1.25 * r), (-r, 0.0)]),
                    fill,
                ))
                .map_err(fail),
        }
    }

    fn legend(&self, legend: &Legend) -> anyhow::Result<()> {
        self.rect(legend.frame, WHITE.filled())?;
        self.rect(legend.frame, rgb(style::MUTED).stroke_width(self.width(1)))?;
        if let Some(title) = &legend.title {
            self.text(title)?;
        }
        let everywhere = PixelRect::new(0, 0, i32::MAX / 4, i32::MAX / 4);
        for entry in &legend.entries {
            let s = entry.swatch_rect;
            let mid_y = f64::from(s.top + s.bottom) / 2.0;
            let line = [(f64::from(s.left), mid_y), (f64::from(s.right), mid_y)];
            let centre = (f64::from(s.left + s.right) / 2.0, mid_y);
            match &entry.swatch {
                Swatch::Line(stroke) => self.polyline(&line, *stroke, everywhere)?,
                Swatch::LineMarker(stroke, marker) => {
                    self.polyline(&line, *stroke, everywhere)?;
                    self.marker(centre, *marker)?;
                }
                Swatch::Marker(marker) => self.marker(centre, *marker)?,
                Swatch::Band {
                    stroke,
                    fill,
                    opacity,
                } => {
                    self.rect(s, rgb(*fill).mix(*opacity).filled())?;
                    self.polyline(&line, *stroke, everywhere)?;
                }
                Swatch::Fill(colour) => {
                    let square = PixelRect::new(s.left + 8, s.top, s.right - 8, s.bottom);
                    self.rect(square, rgb(*colour).filled())?;
                    self.rect(square, rgb(style::MUTED).stroke_width(self.width(1)))?;
                }
                Swatch::None => {}
            }
            self.text(&entry.text)?;
        }
        Ok(())
    }

    fn color_bar(&self, bar: &ColorBar) -> anyhow::Result<()> {
        let f = bar.frame;
        let (top, bottom) = (self.px(f64::from(f.top)), self.px(f64::from(f.bottom)));
        let (left, right) = (self.px(f64::from(f.left)), self.px(f64::from(f.right)));
        let rows = (bottom - top).max(1);
        for row in 0..rows {
            let fraction = (f64::from(row) + 0.5) / f64::from(rows);
            if let Some(colour) = bar.scale.colour(bar.axis.value_at(fraction)) {
                let y = bottom - row;
                self.root
                    .draw(&Rectangle::new(
                        [(left, y - 1), (right, y)],
                        rgb(colour).filled(),
                    ))
                    .map_err(fail)?;
            }
        }
        self.rect(f, rgb(FRAME).stroke_width(self.width(1)))?;
        for tick in &bar.axis.ticks {
            if let Some(y) = bar.y_px(tick.value) {
                let y = y.round() as i32;
                self.segment((f.right, y), (f.right + TICK_LEN_PX, y), FRAME, 1)?;
            }
        }
        for mark in &bar.marks {
            if let Some(y) = bar.y_px(mark.value) {
                let y = y.round() as i32;
                self.segment((f.left - TICK_LEN_PX, y), (f.right + 2, y), BLACK_RGB, 3)?;
            }
        }
        for label in bar.labels() {
            self.text(&label)?;
        }
        Ok(())
    }

    fn text(&self, label: &Label) -> anyhow::Result<()> {
        let h = match label.h_align {
            HAlign::Left => HPos::Left,
            HAlign::Center => HPos::Center,
            HAlign::Right => HPos::Right,
        };
        let v = match label.v_align {
            VAlign::Top => VPos::Top,
            VAlign::Center => VPos::Center,
            VAlign::Bottom => VPos::Bottom,
        };
        let font = FontDesc::new(
            FontFamily::Name(FONT),
            f64::from(label.size_px) * self.scale,
            FontStyle::Normal,
        );
        let font = if label.vertical {
            font.transform(FontTransform::Rotate270)
        } else {
            font
        };
        let text_style = font.color(&rgb(label.colour)).pos(Pos::new(h, v));
        self.root
            .draw(&Text::new(
                label.text.clone(),
                self.ipt(label.x_px, label.y_px),
                text_style,
            ))
            .map_err(fail)
    }

    /// Draws a polyline (layout pixels) clipped to `clip` with the dash pattern of `stroke`.
    fn polyline(&self, points: &[Px], stroke: Stroke, clip: PixelRect) -> anyhow::Result<()> {
        let style = rgb(stroke.colour).stroke_width(self.width(stroke.width_px));
        for piece in clip_polyline(points, clip) {
            for run in dash(&piece, stroke.dash.pattern_px()) {
                let px: Vec<(i32, i32)> = run.iter().map(|p| self.pt(*p)).collect();
                if px.len() >= 2 {
                    self.root.draw(&PathElement::new(px, style)).map_err(fail)?;
                }
            }
        }
        Ok(())
    }
}

const BLACK_RGB: Rgb = style::BLACK;

/// The parts of a polyline inside `clip` (Liang-Barsky on every segment).
fn clip_polyline(points: &[Px], clip: PixelRect) -> Vec<Vec<Px>> {
    let (l, r) = (f64::from(clip.left) - 0.5, f64::from(clip.right) + 0.5);
    let (t, b) = (f64::from(clip.top) - 0.5, f64::from(clip.bottom) + 0.5);
    let mut out: Vec<Vec<Px>> = Vec::new();
    let mut run: Vec<Px> = Vec::new();
    for pair in points.windows(2) {
        let [p, q] = pair else { continue };
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let mut t0 = 0.0_f64;
        let mut t1 = 1.0_f64;
        let mut visible = true;
        for (pk, qk) in [(-dx, p.0 - l), (dx, r - p.0), (-dy, p.1 - t), (dy, b - p.1)] {
            if pk == 0.0 {
                if qk < 0.0 {
                    visible = false;
                }
            } else {
                let ratio = qk / pk;
                if pk < 0.0 {
                    t0 = t0.max(ratio);
                } else {
                    t1 = t1.min(ratio);
                }
            }
        }
        if !visible || t0 > t1 {
            if !run.is_empty() {
                out.push(std::mem::take(&mut run));
            }
            continue;
        }
        let a = (p.0 + t0 * dx, p.1 + t0 * dy);
        let z = (p.0 + t1 * dx, p.1 + t1 * dy);
        if t0 > 0.0 && !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
        if run.is_empty() {
            run.push(a);
        }
        run.push(z);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut run));
        }
    }
    if run.len() >= 2 {
        out.push(run);
    }
    out
}

/// Cuts a polyline into the "on" runs of a dash pattern (on, off, on, off... in px); the pattern
/// continues across vertices. An empty pattern is a solid line.
fn dash(points: &[Px], pattern: &[f64]) -> Vec<Vec<Px>> {
    let period: f64 = pattern.iter().sum();
    if pattern.is_empty() || period.is_nan() || period <= 0.0 {
        return vec![points.to_vec()];
    }
    let mut out = Vec::new();
    let mut run: Vec<Px> = Vec::new();
    let mut phase_idx = 0usize;
    let mut left_in_phase = pattern.first().copied().unwrap_or(period);
    for pair in points.windows(2) {
        let [p, q] = pair else { continue };
        let length = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt();
        let mut done = 0.0;
        while done < length {
            let on = phase_idx.is_multiple_of(2);
            let step = left_in_phase.min(length - done);
            let at = |s: f64| {
                let f = if length > 0.0 { s / length } else { 0.0 };
                (p.0 + f * (q.0 - p.0), p.1 + f * (q.1 - p.1))
            };
            if on {
                if run.is_empty() {
                    run.push(at(done));
                }
                run.push(at(done + step));
            }
            done += step;
            left_in_phase -= step;
            if left_in_phase <= 1e-9 {
                if on && !run.is_empty() {
                    out.push(std::mem::take(&mut run));
                }
                phase_idx = (phase_idx + 1) % pattern.len();
                left_in_phase = pattern.get(phase_idx).copied().unwrap_or(period);
            }
        }
    }
    if run.len() >= 2 {
        out.push(run);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside_part_of_a_segment() {
        let clip = PixelRect::new(0, 0, 100, 100);
        let pieces = clip_polyline(&[(-50.0, 50.0), (50.0, 50.0), (150.0, 50.0)], clip);
        assert_eq!(pieces.len(), 1);
        let piece = &pieces[0];
        assert!((piece[0].0 + 0.5).abs() < 1e-9 && (piece.last().unwrap().0 - 100.5).abs() < 1e-9);
        assert!(clip_polyline(&[(-10.0, -10.0), (-5.0, 200.0)], clip).is_empty());
    }

    #[test]
    fn dashes_follow_the_pattern_across_vertices() {
        let runs = dash(&[(0.0, 0.0), (15.0, 0.0), (15.0, 17.0)], &[10.0, 6.0]);
        // On 0-10, off 10-16 (turning the corner at 15), on 16-26, off 26-32.
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(0.0, 0.0), (10.0, 0.0)]);
        assert_eq!(runs[1], vec![(15.0, 1.0), (15.0, 11.0)]);
        assert_eq!(dash(&[(0.0, 0.0), (5.0, 0.0)], &[]).len(), 1);
    }
}
