//! Drawing a [`Figure`] with plotters, to SVG text or PNG bytes.

use std::sync::Once;

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::figure::{Figure, FigureError, Panel, Style, TITLE_H};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// plotters measures text with the embedded font for every backend (the SVG keeps the
/// text as text; the PNG rasterises it).
pub(crate) fn register() {
    REGISTER.call_once(|| {
        // The font is a compile-time constant checked by the tests; failure is a build defect.
        register_font("sans-serif", FontStyle::Normal, FONT).unwrap_or_else(|_| panic!("embedded font unreadable"));
    });
}

/// A colour-blind-safe palette (Okabe–Ito), in legend order.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Something drawn on one canvas of a fixed size: a figure or a log–log plot.
pub(crate) trait Draw {
    /// Canvas size \[px\].
    fn size(&self) -> (u32, u32);
    /// Draws onto `root` (any backend); plotters' errors as text.
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// `d` as a standalone SVG document.
pub(crate) fn to_svg(d: &impl Draw) -> Result<String, String> {
    register();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, d.size()).into_drawing_area();
        d.draw_on(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(s)
}

/// `d` as PNG bytes (8-bit RGB, best compression: the figures are line art).
pub(crate) fn to_png(d: &impl Draw) -> Result<Vec<u8>, String> {
    register();
    let (w, h) = d.size();
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        d.draw_on(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    let mut out = vec![];
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Best);
    let mut wr = enc.write_header().map_err(|e| e.to_string())?;
    wr.write_image_data(&rgb).map_err(|e| e.to_string())?;
    wr.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

/// The house style of every axis: labels with units, one font, a faint fine grid.
pub(crate) fn house_style<'m, 'a, 'b, X, Y, XT, YT, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    x_label: &str,
    y_label: &str,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = XT> + ValueFormatter<XT>,
    Y: Ranged<ValueType = YT> + ValueFormatter<YT>,
    DB: DrawingBackend,
{
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(238, 238, 238))
}

impl Draw for Figure {
    fn size(&self) -> (u32, u32) {
        Figure::size(self)
    }
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(self, root).map_err(|e| e.to_string())
    }
}

/// The figure as a standalone SVG document of [`Figure::size`].
pub fn render_svg(fig: &Figure) -> Result<String, FigureError> {
    to_svg(fig).map_err(|message| FigureError::Render { number: fig.number, message })
}

/// The figure as PNG bytes (8-bit RGB) of [`Figure::size`].
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, FigureError> {
    to_png(fig).map_err(|message| FigureError::Render { number: fig.number, message })
}

fn err(fig: &Figure, e: impl std::fmt::Display) -> FigureError {
    FigureError::Render { number: fig.number, message: e.to_string() }
}

fn draw<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(|e| err(fig, e))?;
    let (title, body) = root.split_vertically(TITLE_H);
    title
        .draw(&Text::new(fig.title.clone(), (16, 8), ("sans-serif", 24).into_font().color(&BLACK)))
        .map_err(|e| err(fig, e))?;
    title
        .draw(&Text::new(fig.caption.clone(), (16, 40), ("sans-serif", 14).into_font().color(&RGBColor(60, 60, 60))))
        .map_err(|e| err(fig, e))?;
    for (panel, area) in fig.panels.iter().zip(body.split_evenly(fig.grid)) {
        draw_panel(fig, panel, &area).map_err(|e| err(fig, e))?;
    }
    Ok(())
}

/// Axis range of `values` with 5 % padding; a flat signal gets a visible band.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 { 0.05 * span } else { lo.abs().max(1e-300) * 0.5 + f64::MIN_POSITIVE };
    if span == 0.0 && lo == 0.0 {
        return (-1.0, 1.0);
    }
    (lo - pad, hi + pad)
}

/// Tick labels on a linear axis, without exponents: the decimals the tick step needs.
/// (The renderer puts every panel's values in a unit with an SI prefix that brings them
/// to 0.1…1000 first, [`si_prefix`], so plain numbers suffice.)
pub(crate) fn plain_tick(v: f64, span: f64) -> String {
    if v == 0.0 || v.abs() < 1e-9 * span {
        return "0".into();
    }
    // Ticks fall on multiples of 1, 2 or 5 × 10^k, about a tenth of the span apart.
    let step = span / 10.0;
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    format!("{v:.decimals$}")
}

/// Tick labels on a log axis: plain numbers from 0.001 to 1000, powers of ten as
/// `10⁻⁶`, `10⁸` beyond (never `1e-6`).
pub(crate) fn log_tick(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let k = v.log10().round();
    let is_decade = (v / 10f64.powf(k) - 1.0).abs() < 1e-9;
    if (1e-3..=1e3).contains(&v) {
        let decimals = if v >= 1.0 { 0 } else { (-v.log10().floor()) as usize };
        return format!("{v:.decimals$}");
    }
    let sup = |s: String| -> String {
        s.chars()
            .map(|c| match c {
                '-' => '⁻',
                '0' => '⁰',
                '1' => '¹',
                '2' => '²',
                '3' => '³',
                '4' => '⁴',
                '5' => '⁵',
                '6' => '⁶',
                '7' => '⁷',
                '8' => '⁸',
                '9' => '⁹',
                c => c,
            })
            .collect()
    };
    if is_decade {
        format!("10{}", sup(format!("{}", k as i64)))
    } else {
        let m = v / 10f64.powf(v.log10().floor());
        format!("{m:.0}·10{}", sup(format!("{}", v.log10().floor() as i64)))
    }
}

/// The SI prefix that puts `peak` (the largest |value| of a panel, in `unit`) in
/// [0.1, 1000): `(factor to divide by, the prefixed unit)`. Units without a prefix —
/// angles in degrees, ratios `-`, units that already have one — are left as they are.
pub(crate) fn si_prefix(unit: &str, peak: f64) -> (f64, String) {
    const PREFIXABLE: [&str; 6] = ["m", "m/s", "m/s^2", "m/s²", "N", "m/s^3"];
    if !(PREFIXABLE.contains(&unit) && peak.is_finite() && peak > 0.0) {
        return (1.0, unit.to_string());
    }
    const PREFIXES: [(f64, &str); 9] = [
        (1e-15, "f"),
        (1e-12, "p"),
        (1e-9, "n"),
        (1e-6, "µ"),
        (1e-3, "m"),
        (1.0, ""),
        (1e3, "k"),
        (1e6, "M"),
        (1e9, "G"),
    ];
    // A length in km reads oddly for a car: lengths stop at metres.
    let top = if unit == "m" { 1.0 } else { 1e9 };
    let (f, p) = PREFIXES
        .iter()
        .rev()
        .filter(|(f, _)| *f <= top)
        .find(|(f, _)| peak / f >= 0.1 * 1.0001)
        .copied()
        .unwrap_or(PREFIXES[0]);
    (f, format!("{p}{unit}"))
}

/// `label` with its unit (the first `[...]`) replaced, and the unit it had.
fn with_unit(label: &str, unit: &str) -> String {
    match (label.find('['), label.find(']')) {
        (Some(a), Some(b)) if b > a => format!("{}[{unit}]{}", &label[..a], &label[b + 1..]),
        _ => label.to_string(),
    }
}

/// The unit in `label`'s first `[...]`.
fn unit_of(label: &str) -> &str {
    match (label.find('['), label.find(']')) {
        (Some(a), Some(b)) if b > a => &label[a + 1..b],
        _ => "",
    }
}

fn draw_panel<DB: DrawingBackend>(
    fig: &Figure,
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let col = |i: usize| &fig.columns[i].values;
    let peak = |v: &mut dyn Iterator<Item = f64>| v.filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
    let time_axis = panel.series.iter().all(|s| s.x == 0);
    // Each axis in the unit with the SI prefix that puts its values in 0.1…1000, so the
    // ticks are plain numbers (a class-C wheel acceleration in m/s², not 8.0e4 mm/s²).
    let (fx, x_unit) = if time_axis {
        (1.0, unit_of(&panel.x_label).to_string())
    } else {
        let mut xs = panel.series.iter().flat_map(|s| col(s.x).iter().copied());
        si_prefix(unit_of(&panel.x_label), peak(&mut xs))
    };
    let mut ys = panel
        .series
        .iter()
        .flat_map(|s| col(s.y).iter().copied())
        .chain(panel.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    let (fy, y_unit) = si_prefix(unit_of(&panel.y_label), peak(&mut ys));
    let xs = panel
        .series
        .iter()
        .flat_map(|s| col(s.x).iter().map(move |v| v / fx))
        .chain(panel.curves.iter().flat_map(|c| c.points.iter().map(move |p| p.0 / fx)));
    let (x0, x1) = if time_axis {
        // Time axes run exactly over the run.
        let t = col(0);
        (t[0], t[t.len() - 1].max(t[0] + 1e-9))
    } else {
        range(xs)
    };
    let ys = panel
        .series
        .iter()
        .flat_map(|s| col(s.y).iter().map(move |v| v / fy))
        .chain(panel.curves.iter().flat_map(|c| c.points.iter().map(move |p| p.1 / fy)));
    let (y0, y1) = range(ys);
    let (xspan, yspan) = (x1 - x0, y1 - y0);
    let xf = move |v: &f64| plain_tick(*v, xspan);
    let yf = move |v: &f64| plain_tick(*v, yspan);
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title.clone(), ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(46)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    house_style(&mut chart.configure_mesh(), &with_unit(&panel.x_label, &x_unit), &with_unit(&panel.y_label, &y_unit))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .max_light_lines(4)
        .draw()?;
    let mut k = 0;
    for c in &panel.curves {
        let color = RGBColor(120, 120, 120);
        chart
            .draw_series(LineSeries::new(c.points.iter().map(|p| (p.0 / fx, p.1 / fy)), color.stroke_width(2)))?
            .label(c.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2)));
    }
    for s in &panel.series {
        let color = PALETTE[k % PALETTE.len()];
        k += 1;
        let pts = col(s.x).iter().map(|v| v / fx).zip(col(s.y).iter().map(|v| v / fy));
        match s.style {
            Style::Under => {
                let pale = color.mix(0.35);
                chart
                    .draw_series(LineSeries::new(pts, pale.stroke_width(7)))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], pale.stroke_width(7)));
            }
            Style::Line => {
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2)));
            }
            Style::Points => {
                // A dot per distinct pixel: thousands of samples on one curve would
                // otherwise repeat the same circles (a 2 MB SVG for the same picture).
                let mut seen = std::collections::HashSet::new();
                let coord = chart.as_coord_spec().clone();
                let pts = pts.filter(move |p| seen.insert(coord.translate(p)));
                chart
                    .draw_series(pts.map(|p| Circle::new(p, 2, color.filled())))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 11, y), 3, color.filled()));
            }
        }
    }
    // The legend in the corner the data leave emptiest, so it hides no trace (the
    // damping law runs through the upper right corner, a time trace often through all).
    let unit = |(x, y): (f64, f64)| ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
    let series = panel.series.iter().flat_map(|s| col(s.x).iter().map(|v| v / fx).zip(col(s.y).iter().map(|v| v / fy)));
    let curves = panel.curves.iter().flat_map(|c| c.points.iter().map(|p| (p.0 / fx, p.1 / fy)));
    house_legend_at(&mut chart, emptiest_corner(series.chain(curves).map(unit)))
}

/// The corner of a plot (upper right first) that the fewest of `points` (in the plot's
/// unit square, x right, y up) fall in: where a legend hides the least.
pub(crate) fn emptiest_corner(points: impl Iterator<Item = (f64, f64)>) -> SeriesLabelPosition {
    let mut hits = [0usize; 4];
    for (u, v) in points {
        let (left, right, top, bottom) = (u < 0.4, u > 0.6, v > 0.7, v < 0.3);
        if let Some(k) = [top && right, top && left, bottom && right, bottom && left].iter().position(|c| *c) {
            hits[k] += 1;
        }
    }
    match (0..4).min_by_key(|&k| hits[k]).unwrap_or(0) {
        0 => SeriesLabelPosition::UpperRight,
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        _ => SeriesLabelPosition::LowerLeft,
    }
}

/// The house legend at `at`, on a translucent white box.
pub(crate) fn house_legend_at<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 14))
        .draw()
}

/// The house legend: upper right, on a translucent white box.
pub(crate) fn house_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    house_legend_at(chart, SeriesLabelPosition::UpperRight)
}
