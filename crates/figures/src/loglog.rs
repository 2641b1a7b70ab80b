//! Log–log line plots (the work-precision diagrams of `jounce bench work-precision`, the
//! ride plots of `jounce ride --plot-dir`): one line per named series, with markers
//! where it has few points, drawn with the same backends, font and
//! palette as the paper's figures.

use plotters::prelude::*;

use crate::figure::FigureError;
use crate::render::{house_legend, house_style, to_png, to_svg, Draw, PALETTE};

/// A log–log plot of named point series.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLog {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// (legend, points); points with a non-positive or non-finite coordinate are skipped,
    /// and a series left with none is named in the legend as having no successful run.
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
}

/// Series of at most this many points are drawn with a marker at each point.
pub const MAX_MARKED: usize = 50;

/// Size of a log–log plot \[px\].
pub const LOGLOG_SIZE: (u32, u32) = (900, 600);

fn err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Plot { message: e.to_string() }
}

/// Whole decades around the positive, finite values (one decade at least).
pub(crate) fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return (1e-10, 1.0);
    }
    let (a, b) = (lo.log10().floor(), hi.log10().ceil());
    (10f64.powf(a), 10f64.powf(if b > a { b } else { a + 1.0 }))
}

fn draw<DB: DrawingBackend>(p: &LogLog, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let ok = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0;
    let (x0, x1) = decades(p.lines.iter().flat_map(|l| l.1.iter().filter(|q| ok(q)).map(|q| q.0)));
    let (y0, y1) = decades(p.lines.iter().flat_map(|l| l.1.iter().filter(|q| ok(q)).map(|q| q.1)));
    let mut chart = ChartBuilder::on(root)
        .caption(p.title.clone(), ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(err)?;
    let fmt = |v: &f64| crate::render::log_tick(*v);
    house_style(&mut chart.configure_mesh(), &p.x_label, &p.y_label)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .draw()
        .map_err(err)?;
    for (k, (label, pts)) in p.lines.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = pts.iter().copied().filter(|q| ok(q)).collect();
        // A series with nothing to draw (every run failed) still says so in the legend.
        let label = if pts.is_empty() { format!("{label} (no successful run)") } else { label.clone() };
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
            .map_err(err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
        // Markers on a series of runs (a few points), none on a curve.
        if pts.len() <= MAX_MARKED {
            chart.draw_series(pts.iter().map(|&q| Circle::new(q, 4, color.filled()))).map_err(err)?;
        }
    }
    house_legend(&mut chart).map_err(err)?;
    Ok(())
}

impl Draw for LogLog {
    fn size(&self) -> (u32, u32) {
        LOGLOG_SIZE
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        draw(self, root).map_err(|e| e.to_string())
    }
}

impl LogLog {
    /// The plot as an SVG document of [`LOGLOG_SIZE`].
    pub fn svg(&self) -> Result<String, FigureError> {
        to_svg(self).map_err(|message| FigureError::Plot { message })
    }

    /// The plot as PNG bytes of [`LOGLOG_SIZE`].
    pub fn png(&self) -> Result<Vec<u8>, FigureError> {
        to_png(self).map_err(|message| FigureError::Plot { message })
    }
}
