//! Roads: the profiles a config names (`ProfileSpec`) and the two tracks (`RoadSpec`).

use super::*;

/// The road: one profile per track.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Left track.
    pub left: ProfileSpec,
    /// Right track; the left one when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<ProfileSpec>,
}

/// A road profile.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProfileSpec {
    /// Flat (a table with only `type`: `{ type = "flat" }`).
    Flat {},
    /// A sine from `start` on; give `frequency` [Hz at the vehicle speed] or `wavelength` \[m\].
    Sine {
        /// \[m\]
        amplitude: f64,
        /// \[Hz\]
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
        /// \[m\]
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wavelength: Option<f64>,
        /// \[m\], default 0.
        #[serde(default)]
        start: f64,
    },
    /// A raised-cosine bump.
    Bump {
        /// \[m\]
        height: f64,
        /// \[m\]
        length: f64,
        /// \[m\]
        start: f64,
    },
    /// A cubic ramp.
    SmoothStep {
        /// \[m\]
        height: f64,
        /// \[m\]
        length: f64,
        /// \[m\]
        start: f64,
    },
    /// Heights read from a road file (CSV: `station [m]` and one height column per track,
    /// see `jounce_roads::file`), interpolated by a C² spline; a relative `path` is taken
    /// from the config file's folder.
    File {
        /// The file.
        path: String,
        /// The height column; may be left out when the file has only one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        column: Option<String>,
        /// Tire footprint \[m\]: the contacts read the road through a moving average
        /// this long (enveloping); a point contact when left out.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        footprint: Option<f64>,
    },
    /// A wheel track on an ASAM OpenCRG road surface (`jounce_roads::crg`): the line at
    /// `v` across the reference line, its station the distance along it from the
    /// surface's first cross section; a relative `path` is taken from the config file's
    /// folder.
    Crg {
        /// The `.crg` file (text LRFI/LDFI or binary KRBI/KDBI).
        path: String,
        /// Lateral offset of the track from the reference line, positive left \[m\].
        v: f64,
        /// Tire footprint \[m\] (enveloping, as for a road file).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        footprint: Option<f64>,
    },
    /// An ISO 8608 random road (`jounce_roads::iso8608`): give `class` (A–H) or `gd_n0`.
    Iso8608 {
        /// Road class, `"A"` to `"H"`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        class: Option<String>,
        /// Gd(n0) at n0 = 0.1 cycles/m \[m³\], instead of a class.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gd_n0: Option<f64>,
        /// Waviness \[-\], default 2.
        #[serde(default = "default_waviness")]
        waviness: f64,
        /// Lowest spatial frequency \[cycles/m\], default 0.011.
        #[serde(default = "default_n_min")]
        n_min: f64,
        /// Highest spatial frequency \[cycles/m\], default 2.83.
        #[serde(default = "default_n_max")]
        n_max: f64,
        /// Length \[m\].
        length: f64,
        /// Station spacing \[m\], default 0.05.
        #[serde(default = "default_spacing")]
        spacing: f64,
        /// Station of the first sample \[m\], default 0.
        #[serde(default)]
        start: f64,
        /// Seed of the random phases (the same road for the same seed).
        seed: u64,
        /// `"deterministic"` (default: each harmonic at the PSD's amplitude) or `"random"`
        /// (complex Gaussian per harmonic, as a real random surface): see
        /// `jounce_roads::Amplitudes`.
        #[serde(default, skip_serializing_if = "is_deterministic")]
        amplitudes: jounce_roads::Amplitudes,
        /// Tire footprint \[m\] (enveloping, as for a road file).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        footprint: Option<f64>,
    },
    /// As `road.right` only: the track beside an `iso8608` `road.left` on the same
    /// isotropic road surface, coherent with it by `γ(n) = u·K₁(u)`, `u = 2π·n·track_width`
    /// (`jounce_roads::iso8608::isotropic_coherence`). (Identical tracks: leave `right`
    /// out; independent ones: a second `iso8608` with another seed.)
    Iso8608Parallel {
        /// Distance between the tracks \[m\]; the car's front track width when left out.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        track_width: Option<f64>,
    },
}

/// `road` through a footprint's moving average, if one is given.
/// A generated road's track (`width`: the parallel track at that width), made once per
/// thread and reused while it is among the last few asked for. Generating is a pure
/// function of the road's parameters (seeded), so the reuse changes no bit; it spares
/// a study's designs, which share their road, an FFT of the whole road each (an eighth
/// of a 20-s full-car ride design).
pub(super) fn generated(
    road: &jounce_roads::Iso8608,
    width: Option<f64>,
    make: impl FnOnce() -> Result<jounce_mbd::road::Sampled, ConfigError>,
) -> Result<jounce_mbd::road::Sampled, ConfigError> {
    type Key = (jounce_roads::Iso8608, Option<u64>);
    thread_local! {
        static MADE: std::cell::RefCell<Vec<(Key, jounce_mbd::road::Sampled)>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let key = (road.clone(), width.map(f64::to_bits));
    if let Some(hit) = MADE.with(|m| m.borrow().iter().find(|(k, _)| *k == key).map(|(_, s)| s.clone())) {
        return Ok(hit);
    }
    let made = make()?;
    MADE.with(|m| {
        let mut m = m.borrow_mut();
        if m.len() >= 4 {
            m.remove(0);
        }
        m.push((key, made.clone()));
    });
    Ok(made)
}

pub(super) fn enveloped(
    road: jounce_mbd::road::Sampled,
    footprint: Option<f64>,
    key: &str,
) -> Result<jounce_mbd::road::Sampled, ConfigError> {
    match footprint {
        Some(f) => jounce_roads::envelope::envelope(&road, f).map_err(|e| ConfigError::at(key, e)),
        None => Ok(road),
    }
}

pub(super) fn is_deterministic(a: &jounce_roads::Amplitudes) -> bool {
    *a == jounce_roads::Amplitudes::Deterministic
}

pub(super) fn default_waviness() -> f64 {
    2.0
}

pub(super) fn default_n_min() -> f64 {
    jounce_roads::iso8608::N_MIN
}

pub(super) fn default_n_max() -> f64 {
    jounce_roads::iso8608::N_MAX
}

pub(super) fn default_spacing() -> f64 {
    0.05
}

impl ProfileSpec {
    /// The profile at vehicle speed `speed` [m/s].
    pub fn to_profile(&self, speed: f64, key: &str) -> Result<Profile, ConfigError> {
        let at = |e| ConfigError::at(key, e);
        let p = match *self {
            ProfileSpec::Flat {} => Profile::Flat,
            ProfileSpec::Sine { amplitude, frequency, wavelength, start } => match (frequency, wavelength) {
                (Some(f), None) => {
                    chk(key, positive("frequency", f, "Hz"))?;
                    if speed <= 0.0 {
                        return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                            format!("{key}.frequency"),
                            f.to_string(),
                            "a frequency needs a positive speed_kmh; give `wavelength` instead",
                        )));
                    }
                    Profile::sine_at_speed(amplitude, f, speed, start).map_err(at)?
                }
                (None, Some(w)) => Profile::Sine { amplitude, wavelength: w, start },
                _ => {
                    return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.frequency"),
                        match (frequency, wavelength) {
                            (None, None) => "neither given".to_string(),
                            (Some(f), Some(w)) => format!("{f} Hz and wavelength = {w} m"),
                            _ => unreachable!("the other arms take one of them"),
                        },
                        "give exactly one of `frequency` [Hz] and `wavelength` [m]",
                    )))
                }
            },
            ProfileSpec::Bump { height, length, start } => Profile::Bump { height, length, start },
            ProfileSpec::SmoothStep { height, length, start } => Profile::SmoothStep { height, length, start },
            ProfileSpec::File { ref path, ref column, footprint } => {
                let road = jounce_roads::file::read(std::path::Path::new(path), column.as_deref()).map_err(|e| {
                    ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.path"),
                        path.clone(),
                        e.to_string(),
                    ))
                })?;
                Profile::Sampled(enveloped(road, footprint, key)?)
            }
            ProfileSpec::Crg { ref path, v, footprint } => {
                if !v.is_finite() {
                    return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.v"),
                        v,
                        "must be a finite lateral offset [m]",
                    )));
                }
                let crg = jounce_roads::crg::read(std::path::Path::new(path)).map_err(|e| {
                    ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.path"),
                        path.clone(),
                        e.to_string(),
                    ))
                })?;
                let track = crg.track(v).map_err(|e| {
                    ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.v"),
                        v,
                        format!("{path}: {}", e.reason),
                    ))
                })?;
                Profile::Sampled(enveloped(track, footprint, key)?)
            }
            ProfileSpec::Iso8608Parallel { .. } => {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("{key}.type"),
                    "iso8608_parallel",
                    "only road.right can be the track beside an iso8608 road.left",
                )))
            }
            ProfileSpec::Iso8608 { footprint, .. } => {
                let road = self.iso8608(key)?;
                Profile::Sampled(enveloped(generated(&road, None, || road.profile().map_err(at))?, footprint, key)?)
            }
        };
        p.validate().map_err(at)?;
        Ok(p)
    }

    /// The generator of an `iso8608` profile (`key` prefixes error keys); panics for
    /// another kind of profile (ask [`ProfileSpec::is_iso8608`]).
    pub fn iso8608(&self, key: &str) -> Result<jounce_roads::Iso8608, ConfigError> {
        let p = match *self {
            ProfileSpec::Iso8608 {
                ref class,
                gd_n0,
                waviness,
                n_min,
                n_max,
                length,
                spacing,
                start,
                seed,
                amplitudes,
                ..
            } => {
                let gd_n0 = match (class, gd_n0) {
                    (Some(c), None) => jounce_roads::RoadClass::from_letter(c)
                        .ok_or_else(|| {
                            ConfigError::Invalid(jounce_mbd::ParamError::new(
                                format!("{key}.class"),
                                c.clone(),
                                "must be one of the ISO 8608 classes A, B, C, D, E, F, G, H",
                            ))
                        })?
                        .gd_n0(),
                    (None, Some(g)) => g,
                    _ => {
                        return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                            format!("{key}.class"),
                            match (class, gd_n0) {
                                (Some(c), Some(g)) => format!("class = \"{c}\" and gd_n0 = {g}"),
                                _ => "neither".to_string(),
                            },
                            "give exactly one of `class` (A–H) and `gd_n0` [m^3]",
                        )))
                    }
                };
                jounce_roads::Iso8608 { gd_n0, waviness, n_min, n_max, length, spacing, start, seed, amplitudes }
            }
            _ => unreachable!("called on iso8608 profiles only"),
        };
        p.validate().map_err(|e| ConfigError::at(key, e))?;
        Ok(p)
    }
}

impl ProfileSpec {
    /// An ISO 8608 road of `class` (`"A"`–`"H"`) with the config's defaults — waviness
    /// 2, band 0.011–2.83 cycles/m, 5 cm spacing from station 0, deterministic
    /// amplitudes, no footprint — as `{ type = "iso8608", class, length, seed }` reads.
    pub fn iso8608_class(class: &str, length: f64, seed: u64) -> ProfileSpec {
        ProfileSpec::Iso8608 {
            class: Some(class.into()),
            gd_n0: None,
            waviness: default_waviness(),
            n_min: default_n_min(),
            n_max: default_n_max(),
            length,
            spacing: default_spacing(),
            start: 0.0,
            seed,
            amplitudes: Default::default(),
            footprint: None,
        }
    }

    /// Whether this is an ISO 8608 random road.
    pub fn is_iso8608(&self) -> bool {
        matches!(self, ProfileSpec::Iso8608 { .. })
    }
}

impl RoadSpec {
    /// The right track's profile, where it differs from the left one (`None`: the same
    /// road under both tracks); `track_width` \[m\] is the default distance of an
    /// `iso8608_parallel` track.
    pub fn right_profile(&self, speed: f64, track_width: f64) -> Result<Option<Profile>, ConfigError> {
        let Some(r) = &self.right else { return Ok(None) };
        if *r == self.left {
            return Ok(None);
        }
        if let ProfileSpec::Iso8608Parallel { track_width: w } = r {
            if !matches!(self.left, ProfileSpec::Iso8608 { .. }) {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    "road.right.type",
                    "iso8608_parallel",
                    "needs an iso8608 road.left to stand beside",
                )));
            }
            let road = self.left.iso8608("road.left")?;
            let width = w.unwrap_or(track_width);
            let right = generated(&road, Some(width), || {
                let (_, right) = road.parallel_tracks(width).map_err(|e| ConfigError::at("road.right", e))?;
                let stations = road.stations(right.len());
                jounce_mbd::road::Sampled::new(stations, right).map_err(|e| ConfigError::at("road.right", e))
            })?;
            // The left track's tires read this one too.
            let footprint = match self.left {
                ProfileSpec::Iso8608 { footprint, .. } => footprint,
                _ => None,
            };
            return Ok(Some(Profile::Sampled(enveloped(right, footprint, "road.right")?)));
        }
        Ok(Some(r.to_profile(speed, "road.right")?))
    }
}
