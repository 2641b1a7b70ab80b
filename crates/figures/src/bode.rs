//! Bode diagrams of frequency responses (`jounce frf --plot`): the magnitude of each
//! output on log–log axes, one panel per unit (a tire load per metre of road is not drawn
//! on the axis of a height per metre), and every output's phase on one panel below, on
//! the same frequency axis.

use plotters::prelude::*;

use crate::figure::FigureError;
use crate::loglog::decades;
use crate::render::{
    emptiest_corner, house_legend_at, house_style, log_tick, plain_tick, to_png, to_svg, Draw, PALETTE,
};

/// One output's response.
#[derive(Clone, Debug, PartialEq)]
pub struct BodeLine {
    /// Legend text (the channel's name, as `jounce channels` gives it).
    pub label: String,
    /// The unit of the response per metre of road (`m/m`, `N/m`, `(m/s^2)/m`).
    pub unit: String,
    /// Its magnitude at each frequency.
    pub magnitude: Vec<f64>,
    /// Its phase at each frequency \[deg\], in (−180, 180].
    pub phase_deg: Vec<f64>,
}

/// A Bode diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Bode {
    /// Title.
    pub title: String,
    /// What was linearised and how it is driven (the case, the input, the linearisation).
    pub caption: String,
    /// The frequencies \[Hz\], increasing.
    pub freqs: Vec<f64>,
    /// The outputs.
    pub lines: Vec<BodeLine>,
}

/// Width of a Bode diagram, and the height of one panel \[px\].
const WIDTH: u32 = 1000;
const PANEL: u32 = 330;
const HEAD: u32 = 64;

fn err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Plot { message: e.to_string() }
}

impl Bode {
    /// The units of the magnitude panels, in the order of first appearance.
    fn units(&self) -> Vec<&str> {
        let mut u: Vec<&str> = vec![];
        for l in &self.lines {
            if !u.contains(&l.unit.as_str()) {
                u.push(&l.unit);
            }
        }
        u
    }

    /// The diagram as an SVG document.
    pub fn svg(&self) -> Result<String, FigureError> {
        to_svg(self).map_err(|message| FigureError::Plot { message })
    }

    /// The diagram as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>, FigureError> {
        to_png(self).map_err(|message| FigureError::Plot { message })
    }
}

impl Draw for Bode {
    fn size(&self) -> (u32, u32) {
        (WIDTH, HEAD + PANEL * (self.units().len() as u32 + 1))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
        draw(self, root).map_err(|e| e.to_string())
    }
}

fn draw<DB: DrawingBackend>(b: &Bode, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), FigureError> {
    root.fill(&WHITE).map_err(err)?;
    let (head, body) = root.split_vertically(HEAD);
    head.draw(&Text::new(b.title.clone(), (16, 8), ("sans-serif", 22).into_font().color(&BLACK))).map_err(err)?;
    head.draw(&Text::new(b.caption.clone(), (16, 38), ("sans-serif", 14).into_font().color(&RGBColor(60, 60, 60))))
        .map_err(err)?;
    let units = b.units();
    let areas = body.split_evenly((units.len() + 1, 1));
    let (f0, f1) = (b.freqs[0], b.freqs[b.freqs.len() - 1].max(b.freqs[0] * 1.0001));
    let xf = |v: &f64| log_tick(*v);
    for (unit, area) in units.iter().zip(&areas) {
        let lines: Vec<(usize, &BodeLine)> = b.lines.iter().enumerate().filter(|(_, l)| l.unit == *unit).collect();
        let (y0, y1) = decades(lines.iter().flat_map(|(_, l)| l.magnitude.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(84)
            .build_cartesian_2d((f0..f1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        let yf = |v: &f64| log_tick(*v);
        house_style(&mut chart.configure_mesh(), "frequency [Hz]", &format!("magnitude [{unit}]"))
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .draw()
            .map_err(err)?;
        for (k, l) in lines {
            let color = PALETTE[k % PALETTE.len()];
            let pts = b.freqs.iter().zip(&l.magnitude).map(|(f, m)| (*f, *m)).filter(|p| p.1 > 0.0 && p.1.is_finite());
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(err)?
                .label(l.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
        }
        let (lx, ly) = ((f1 / f0).log10(), (y1 / y0).log10());
        let pts = b.lines.iter().filter(|l| l.unit == *unit).flat_map(|l| {
            b.freqs
                .iter()
                .zip(&l.magnitude)
                .filter(|p| *p.1 > 0.0)
                .map(|(f, m)| ((f / f0).log10() / lx, (m / y0).log10() / ly))
        });
        house_legend_at(&mut chart, emptiest_corner(pts)).map_err(err)?;
    }
    let area = &areas[units.len()];
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(84)
        .build_cartesian_2d((f0..f1).log_scale(), -180.0..180.0)
        .map_err(err)?;
    let yf = |v: &f64| plain_tick(*v, 360.0);
    house_style(&mut chart.configure_mesh(), "frequency [Hz]", "phase [deg]")
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .y_labels(9)
        .draw()
        .map_err(err)?;
    for (k, l) in b.lines.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        // A phase that wraps from +180 to −180 is broken there, not joined across the plot.
        let mut segment: Vec<(f64, f64)> = vec![];
        let mut segments = vec![];
        for (f, &p) in b.freqs.iter().zip(&l.phase_deg) {
            if segment.last().is_some_and(|&(_, q): &(f64, f64)| (p - q).abs() > 180.0) {
                segments.push(std::mem::take(&mut segment));
            }
            segment.push((*f, p));
        }
        segments.push(segment);
        for (i, s) in segments.into_iter().enumerate() {
            let series = chart.draw_series(LineSeries::new(s, color.stroke_width(2))).map_err(err)?;
            if i == 0 {
                series
                    .label(l.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
            }
        }
    }
    let lx = (f1 / f0).log10();
    let pts = b
        .lines
        .iter()
        .flat_map(|l| b.freqs.iter().zip(&l.phase_deg).map(|(f, p)| ((f / f0).log10() / lx, (p + 180.0) / 360.0)));
    house_legend_at(&mut chart, emptiest_corner(pts)).map_err(err)?;
    Ok(())
}
