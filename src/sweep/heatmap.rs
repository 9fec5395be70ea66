//! A metric over the first two varied parameters as a PNG heatmap (plotters, the same embedded font as the run
//! plots): one cell per grid point, log axes where the range is log, a colour bar (viridis) with the metric's
//! unit, diverged points grey and the stability boundary (between diverged and not) drawn as a black outline.
//! With one parameter the map is one row; with more than two, the others are held at their first value (the
//! title says which).

use super::spec::{Axis, Metric, Scale};
use super::{PointResult, SweepSpec};
use crate::plot::PlotError;
use crate::scenario::fmt_num;
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (900, 640);
const DIVERGED: RGBColor = RGBColor(205, 205, 205);
const STABLE: RGBColor = RGBColor(120, 180, 120);

/// How an axis is drawn: log10 of the values on a log axis, else the values.
fn to_plot(scale: Scale, v: f64) -> f64 {
    if scale == Scale::Log { v.log10() } else { v }
}

/// Cell edges of an axis in plot coordinates: midway between neighbours, the outer cells as wide as their
/// neighbour (one cell: ±0.5, a decade on a log axis).
fn cell_edges(axis: Option<&Axis>) -> Vec<f64> {
    let Some(axis) = axis else {
        return vec![0.0, 1.0];
    };
    let t: Vec<f64> = axis.values.iter().map(|&v| to_plot(axis.scale, v)).collect();
    let n = t.len();
    if n == 1 {
        return vec![t[0] - 0.5, t[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(t[0] - 0.5 * (t[1] - t[0]));
    e.extend(t.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(t[n - 1] + 0.5 * (t[n - 1] - t[n - 2]));
    e
}

/// How many labels plotters is asked for on an axis: on a log axis one per decade (so they fall on the decades),
/// else about eight.
fn label_count(log: bool, lo: f64, hi: f64) -> usize {
    if log && (hi - lo).is_finite() {
        ((hi - lo).floor() as usize + 1).clamp(3, 12)
    } else {
        8
    }
}

/// A tick's label: four significant digits at most, trailing zeros dropped (`200`, `0.05`, `1e5`).
fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return fmt_num(v);
    }
    let mag = v.abs().log10().floor();
    if !(-3.0..5.0).contains(&mag) {
        let s = format!("{v:.2e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let decimals = (3.0 - mag).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The value a cell shows: the metric, or for `diverged` 0/1; `None` where the point diverged (grey) or is
/// missing.
fn cell_value(spec: &SweepSpec, r: &PointResult, metric: Metric) -> Option<f64> {
    if metric == Metric::Diverged {
        return Some(if r.diverged_at_s.is_some() { 1.0 } else { 0.0 });
    }
    if r.diverged_at_s.is_some() {
        return None;
    }
    let k = spec.value_metrics().position(|m| m == metric)?;
    r.metrics.get(k).copied().filter(|v| v.is_finite())
}

/// Draw `metric` of `rows` (any order, any subset of the grid) into a PNG at `path`.
pub fn draw(
    path: &Path,
    scenario: &str,
    spec: &SweepSpec,
    rows: &[PointResult],
    metric: Metric,
) -> Result<(), PlotError> {
    crate::plot::register_font();
    let err = |e: &dyn std::fmt::Display| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    };
    let grid = &spec.grid;
    let (ax, ay) = (&grid.axes[0], grid.axes.get(1));
    let (nx, ny) = (ax.values.len(), ay.map_or(1, |a| a.values.len()));
    let mut by_index = vec![None; grid.len()];
    for r in rows {
        if let Some(slot) = by_index.get_mut(r.index) {
            *slot = Some(r);
        }
    }
    // cell (ix, iy): the other axes at their first value
    let cell = |ix: usize, iy: usize| {
        let mut c = vec![0; grid.axes.len()];
        c[0] = ix;
        if grid.axes.len() > 1 {
            c[1] = iy;
        }
        by_index[grid.index(&c)]
    };
    let diverged = |ix: usize, iy: usize| cell(ix, iy).is_some_and(|r| r.diverged_at_s.is_some());
    let values: Vec<f64> = (0..nx)
        .flat_map(|ix| (0..ny).map(move |iy| (ix, iy)))
        .filter_map(|(ix, iy)| cell(ix, iy).and_then(|r| cell_value(spec, r, metric)))
        .collect();
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    // a colour scale in log where the values are positive and span more than two decades
    let log_colour = metric != Metric::Diverged && lo > 0.0 && hi / lo > 100.0;
    let cmap = |v: f64| -> f64 { if log_colour { v.log10() } else { v } };
    let (c_lo, c_hi) = if lo.is_finite() {
        let (a, b) = (cmap(lo), cmap(hi));
        if b - a > 1e-12 * a.abs().max(1.0) {
            (a, b)
        } else {
            (a - 0.5, a + 0.5)
        }
    } else {
        (0.0, 1.0)
    };
    let colour_of = |v: f64| -> RGBColor {
        if metric == Metric::Diverged {
            return if v > 0.5 { DIVERGED } else { STABLE };
        }
        ViridisRGB.get_color(((cmap(v) - c_lo) / (c_hi - c_lo)).clamp(0.0, 1.0))
    };

    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 150);
    let fixed: Vec<String> = grid.axes[2.min(grid.axes.len())..]
        .iter()
        .map(|a| format!("{} = {}", a.param, fmt_num(a.values[0])))
        .collect();
    let title = format!(
        "{scenario} — {}{}",
        metric.name(),
        if fixed.is_empty() {
            String::new()
        } else {
            format!(" at {}", fixed.join(", "))
        }
    );
    let (ex, ey) = (cell_edges(Some(ax)), cell_edges(ay));
    let (x0, x1, y0, y1) = (ex[0], ex[nx], ey[0], ey[ny]);
    let axis_desc = |a: &Axis| {
        let unit = a.param.unit();
        let scale = if a.scale == Scale::Log { ", log" } else { "" };
        if unit.is_empty() {
            format!("{}{scale}", a.param)
        } else {
            format!("{} ({unit}{scale})", a.param)
        }
    };
    let mut chart = ChartBuilder::on(&main)
        .caption(&title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(if ay.is_some() { 72 } else { 12 })
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    let x_log = ax.scale == Scale::Log;
    let y_log = ay.is_some_and(|a| a.scale == Scale::Log);
    let label_of = move |log: bool| move |t: &f64| tick_label(if log { 10f64.powf(*t) } else { *t });
    let (x_fmt, y_fmt) = (label_of(x_log), label_of(y_log));
    let no_y = String::new();
    let y_desc = ay.map(axis_desc).unwrap_or(no_y);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(label_count(x_log, x0, x1))
        .y_labels(if ay.is_some() { label_count(y_log, y0, y1) } else { 0 })
        .x_desc(axis_desc(ax))
        .y_desc(y_desc)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(&e))?;
    let mut cells = Vec::with_capacity(nx * ny);
    for ix in 0..nx {
        for iy in 0..ny {
            let colour = match cell(ix, iy) {
                None => WHITE,
                Some(r) => cell_value(spec, r, metric).map_or(DIVERGED, colour_of),
            };
            cells.push(Rectangle::new(
                [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                colour.filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(|e| err(&e))?;
    // the stability boundary: every cell edge between a diverged point and one that did not diverge
    let mut edges = Vec::new();
    for ix in 0..nx {
        for iy in 0..ny {
            if ix + 1 < nx && diverged(ix, iy) != diverged(ix + 1, iy) {
                edges.push(vec![(ex[ix + 1], ey[iy]), (ex[ix + 1], ey[iy + 1])]);
            }
            if iy + 1 < ny && diverged(ix, iy) != diverged(ix, iy + 1) {
                edges.push(vec![(ex[ix], ey[iy + 1]), (ex[ix + 1], ey[iy + 1])]);
            }
        }
    }
    let n_div = (0..nx)
        .flat_map(|ix| (0..ny).map(move |iy| (ix, iy)))
        .filter(|&(ix, iy)| diverged(ix, iy))
        .count();
    chart
        .draw_series(edges.into_iter().map(|e| PathElement::new(e, BLACK.stroke_width(3))))
        .map_err(|e| err(&e))?;

    // the colour bar, or for `diverged` a two-entry legend
    let (bar_top, bar_bottom) = bar.split_vertically(SIZE.1 - 110);
    let note = format!("grey: diverged ({n_div} of {})", nx * ny);
    let small = ("sans-serif", 13).into_font();
    bar_bottom
        .draw(&Text::new(note, (4, 8), small.clone()))
        .map_err(|e| err(&e))?;
    bar_bottom
        .draw(&Text::new("black: stability boundary", (4, 28), small.clone()))
        .map_err(|e| err(&e))?;
    if metric == Metric::Diverged {
        for (k, (colour, text)) in [(STABLE, "did not diverge"), (DIVERGED, "diverged")]
            .into_iter()
            .enumerate()
        {
            let y = 60 + 30 * k as i32;
            bar_top
                .draw(&Rectangle::new([(6, y), (26, y + 20)], colour.filled()))
                .map_err(|e| err(&e))?;
            bar_top
                .draw(&Text::new(text, (32, y + 3), small.clone()))
                .map_err(|e| err(&e))?;
        }
    } else {
        let mut cb = ChartBuilder::on(&bar_top)
            .margin_top(44)
            .margin_bottom(8)
            .margin_right(6)
            .y_label_area_size(62)
            .build_cartesian_2d(0.0..1.0, c_lo..c_hi)
            .map_err(|e| err(&e))?;
        let c_fmt = label_of(log_colour);
        let desc = if log_colour {
            format!("{} (log)", metric.label())
        } else {
            metric.label().to_string()
        };
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(label_count(log_colour, c_lo, c_hi))
            .y_label_formatter(&c_fmt)
            .y_desc(desc)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        let steps = 200;
        cb.draw_series((0..steps).map(|k| {
            let (a, b) = (
                c_lo + (c_hi - c_lo) * k as f64 / steps as f64,
                c_lo + (c_hi - c_lo) * (k + 1) as f64 / steps as f64,
            );
            let v = if log_colour {
                10f64.powf(0.5 * (a + b))
            } else {
                0.5 * (a + b)
            };
            Rectangle::new([(0.0, a), (1.0, b)], colour_of(v).filled())
        }))
        .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        let t: Vec<String> = [1.0, 1.30103, 2.0]
            .iter()
            .map(|t: &f64| tick_label(10f64.powf(*t)))
            .collect();
        assert_eq!(t, ["10", "20", "100"]);
        assert_eq!(tick_label(0.6000000000000001), "0.6");
        assert_eq!(tick_label(123456.0), "1.23e5");
        assert_eq!(tick_label(0.05), "0.05");
    }
}
