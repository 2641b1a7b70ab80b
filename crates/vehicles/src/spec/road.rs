//! Roads: the profiles a config names (`ProfileSpec`), each a surface
//! ([`jounce_roads::Surface`]), and the two tracks on them (`RoadSpec`).

use super::*;
use jounce_roads::Surface;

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

/// A track read or generated from a surface (an ISO 8608 road, a road file, an OpenCRG
/// grid), made once per thread and reused while it is among the last few asked for,
/// whatever kind of surface it comes from. Making one is a pure function of `key` (the
/// profile as the config gives it, the speed, the line; a file's length and
/// modification time), so the reuse changes no bit; it spares a study's designs, which
/// share their road, an FFT of the whole road (an eighth of a 20-s full-car ride design)
/// or the parse of a 1.4-MB OpenCRG file each.
fn cached(key: String, make: impl FnOnce() -> Result<Profile, ConfigError>) -> Result<Profile, ConfigError> {
    thread_local! {
        static MADE: std::cell::RefCell<Vec<(String, Profile)>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    if let Some(hit) = MADE.with(|m| m.borrow().iter().find(|(k, _)| *k == key).map(|(_, p)| p.clone())) {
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

/// `road` through a footprint's moving average, if one is given.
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
    /// The surface this profile names (`key` prefixes error keys) and the line its track
    /// runs on: an OpenCRG track's own `v`, else `v` \[m\] (the side of the car the
    /// config puts it under). An analytic profile or a road file's column is the same
    /// across the road; an ISO 8608 road is the surface whose generated road runs along
    /// that line.
    pub fn surface(&self, speed: f64, key: &str, v: f64) -> Result<(Surface, f64), ConfigError> {
        let at = |e| ConfigError::at(key, e);
        let uniform = |p: Profile| -> Result<(Surface, f64), ConfigError> {
            p.validate().map_err(at)?;
            Ok((Surface::Uniform(p), v))
        };
        match *self {
            ProfileSpec::Flat {} => uniform(Profile::Flat),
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
                    uniform(Profile::sine_at_speed(amplitude, f, speed, start).map_err(at)?)
                }
                (None, Some(w)) => uniform(Profile::Sine { amplitude, wavelength: w, start }),
                _ => Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("{key}.frequency"),
                    match (frequency, wavelength) {
                        (None, None) => "neither given".to_string(),
                        (Some(f), Some(w)) => format!("{f} Hz and wavelength = {w} m"),
                        _ => unreachable!("the other arms take one of them"),
                    },
                    "give exactly one of `frequency` [Hz] and `wavelength` [m]",
                ))),
            },
            ProfileSpec::Bump { height, length, start } => uniform(Profile::Bump { height, length, start }),
            ProfileSpec::SmoothStep { height, length, start } => uniform(Profile::SmoothStep { height, length, start }),
            ProfileSpec::File { ref path, ref column, .. } => {
                let road = jounce_roads::file::read(std::path::Path::new(path), column.as_deref()).map_err(|e| {
                    ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.path"),
                        path.clone(),
                        e.to_string(),
                    ))
                })?;
                uniform(Profile::Sampled(road))
            }
            ProfileSpec::Crg { ref path, v: line, .. } => {
                if !line.is_finite() {
                    return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                        format!("{key}.v"),
                        line,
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
                Ok((Surface::Crg(crg), line))
            }
            ProfileSpec::Iso8608Parallel { .. } => Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{key}.type"),
                "iso8608_parallel",
                "only road.right can be the track beside an iso8608 road.left",
            ))),
            ProfileSpec::Iso8608 { .. } => Ok((Surface::Iso8608 { road: self.iso8608(key)?, v0: v }, v)),
        }
    }

    /// Tire footprint \[m\] of a sampled road's contacts (enveloping), if the profile gives one.
    fn footprint(&self) -> Option<f64> {
        match *self {
            ProfileSpec::File { footprint, .. }
            | ProfileSpec::Crg { footprint, .. }
            | ProfileSpec::Iso8608 { footprint, .. } => footprint,
            _ => None,
        }
    }

    /// The track along the line at `line` \[m\] (its own line where `None`) of the surface
    /// this profile names, its side's line being `v`, enveloped by `footprint`; made once
    /// per thread ([`cached`]).
    fn track(
        &self,
        speed: f64,
        key: &str,
        v: f64,
        line: Option<f64>,
        footprint: Option<f64>,
    ) -> Result<Profile, ConfigError> {
        let make = || {
            let (surface, own) = self.surface(speed, key, v)?;
            let line = line.unwrap_or(own);
            let p = surface.track(line).map_err(|e| match (&surface, self) {
                (jounce_roads::Surface::Crg(_), ProfileSpec::Crg { path, .. }) => ConfigError::Invalid(
                    jounce_mbd::ParamError::new(format!("{key}.v"), line, format!("{path}: {}", e.reason)),
                ),
                _ => ConfigError::at(key, e),
            })?;
            let p = match p {
                Profile::Sampled(s) => Profile::Sampled(enveloped(s, footprint, key)?),
                other => other,
            };
            p.validate().map_err(|e| ConfigError::at(key, e))?;
            Ok(p)
        };
        // A file's identity is its path, length and modification time.
        let stamp = match self {
            ProfileSpec::File { path, .. } | ProfileSpec::Crg { path, .. } => {
                match std::fs::metadata(path).and_then(|m| Ok((m.len(), m.modified()?))) {
                    Ok(s) => format!("{s:?}"),
                    Err(_) => return make(),
                }
            }
            ProfileSpec::Iso8608 { .. } => String::new(),
            _ => return make(),
        };
        let key_of =
            format!("{self:?}|{}|{}|{:?}|{footprint:?}|{stamp}", speed.to_bits(), v.to_bits(), line.map(f64::to_bits));
        cached(key_of, make)
    }

    /// The profile at vehicle speed `speed` [m/s]: the track along its own line (an
    /// OpenCRG track's `v`; the line at 0 of any other surface).
    pub fn to_profile(&self, speed: f64, key: &str) -> Result<Profile, ConfigError> {
        self.track(speed, key, 0.0, None, self.footprint())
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
    /// The profiles under the left and the right wheels, a car's tracks `track_width` \[m\]
    /// apart: each the track of its surface along its line (the left at `+track_width/2`,
    /// the right at `−track_width/2`, an OpenCRG track at its own `v`). The right is
    /// `None` where it is the left's road (left out, or the same profile); an
    /// `iso8608_parallel` right track is the left's surface along the right's line (its
    /// `track_width` from the left's), read with the left's footprint.
    pub fn tracks(&self, speed: f64, track_width: f64) -> Result<(Profile, Option<Profile>), ConfigError> {
        let half = 0.5 * track_width;
        let left = self.left.track(speed, "road.left", half, None, self.left.footprint())?;
        let right = match &self.right {
            None => None,
            Some(r) if *r == self.left => None,
            Some(ProfileSpec::Iso8608Parallel { track_width: w }) => {
                if !matches!(self.left, ProfileSpec::Iso8608 { .. }) {
                    return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                        "road.right.type",
                        "iso8608_parallel",
                        "needs an iso8608 road.left to stand beside",
                    )));
                }
                let line = half - w.unwrap_or(track_width);
                Some(self.left.track(speed, "road.right", half, Some(line), self.left.footprint())?)
            }
            Some(r) => Some(r.track(speed, "road.right", -half, None, r.footprint())?),
        };
        Ok((left, right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file_road(path: &std::path::Path, top: f64) {
        let stations: Vec<f64> = (0..200).map(|i| i as f64 * 0.5).collect();
        let heights: Vec<f64> = stations.iter().map(|x| top * (x / 10.0).sin()).collect();
        let mut bytes = vec![];
        jounce_roads::file::write(&mut bytes, &stations, &[("z", &heights)]).unwrap();
        std::fs::write(path, bytes).unwrap();
    }

    fn peak(p: &Profile) -> f64 {
        match p {
            Profile::Sampled(s) => s.heights().iter().fold(0.0, |m: f64, h| m.max(h.abs())),
            _ => panic!("a sampled road"),
        }
    }

    #[test]
    fn a_cached_track_is_read_again_when_its_file_changes() {
        // The cache keys a file's track on its length and modification time too: a file
        // rewritten (here 2 cm → 4.5 cm, one more digit per height: another length) is
        // read again, not served from the cache.
        let path = std::env::temp_dir().join(format!("jounce-cache-{}.csv", std::process::id()));
        let spec = ProfileSpec::File { path: path.display().to_string(), column: None, footprint: None };
        file_road(&path, 0.02);
        let first = spec.to_profile(10.0, "road.left").unwrap();
        assert!((peak(&first) - 0.02).abs() < 1e-4);
        // Negative control: asked again, the same track (from the cache or not, the same bits).
        assert_eq!(format!("{:?}", spec.to_profile(10.0, "road.left").unwrap()), format!("{first:?}"));
        file_road(&path, 0.045);
        let second = spec.to_profile(10.0, "road.left").unwrap();
        assert!((peak(&second) - 0.045).abs() < 1e-4, "the rewritten file: peak {}", peak(&second));
        let _ = std::fs::remove_file(&path);
    }
}
