//! PNG line plots of recorded runs (plotters, bitmap backend). Text uses egui's default font (Ubuntu Light),
//! embedded, so plots look the same on every machine and need no system fonts.

use plotters::prelude::*;
use std::path::Path;

/// One curve: `y` against `x`; targets (q0, p0) are drawn dashed.
pub struct Series<'a> {
    pub label: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub dashed: bool,
    /// Index into the palette; a measured curve and its target share a colour.
    pub colour: usize,
}

impl<'a> Series<'a> {
    /// A measured curve.
    pub fn solid(label: impl Into<String>, x: &'a [f64], y: &'a [f64], colour: usize) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            dashed: false,
            colour,
        }
    }
    /// A target curve, dashed and without its own legend entry.
    pub fn dashed(x: &'a [f64], y: &'a [f64], colour: usize) -> Self {
        Series {
            label: String::new(),
            x,
            y,
            dashed: true,
            colour,
        }
    }
}

/// Titles and axes of one plot.
pub struct Panel<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// The same scale on both axes (paths in a plane).
    pub equal_axes: bool,
}

#[derive(Debug, thiserror::Error)]
#[error("{file}: cannot draw the plot: {message}")]
pub struct PlotError {
    pub file: String,
    pub message: String,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The embedded font under the name `sans-serif` (once per process).
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the only failure is a malformed font, which the embedded one is not
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// Finite bounds of values, padded 5 % (a flat curve gets ±1 around its value, no data gives [0, 1]).
fn padded_bounds<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (lo, hi) = values
        .copied()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 1.0, hi + 1.0)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    (
        padded_bounds(series.iter().flat_map(|s| s.x.iter())),
        padded_bounds(series.iter().flat_map(|s| s.y.iter())),
    )
}

/// Draw `series` into a PNG of `size` pixels.
pub fn line_plot(path: &Path, panel: &Panel, series: &[Series], size: (u32, u32)) -> Result<(), PlotError> {
    let Panel {
        title,
        x_label,
        y_label,
        equal_axes,
    } = *panel;
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds(series);
    if equal_axes {
        // widen the narrower range so one metre is as long on both axes (plot area ≈ size minus margins)
        let (w, h) = (
            f64::from(size.0.saturating_sub(80)).max(1.0),
            f64::from(size.1.saturating_sub(80)).max(1.0),
        );
        let scale = ((x1 - x0) / w).max((y1 - y0) / h);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1, y0, y1) = (
            cx - 0.5 * scale * w,
            cx + 0.5 * scale * w,
            cy - 0.5 * scale * h,
            cy + 0.5 * scale * h,
        );
    }
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| err(&e))?;
    for s in series {
        let colour = PALETTE[s.colour % PALETTE.len()];
        let points: Vec<(f64, f64)> =
            s.x.iter()
                .zip(s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (*x, *y))
                .collect();
        let style = colour.stroke_width(2);
        let drawn = if s.dashed {
            chart.draw_series(DashedLineSeries::new(points, 6, 4, colour.stroke_width(1)))
        } else {
            chart.draw_series(LineSeries::new(points, style))
        };
        let drawn = drawn.map_err(|e| err(&e))?;
        if !s.label.is_empty() {
            drawn
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
    }
    if series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
