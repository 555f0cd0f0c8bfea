//! Figures drawn the same way into SVG and PNG, and the small-multiples grid of line panels
//! that most plots are.

use super::{register_font, PlotError, FAMILY};
use crate::trajectory::write_atomic;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// Something that draws itself onto any plotters backend.
pub trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draw onto `root` (already white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;

    /// Write `<dir>/<stem>.svg` and `<dir>/<stem>.png` (each atomically).
    fn save(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, PlotError> {
        register_font();
        let draw_err = |message: String| PlotError::Draw {
            plot: stem.to_string(),
            message,
        };
        let file_err = |path: &Path, e: std::io::Error| PlotError::File {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size()).into_drawing_area();
            root.fill(&WHITE).map_err(|e| draw_err(e.to_string()))?;
            self.draw(&root).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))?;
        }
        let svg_path = dir.join(format!("{stem}.svg"));
        write_atomic(&svg_path, svg.as_bytes()).map_err(|e| file_err(&svg_path, e))?;
        let (w, h) = self.size();
        let mut rgb = vec![255u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            self.draw(&root).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))?;
        }
        let png_path = dir.join(format!("{stem}.png"));
        let bytes = encode_png(&rgb, w, h).map_err(|e| draw_err(e.to_string()))?;
        write_atomic(&png_path, &bytes).map_err(|e| file_err(&png_path, e))?;
        Ok(vec![svg_path, png_path])
    }
}

/// 8-bit RGB `rgb` (row-major, `w × h`) as PNG, best compression with adaptive filtering.
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    /// Solid, the result.
    Solid,
    /// Dashed, a reference.
    Dashed,
}

/// One named line of a panel.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text.
    pub name: String,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Solid or dashed.
    pub style: LineStyle,
    /// Index into the palette (same index → same colour across panels).
    pub color: usize,
}

/// One chart of a grid.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// X axis label (with units).
    pub x_label: String,
    /// Y axis label (with units).
    pub y_label: String,
    /// Logarithmic y axis (non-positive values are dropped).
    pub log_y: bool,
    /// The lines.
    pub lines: Vec<Line>,
}

/// Panels in a grid under a title; the legend of the first panel explains every panel.
#[derive(Clone, Debug)]
pub struct PanelGrid {
    /// Figure title.
    pub title: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Columns of the grid.
    pub columns: usize,
}

/// Colours: result blue, reference black, then distinguishable others.
pub(crate) fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(30, 30, 30),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
    ];
    C[i % C.len()]
}

impl PanelGrid {
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1)).max(1)
    }
}

impl Figure for PanelGrid {
    fn size(&self) -> (u32, u32) {
        let cols = self.columns.clamp(1, self.panels.len().max(1)) as u32;
        let w = if cols == 1 { 720 } else { cols * 420 };
        (w, 70 + self.rows() as u32 * 280)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (top, body) = root.split_vertically(70);
        top.titled(&self.title, (FAMILY, 24))
            .map_err(|e| e.to_string())?;
        let cols = self.columns.clamp(1, self.panels.len().max(1));
        let areas = body.split_evenly((self.rows(), cols));
        let names = |p: &Panel| p.lines.iter().map(|l| l.name.clone()).collect::<Vec<_>>();
        let first = self.panels.first().map(names).unwrap_or_default();
        // Panels with the same lines share one legend under the title; otherwise each panel
        // with more than one line has its own.
        let shared = self.panels.iter().all(|p| names(p) == first);
        if shared {
            if let Some(p) = self.panels.first() {
                shared_legend(&top, &p.lines)?;
            }
        }
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(panel, area, !shared && panel.lines.len() > 1)?;
        }
        Ok(())
    }
}

/// A one-row legend centred at the bottom of the title strip.
fn shared_legend<DB: DrawingBackend>(
    top: &DrawingArea<DB, Shift>,
    lines: &[Line],
) -> Result<(), String> {
    let (w, h) = top.dim_in_pixel();
    let item = |l: &Line| 40 + 9 * l.name.chars().count() as i32;
    let total: i32 = lines.iter().map(item).sum();
    let mut x = (w as i32 - total) / 2;
    let y = h as i32 - 14;
    for l in lines {
        let c = palette(l.color).stroke_width(2);
        let seg = match l.style {
            LineStyle::Solid => vec![vec![(x, y), (x + 28, y)]],
            LineStyle::Dashed => vec![vec![(x, y), (x + 10, y)], vec![(x + 16, y), (x + 28, y)]],
        };
        for s in seg {
            top.draw(&PathElement::new(s, c))
                .map_err(|e| e.to_string())?;
        }
        let style =
            TextStyle::from((FAMILY, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        top.draw(&Text::new(l.name.clone(), (x + 34, y), style))
            .map_err(|e| e.to_string())?;
        x += item(l);
    }
    Ok(())
}

/// Tick labels: plain numbers, `1e-6` style for very large/small magnitudes or log axes.
/// `span` is the axis range: values within 1e-9 of it from zero print as `0`.
pub(crate) fn tick(v: f64, log: bool, span: f64) -> String {
    let v = if !log && v.abs() < 1e-9 * span.abs() {
        0.0
    } else {
        v
    };
    if log || v.abs() >= 1e4 || (v.abs() < 1e-3 && v != 0.0) {
        format!("{v:.0e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4 + 0.0)
    }
}

fn span(r: &std::ops::Range<f64>) -> f64 {
    r.end - r.start
}

/// Data range of the panel's lines, padded by 5 %; `(x0, x1, y0, y1)`.
fn ranges(p: &Panel) -> Option<(f64, f64, f64, f64)> {
    let pts = p.lines.iter().flat_map(|l| l.points.iter());
    let ok = |y: f64| y.is_finite() && (!p.log_y || y > 0.0);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts.filter(|(x, y)| x.is_finite() && ok(*y)) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return None;
    }
    if x1 <= x0 {
        (x0, x1) = (x0 - 0.5, x1 + 0.5);
    }
    if p.log_y {
        return Some((x0, x1, y0 / 2.0, y1 * 2.0));
    }
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        0.5 * y0.abs().max(1.0)
    };
    Some((x0, x1, y0 - pad, y1 + pad))
}

fn draw_panel<DB: DrawingBackend>(
    p: &Panel,
    area: &DrawingArea<DB, Shift>,
    legend: bool,
) -> Result<(), String> {
    let Some((x0, x1, y0, y1)) = ranges(p) else {
        return area
            .titled(&format!("{} (no data)", p.title), (FAMILY, 16))
            .map(|_| ())
            .map_err(|e| e.to_string());
    };
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, (FAMILY, 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(62);
    if p.log_y {
        let mut chart = b
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(|e| e.to_string())?;
        mesh_and_lines(&mut chart, p, legend, true)
    } else {
        let mut chart = b
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        mesh_and_lines(&mut chart, p, legend, false)
    }
}

fn mesh_and_lines<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    p: &Panel,
    legend: bool,
    log_y: bool,
) -> Result<(), String>
where
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let (xs, ys) = (span(&chart.x_range()), span(&chart.y_range()));
    let fmt = |y: &f64| tick(*y, log_y, ys);
    let xfmt = |x: &f64| tick(*x, false, xs);
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .light_line_style(RGBColor(242, 242, 242))
        .max_light_lines(1)
        .x_labels(6)
        .y_labels(6)
        .y_label_formatter(&fmt)
        .x_label_formatter(&xfmt)
        .draw()
        .map_err(|e| e.to_string())?;
    for line in &p.lines {
        let color = palette(line.color);
        let pts: Vec<(f64, f64)> = line
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_y || *y > 0.0))
            .collect();
        let style = color.stroke_width(2);
        let series = match line.style {
            LineStyle::Solid => chart.draw_series(LineSeries::new(pts, style)),
            LineStyle::Dashed => chart.draw_series(DashedLineSeries::new(pts, 8, 5, style)),
        }
        .map_err(|e| e.to_string())?;
        series.label(line.name.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
        });
    }
    if legend && !p.lines.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}
