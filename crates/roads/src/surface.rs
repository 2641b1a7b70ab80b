//! A road as a surface: the height under a wheel track, by the track's lateral offset.
//!
//! A car's tires run on lines of one surface. Every road jounce reads or makes is a
//! [`Surface`], and a track is a surface's profile along the line at `v` \[m\] (positive
//! left of the surface's reference line): a profile that is the same across the road
//! (the analytic profiles, a road file's column), an ISO 8608 random surface (isotropic:
//! two lines are coherent by `u·K₁(u)` at their distance), or an ASAM OpenCRG grid.
//! The core sees only the profiles ([`jounce_mbd::Profile`]); where the tracks come from
//! is said once, here.

use jounce_mbd::{road::Sampled, ParamError, Profile};

use crate::crg::Crg;
use crate::Iso8608;

/// A road surface.
#[derive(Clone, Debug)]
pub enum Surface {
    /// The same profile under every line: an analytic profile, a road file's column.
    Uniform(Profile),
    /// An ISO 8608 random surface whose generated road lies along the line `v0` \[m\];
    /// the line at distance `b` from it is its parallel track
    /// ([`Iso8608::parallel_tracks`]), coherent with it as an isotropic surface's.
    Iso8608 {
        /// The generator (its seed fixes the surface).
        road: Iso8608,
        /// Lateral offset \[m\] of the generated road's line.
        v0: f64,
    },
    /// An OpenCRG surface: its elevation along any line (its border modes beyond the
    /// grid).
    Crg(Crg),
}

impl Surface {
    /// What kind of surface, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Surface::Uniform(_) => "uniform",
            Surface::Iso8608 { .. } => "iso8608",
            Surface::Crg(_) => "crg",
        }
    }

    /// The profile along the line at lateral offset `v` \[m\]. An ISO 8608 surface
    /// knows its own line and the lines beside it; an OpenCRG surface every line within
    /// its grid and past its border as its modes say.
    pub fn track(&self, v: f64) -> Result<Profile, ParamError> {
        if !v.is_finite() {
            return Err(ParamError::new("v", v, "must be a finite lateral offset [m]"));
        }
        Ok(match self {
            Surface::Uniform(p) => p.clone(),
            Surface::Iso8608 { road, v0 } => {
                let b = (v - v0).abs();
                if b == 0.0 {
                    Profile::Sampled(road.profile()?)
                } else {
                    let (_, beside) = road.parallel_tracks(b)?;
                    Profile::Sampled(Sampled::new(road.stations(beside.len()), beside)?)
                }
            }
            Surface::Crg(c) => Profile::Sampled(c.track(v)?),
        })
    }
}
