//! # jounce-figures — the seed paper's figures, study plots and log-log diagrams
//!
//! A [`Figure`] is data first: the columns it plots (each remembering the channel and
//! scale it came from, or how it was derived), and panels of series that point into
//! those columns. [`figure`] builds Figs. 3–11 of the seed paper for any model and
//! any recorded [`Trace`](jounce_solvers::Trace); the figures discover the model's
//! corners, sides and coordinates from its channel and element names, so the quarter,
//! bicycle and full car go through the same code (the full car adds roll panels and
//! one panel per corner or side). [`render_svg`] and [`render_png`] draw a figure with
//! plotters; [`Figure::csv`] writes the data behind it; the CLI's report puts the case,
//! the validation table, the solver statistics and every figure into one
//! self-contained HTML file. [`LogLog`] draws the work-precision diagrams;
//! [`study`] a study's trade-off, carpet and main-effect plots.
//!
//! Rendering text in a PNG needs a font: DejaVu Sans is embedded
//! (`assets/DejaVuSans.ttf`, free licence in `assets/DejaVuSans-LICENSE.txt`) so the
//! figures look the same on every machine and nothing is looked up at run time.

mod bode;
mod figure;
mod loglog;
mod render;
pub mod study;

pub use bode::{Bode, BodeLine};
pub use figure::{applies, figure, Column, Curve, Figure, FigureError, Panel, Series, Source, Style, NUMBERS};
pub use loglog::{LogLog, LOGLOG_SIZE};
pub use render::{render_png, render_svg};
