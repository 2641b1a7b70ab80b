//! A study's plots: the trade-off scatter with its Pareto front (coloured by a
//! factor), a carpet of one output over two factors, and main-effect panels.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::FigureError;
use crate::render::{house_style, to_png, to_svg, Draw, PALETTE};

fn err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Plot { message: e.to_string() }
}

/// Viridis at `t` in `[0, 1]` (linear between nine of its stops).
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 } * (STOPS.len() - 1) as f64;
    let (i, f) = ((t.floor() as usize).min(STOPS.len() - 2), t - t.floor().min((STOPS.len() - 2) as f64));
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The range of finite values, widened by `pad` of its span (a point range by ±1 %).
fn span(v: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) =
        v.filter(|x| x.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let d = if hi > lo { (hi - lo) * pad } else { lo.abs().max(1e-12) * 0.01 };
    (lo - d, hi + d)
}

/// A colour bar's end label: four significant figures, without an exponent.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 15) as usize;
    format!("{v:.digits$}")
}

/// A colour bar for `(lo, hi)` labelled `label`, drawn down the right strip `area`.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    lo: f64,
    hi: f64,
) -> Result<(), FigureError> {
    let (w, h) = area.dim_in_pixel();
    let (top, bottom) = (60i32, h as i32 - 70);
    let n = 100;
    for k in 0..n {
        let y0 = bottom - (bottom - top) * (k + 1) / n;
        let y1 = bottom - (bottom - top) * k / n;
        area.draw(&Rectangle::new([(10, y0), (30, y1)], viridis(k as f64 / (n - 1) as f64).filled())).map_err(err)?;
    }
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    area.draw(&Text::new(tick(hi), (34, top - 6), font.clone())).map_err(err)?;
    area.draw(&Text::new(tick(lo), (34, bottom - 6), font.clone())).map_err(err)?;
    // The label reads upwards along the bar, right of the end labels, centred on it: a
    // factor's dotted name with its unit is longer than the strip is wide.
    let label_font = ("sans-serif", 14).into_font().transform(FontTransform::Rotate270).color(&BLACK);
    let (length, _) = area.estimate_text_size(label, &label_font).map_err(err)?;
    let x = w as i32 - 34;
    let y = (top + bottom) / 2 + length as i32 / 2;
    area.draw(&Text::new(label.to_string(), (x, y), label_font)).map_err(err)?;
    Ok(())
}

/// A study plot's chart: its title, axes over `x` and `y`, room for tick labels.
fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, FigureError> {
    ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)
}

/// The trade-off between two outputs: every design that ran, coloured by a factor,
/// and the non-dominated ones ringed and joined.
#[derive(Clone, Debug, PartialEq)]
pub struct Scatter {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The colour's factor, with unit.
    pub colour_label: String,
    /// (x, y, colour value) per design.
    pub points: Vec<(f64, f64, f64)>,
    /// Colour by the logarithm of the value (a factor sampled on a log scale).
    pub colour_log: bool,
    /// The Pareto front's (x, y).
    pub front: Vec<(f64, f64)>,
}

/// Size of a study plot \[px\].
pub const STUDY_SIZE: (u32, u32) = (1000, 680);

impl Draw for Scatter {
    fn size(&self) -> (u32, u32) {
        STUDY_SIZE
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_scatter(self, root).map_err(|e| e.to_string())
    }
}

fn draw_scatter<DB: DrawingBackend>(p: &Scatter, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let (plot, bar) = root.split_horizontally(STUDY_SIZE.0 - 130);
    let (x0, x1) = span(p.points.iter().map(|q| q.0), 0.05);
    let (y0, y1) = span(p.points.iter().map(|q| q.1), 0.05);
    let (c0, c1) = span(p.points.iter().map(|q| q.2), 0.0);
    let mut chart = chart(&plot, &p.title, (x0, x1), (y0, y1))?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    let xf = |v: &f64| crate::render::plain_tick(*v, xs);
    let yf = |v: &f64| crate::render::plain_tick(*v, ys);
    house_style(&mut chart.configure_mesh(), &p.x_label, &p.y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .draw()
        .map_err(err)?;
    let log = p.colour_log && c0 > 0.0;
    let scale = |c: f64| match (c1 > c0, log) {
        (false, _) => 0.5,
        (true, false) => (c - c0) / (c1 - c0),
        (true, true) => (c / c0).ln() / (c1 / c0).ln(),
    };
    chart
        .draw_series(p.points.iter().map(|&(x, y, c)| Circle::new((x, y), 4, viridis(scale(c)).filled())))
        .map_err(err)?;
    let mut front = p.front.clone();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let ring = PALETTE[1];
    chart
        .draw_series(LineSeries::new(front.iter().copied(), ring.stroke_width(2)))
        .map_err(err)?
        .label(format!("Pareto front ({} designs)", front.len()))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], ring.stroke_width(3)));
    chart.draw_series(front.iter().map(|&q| Circle::new(q, 7, ring.stroke_width(2)))).map_err(err)?;
    crate::render::house_legend(&mut chart).map_err(err)?;
    let label = if log { format!("{} (log)", p.colour_label) } else { p.colour_label.clone() };
    colour_bar(&bar, &label, c0, c1)
}

/// A family of [`Families`]: its name, its points in sweep order, and its nominal point.
pub type Family = (String, Vec<(f64, f64)>, Option<(f64, f64)>);

/// Several families of designs on one trade-off plane: each family a line through its
/// points in order (a scale swept), its nominal design marked, and the non-dominated
/// points of all families ringed (docs/dampers.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Families {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Per family: its name, its points in sweep order, and its nominal point.
    pub families: Vec<Family>,
    /// The non-dominated points of all families.
    pub front: Vec<(f64, f64)>,
}

impl Draw for Families {
    fn size(&self) -> (u32, u32) {
        STUDY_SIZE
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_families(self, root).map_err(|e| e.to_string())
    }
}

fn draw_families<DB: DrawingBackend>(p: &Families, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let all = || p.families.iter().flat_map(|f| f.1.iter().copied());
    let (x0, x1) = span(all().map(|q| q.0), 0.05);
    let (y0, y1) = span(all().map(|q| q.1), 0.05);
    // Room above the data for the legend.
    let y1 = y1 + 0.3 * (y1 - y0);
    let mut chart = chart(root, &p.title, (x0, x1), (y0, y1))?;
    house_style(&mut chart.configure_mesh(), &p.x_label, &p.y_label).draw().map_err(err)?;
    for (k, (name, pts, nominal)) in p.families.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let finite: Vec<(f64, f64)> = pts.iter().copied().filter(|q| q.0.is_finite() && q.1.is_finite()).collect();
        chart
            .draw_series(LineSeries::new(finite.iter().copied(), colour.stroke_width(2)))
            .map_err(err)?
            .label(name.clone())
            .legend(move |(x, y)| Circle::new((x + 11, y), 5, colour.filled()));
        chart.draw_series(finite.iter().map(|&q| Circle::new(q, 4, colour.filled()))).map_err(err)?;
        if let Some(q) = nominal {
            chart
                .draw_series([Circle::new(*q, 9, colour.filled()), Circle::new(*q, 9, BLACK.stroke_width(2))])
                .map_err(err)?;
        }
    }
    let front = p.front.clone();
    chart
        .draw_series(front.iter().map(|&q| Circle::new(q, 13, BLACK.stroke_width(1))))
        .map_err(err)?
        .label(format!("non-dominated ({})", front.len()))
        .legend(|(x, y)| Circle::new((x + 11, y), 7, BLACK.stroke_width(1)));
    crate::render::house_legend(&mut chart).map_err(err)
}

/// One output over two factors: a grid's cells filled by value, or (other designs) each
/// design's point.
#[derive(Clone, Debug, PartialEq)]
pub struct Carpet {
    /// Title.
    pub title: String,
    /// First factor, with unit.
    pub x_label: String,
    /// Second factor, with unit.
    pub y_label: String,
    /// The output, with unit.
    pub value_label: String,
    /// (x, y, value) per design.
    pub points: Vec<(f64, f64, f64)>,
    /// Draw the first factor's axis logarithmic (a factor sampled on a log scale).
    pub x_log: bool,
    /// The same for the second.
    pub y_log: bool,
}

impl Draw for Carpet {
    fn size(&self) -> (u32, u32) {
        STUDY_SIZE
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_carpet(self, root).map_err(|e| e.to_string())
    }
}

/// The distinct values of `v`, sorted.
fn levels(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut l: Vec<f64> = v.collect();
    l.sort_by(f64::total_cmp);
    l.dedup();
    l
}

/// `v` on an axis drawn logarithmic (`log`: its log10) or linear.
fn axis(v: f64, log: bool) -> f64 {
    if log {
        v.log10()
    } else {
        v
    }
}

/// Tick labels of an axis of [`axis`] coordinates: the value (10^v on a log axis) without
/// exponents.
fn axis_tick(v: f64, log: bool, span: f64) -> String {
    if log {
        crate::render::log_tick(10f64.powf(v))
    } else {
        crate::render::plain_tick(v, span)
    }
}

/// Cells of the interpolated surface of a sampled (not gridded) design, per axis.
const SURFACE_CELLS: usize = 48;

fn draw_carpet<DB: DrawingBackend>(p: &Carpet, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let (plot, bar) = root.split_horizontally(STUDY_SIZE.0 - 130);
    let (c0, c1) = span(p.points.iter().map(|q| q.2), 0.0);
    let scale = |c: f64| if c1 > c0 { (c - c0) / (c1 - c0) } else { 0.5 };
    // The design in axis coordinates (log10 of a log factor).
    // A log axis only over positive values (log10 of 0 would make the axis infinite).
    let x_log = p.x_log && p.points.iter().all(|q| q.0 > 0.0 && q.0.is_finite());
    let y_log = p.y_log && p.points.iter().all(|q| q.1 > 0.0 && q.1.is_finite());
    let pts: Vec<(f64, f64, f64)> = p.points.iter().map(|&(x, y, c)| (axis(x, x_log), axis(y, y_log), c)).collect();
    let (lx, ly) = (levels(pts.iter().map(|q| q.0)), levels(pts.iter().map(|q| q.1)));
    // A grid: every (x level, y level) pair once. Cells span halfway to the neighbours.
    let grid = lx.len() * ly.len() == pts.len() && lx.len() > 1 && ly.len() > 1;
    let edges = |l: &[f64]| -> Vec<f64> {
        let mut e = vec![l[0] - (l[1] - l[0]) / 2.0];
        e.extend(l.windows(2).map(|w| (w[0] + w[1]) / 2.0));
        e.push(l[l.len() - 1] + (l[l.len() - 1] - l[l.len() - 2]) / 2.0);
        e
    };
    let (x0, x1, y0, y1) = if grid {
        let (ex, ey) = (edges(&lx), edges(&ly));
        (ex[0], ex[ex.len() - 1], ey[0], ey[ey.len() - 1])
    } else {
        let ((a, b), (c, d)) = (span(pts.iter().map(|q| q.0), 0.02), span(pts.iter().map(|q| q.1), 0.02));
        (a, b, c, d)
    };
    let mut chart = chart(&plot, &p.title, (x0, x1), (y0, y1))?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    let xf = |v: &f64| axis_tick(*v, x_log, xs);
    let yf = |v: &f64| axis_tick(*v, y_log, ys);
    house_style(&mut chart.configure_mesh(), &p.x_label, &p.y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .disable_mesh()
        .draw()
        .map_err(err)?;
    if grid {
        let (ex, ey) = (edges(&lx), edges(&ly));
        chart
            .draw_series(pts.iter().map(|&(x, y, c)| {
                let i = lx.iter().position(|v| *v == x).expect("a level");
                let j = ly.iter().position(|v| *v == y).expect("a level");
                Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], viridis(scale(c)).filled())
            }))
            .map_err(err)?;
    } else {
        // A sampled design: the surface interpolated between the designs (inverse-distance
        // weighting, power 2, in axis coordinates scaled to the unit square), the designs
        // drawn on it.
        let n = SURFACE_CELLS;
        let (dx, dy) = ((x1 - x0) / n as f64, (y1 - y0) / n as f64);
        let value = |x: f64, y: f64| {
            let (mut num, mut den) = (0.0, 0.0);
            for &(px, py, c) in &pts {
                let d2 = ((x - px) / (x1 - x0)).powi(2) + ((y - py) / (y1 - y0)).powi(2);
                if d2 < 1e-24 {
                    return c;
                }
                num += c / d2;
                den += 1.0 / d2;
            }
            num / den
        };
        let cells = (0..n).flat_map(|i| (0..n).map(move |j| (i, j)));
        chart
            .draw_series(cells.map(|(i, j)| {
                let (x, y) = (x0 + (i as f64 + 0.5) * dx, y0 + (j as f64 + 0.5) * dy);
                let c = value(x, y);
                Rectangle::new(
                    [(x0 + i as f64 * dx, y0 + j as f64 * dy), (x0 + (i + 1) as f64 * dx, y0 + (j + 1) as f64 * dy)],
                    viridis(scale(c)).filled(),
                )
            }))
            .map_err(err)?;
        chart
            .draw_series(pts.iter().map(|&(x, y, c)| {
                EmptyElement::at((x, y))
                    + Circle::new((0, 0), 5, viridis(scale(c)).filled())
                    + Circle::new((0, 0), 5, BLACK.stroke_width(1))
            }))
            .map_err(err)?;
    }
    colour_bar(&bar, &p.value_label, c0, c1)
}

/// Main effects: for each factor (column) and output (row), the output's mean over the
/// designs at each level of the factor (a grid), or in each of its quantile bins.
#[derive(Clone, Debug, PartialEq)]
pub struct Effects {
    /// Title.
    pub title: String,
    /// Factor labels (columns).
    pub factors: Vec<String>,
    /// Output labels (rows).
    pub outputs: Vec<String>,
    /// `curves[row][column]`: (factor value, mean output) points.
    pub curves: Vec<Vec<Vec<(f64, f64)>>>,
    /// Per factor (column): draw its axis logarithmic (a factor sampled on a log scale).
    pub factor_log: Vec<bool>,
}

impl Draw for Effects {
    fn size(&self) -> (u32, u32) {
        (300 * self.factors.len().max(1) as u32 + 60, 260 * self.outputs.len().max(1) as u32 + 50)
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_effects(self, root).map_err(|e| e.to_string())
    }
}

fn draw_effects<DB: DrawingBackend>(p: &Effects, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let (title, body) = root.split_vertically(40);
    title.draw(&Text::new(p.title.clone(), (16, 10), ("sans-serif", 20).into_font().color(&BLACK))).map_err(err)?;
    let cells = body.split_evenly((p.outputs.len().max(1), p.factors.len().max(1)));
    for (r, row) in p.curves.iter().enumerate() {
        // One y range per output row, so the factors' effects compare at a glance.
        let (y0, y1) = span(row.iter().flatten().map(|q| q.1), 0.1);
        for (c, pts) in row.iter().enumerate() {
            let area = &cells[r * p.factors.len() + c];
            let log = p.factor_log.get(c).copied().unwrap_or(false) && pts.iter().all(|q| q.0 > 0.0 && q.0.is_finite());
            let pts: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (axis(x, log), y)).collect();
            let (x0, x1) = span(pts.iter().map(|q| q.0), 0.05);
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .x_label_area_size(40)
                .y_label_area_size(if c == 0 { 70 } else { 40 })
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(err)?;
            let ylab = if c == 0 { p.outputs[r].as_str() } else { "" };
            let (xs, ys) = (x1 - x0, y1 - y0);
            let xf = |v: &f64| axis_tick(*v, log, xs);
            let yf = |v: &f64| crate::render::plain_tick(*v, ys);
            house_style(&mut chart.configure_mesh(), &p.factors[c], ylab)
                .x_label_formatter(&xf)
                .y_label_formatter(&yf)
                .x_labels(4)
                .y_labels(5)
                .draw()
                .map_err(err)?;
            let colour = PALETTE[r % PALETTE.len()];
            chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2))).map_err(err)?;
            chart.draw_series(pts.iter().map(|&q| Circle::new(q, 3, colour.filled()))).map_err(err)?;
        }
    }
    Ok(())
}

/// A search's convergence: its front's hypervolume (or its best objective) against the
/// evaluations so far, a point per generation (`study optimize`'s `<results>.convergence.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct Convergence {
    /// Title.
    pub title: String,
    /// What is drawn against the evaluations (the hypervolume, or the best objective).
    pub y_label: String,
    /// (evaluations, hypervolume) per generation, in order.
    pub points: Vec<(f64, f64)>,
}

impl Draw for Convergence {
    fn size(&self) -> (u32, u32) {
        STUDY_SIZE
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_convergence(self, root).map_err(|e| e.to_string())
    }
}

fn draw_convergence<DB: DrawingBackend>(p: &Convergence, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let (x0, x1) = span(p.points.iter().map(|q| q.0).chain([0.0]), 0.03);
    let (y0, y1) = span(p.points.iter().map(|q| q.1), 0.08);
    let mut chart = chart(root, &p.title, (x0, x1), (y0, y1))?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    let xf = |v: &f64| crate::render::plain_tick(*v, xs);
    let yf = |v: &f64| crate::render::plain_tick(*v, ys);
    house_style(&mut chart.configure_mesh(), "evaluations", &p.y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .draw()
        .map_err(err)?;
    let colour = PALETTE[0];
    chart.draw_series(LineSeries::new(p.points.iter().copied(), colour.stroke_width(2))).map_err(err)?;
    chart.draw_series(p.points.iter().map(|&q| Circle::new(q, 4, colour.filled()))).map_err(err)?;
    Ok(())
}

macro_rules! outputs {
    ($($t:ty),*) => {$(
        impl $t {
            /// As an SVG document.
            pub fn svg(&self) -> Result<String, FigureError> {
                to_svg(self).map_err(|message| FigureError::Plot { message })
            }
            /// As PNG bytes.
            pub fn png(&self) -> Result<Vec<u8>, FigureError> {
                to_png(self).map_err(|message| FigureError::Plot { message })
            }
        }
    )*};
}
outputs!(Scatter, Carpet, Effects, Families, Convergence);

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour map's ends are viridis's, and it is monotone in lightness (its sum of
    /// channels grows), so a larger value never looks darker.
    #[test]
    fn viridis_runs_dark_to_light() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        let sum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        let s: Vec<u32> = (0..=100).map(|k| sum(viridis(k as f64 / 100.0))).collect();
        assert!(s.windows(2).all(|w| w[1] + 2 >= w[0]), "{s:?}");
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    /// Every plot renders to SVG with its title and to a PNG of its size.
    #[test]
    fn study_plots_render() {
        let pts: Vec<(f64, f64, f64)> = (0..9).map(|i| ((i % 3) as f64, (i / 3) as f64, i as f64)).collect();
        let s = Scatter {
            title: "trade-off".into(),
            x_label: "a".into(),
            y_label: "b".into(),
            colour_label: "c".into(),
            points: pts.clone(),
            colour_log: false,
            front: vec![(0.0, 0.0)],
        };
        assert!(s.svg().unwrap().contains("trade-off"));
        assert!(s.png().unwrap().starts_with(b"\x89PNG"));
        let c = Carpet {
            title: "carpet".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            value_label: "v".into(),
            points: pts,
            x_log: false,
            y_log: true,
        };
        assert!(c.svg().unwrap().contains("carpet"));
        let e = Effects {
            title: "effects".into(),
            factors: vec!["f".into(), "g".into()],
            outputs: vec!["o".into()],
            curves: vec![vec![vec![(0.0, 1.0), (1.0, 2.0)], vec![(0.0, 1.5), (1.0, 1.4)]]],
            factor_log: vec![false, false],
        };
        assert!(e.svg().unwrap().contains("effects"));
        let f = Families {
            title: "families".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            families: vec![
                ("one".into(), vec![(0.0, 1.0), (1.0, 0.5)], Some((1.0, 0.5))),
                ("two".into(), vec![(0.5, 0.2)], None),
            ],
            front: vec![(0.5, 0.2), (0.0, 1.0)],
        };
        let svg = f.svg().unwrap();
        assert!(svg.contains("families") && svg.contains("two") && svg.contains("non-dominated (2)"));
        // Four significant figures at the colour bar's ends, zero and extremes included,
        // never in exponent notation.
        assert_eq!(
            [tick(0.0), tick(6000.0), tick(0.7280), tick(1.2e-6), tick(2.5e7)],
            ["0", "6000", "0.7280", "0.000001200", "25000000"]
        );
    }
}
