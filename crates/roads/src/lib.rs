//! # jounce-roads — roads beyond the analytic profiles
//!
//! Everything here becomes one profile type of the core, [`jounce_mbd::road::Sampled`]
//! (heights on a station grid, a C² spline between them): ISO 8608 random roads
//! generated from a class's PSD ([`iso8608`]), road files read and written as CSV
//! ([`file`](mod@file)), the tire's enveloping of them ([`envelope`](mod@envelope)), and Welch's PSD
//! estimate that checks them ([`spectrum`]). The core
//! depends on none of it (no FFT, no CSV in `jounce-mbd`).

pub mod crg;
pub mod envelope;
pub mod file;
pub mod iso8608;
pub mod spectrum;
pub mod surface;

pub use file::RoadFileError;
pub use iso8608::{Amplitudes, Iso8608, RoadClass};
pub use surface::Surface;
