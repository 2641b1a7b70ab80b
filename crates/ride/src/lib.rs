//! # jounce-ride — how a ride is judged
//!
//! [`weighting`]: the ISO 2631-1 frequency weightings (Wk vertical, Wd horizontal, We
//! rotational, Wf motion sickness) as the standard defines them — products of
//! band-limiting, acceleration–velocity transition and upward-step filters — and
//! applied to a sampled signal. [`metrics`]: the weighted r.m.s., the vibration dose
//! value (VDV), the maximum transient vibration value (MTVV, the largest 1-s running
//! r.m.s.) and the crest factor of a weighted signal. [`run`]: the metrics of a run —
//! comfort at seats on the body, road holding per tire, working space per strut.
//! [`catalog`]: the one table of the metrics' names, units and meanings.
//! [`health`]: ISO 2631-1 Annex B's health guidance caution zone for a daily exposure.
//! [`spectral`]: the same metrics predicted in the frequency domain from the linearised
//! model and the road's PSD, what most ride papers compute.

pub mod catalog;
pub mod health;
pub mod metrics;
pub mod run;
pub mod spectral;
pub mod weighting;

pub use metrics::{crest_factor, mtvv, rms, vdv};

/// The revision of how the metrics are computed from a run, carried in a study's
/// identity so that results of an older computation are not resumed or merged with
/// new rows: 1 weighted the window after `skip` alone; 2 weights the whole run and
/// measures the window (ISO 2631-1 as written: the filter's start-up transient is
/// spent before the window). Bump it whenever a metric's value for the same run changes.
pub const METRICS_REVISION: u32 = 2;
pub use catalog::{Metric, METRICS};
pub use run::{
    ride_metrics, ChannelStats, RideAccumulator, RideError, RideMetrics, RotationMetrics, Seat, SeatMetrics,
    StrutMetrics, TireMetrics,
};
pub use weighting::{Weighs, Weighting};
