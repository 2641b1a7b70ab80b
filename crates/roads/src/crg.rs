//! ASAM OpenCRG road surfaces: the elevation grid of a `.crg` file over its reference
//! line, read (the four data formats: LRFI and LDFI text, KRBI and KDBI binary) and
//! evaluated as the OpenCRG user manual defines it, and written (KDBI, or LDFI text).
//!
//! A CRG surface is a regular grid in road coordinates: `u` along the reference line
//! (evenly spaced from `REFERENCE_LINE_START_U` by `REFERENCE_LINE_INCREMENT`) and `v`
//! across it, positive left (`LONG_SECTION_V_RIGHT`…`LONG_SECTION_V_LEFT` by
//! `LONG_SECTION_V_INCREMENT`, or each long section's `at v = …` in its channel name).
//! The elevation at `(u, v)` is
//!
//! ```text
//! z(u, v) = grid(u, v) + z_ref(u) + bank(u) · clamp(v, v_min, v_max)
//! ```
//!
//! - `grid`: bilinear in the cell that holds `(u, v)`;
//! - `z_ref`: the reference line's height, linear between the cross sections: the slope
//!   channel (or the constant `REFERENCE_LINE_START_S`) integrated from
//!   `REFERENCE_LINE_START_Z` (`z_ref[i+1] = z_ref[i] + slope[i+1]·du`); with
//!   `REFERENCE_LINE_END_Z` too, integrated back from the end and blended forward so that
//!   both ends hold, as the manual's reference loader does;
//! - `bank`: the banking channel (or `REFERENCE_LINE_START_B`), linear between the cross
//!   sections, times `v` held inside the grid's width.
//!
//! **Outside the grid** each direction has a border mode (`$ROAD_CRG_OPTS`
//! `BORDER_MODE_U`/`_V`, default 2) and an offset (`BORDER_OFFSET_U`/`_V`, default 0):
//! 0 refuses (NaN), 1 gives the offset alone (zero), 2 keeps the border's value (plus the
//! offset), 3 repeats the grid, 4 reflects it (without the offset, as the OpenCRG C API
//! evaluates). The `u` border decides where both are crossed.
//!
//! **NaN cells** (a scan's ragged edges) are treated when the file is read, by
//! `$ROAD_CRG_MODS` `GRID_NAN_MODE` (default 2 — unless the file has a `$ROAD_CRG_MODS`
//! block, which replaces the defaults: then 0) and `GRID_NAN_OFFSET` (default 0): 0 keeps
//! them (an evaluation in such a cell is NaN), 1 sets them to the offset, 2 gives each the
//! nearest valid value on its right (lower `v`) in its cross section, or, for those at
//! the right edge, the first valid one on their left, plus the offset. The modifiers
//! `SCALE_Z_GRID`, `SCALE_SLOPE` and `SCALE_BANKING` scale the grid, slope and banking.
//!
//! **Placed in z.** The surface is then shifted so that its reference point — at
//! `REFPOINT_U` (or `REFPOINT_U_FRACTION` of the length, plus `REFPOINT_U_OFFSET`;
//! default: the first cross section) and `REFPOINT_V` (or the fraction of the width, plus
//! the offset; default 0) — lies at `REFPOINT_Z` (default 0). That is a default modifier:
//! a file without a `$ROAD_CRG_MODS` block has its reference line's start at z = 0 (a
//! scan's absolute heights come down to the road), and one with a block keeps its heights
//! unless the block names a reference point; `REFLINE_OFFSET_Z` adds a plain offset
//! instead.
//!
//! **Not read**, refused by name: file references (`$ROAD_CRG_FILE`), the smoothing
//! options (`BORDER_SMOOTH_UBEG`/`_UEND`) and the modifiers that stretch the grid or bend
//! the reference line (`SCALE_LENGTH`, `SCALE_WIDTH`, `SCALE_CURVATURE`). The reference
//! line's heading (`reference line phi`, x and y, `REFPOINT_X`/`_Y`/`_PHI`,
//! `REFLINE_OFFSET_X`/`_Y`/`_PHI`) places the road in the plane, which a
//! vertical-dynamics run does not need: a wheel track is a line of constant `v`, its
//! station the distance along the reference line.
//!
//! The ASAM reference implementation (the OpenCRG C API) holds the grid in single
//! precision; this reader keeps what the file holds in double, so its elevations differ
//! from the C API's by the grid's single-precision rounding (below 1e-7 of a value).
//!
//! Every refusal names the file, the line (where there is one) and the reason.

use std::path::Path;

use jounce_mbd::road::Sampled;
use jounce_mbd::ParamError;

/// A CRG file that cannot be used: the one parameter-error shape, read at the file and
/// line.
pub type CrgError = ParamError;

/// The largest CRG file read \[bytes\]: 1 GiB (some 250 million single-precision cells).
pub const FILE_LIMIT: u64 = 1 << 30;

/// What an evaluation outside the grid gives, in one direction (`BORDER_MODE_U`/`_V`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BorderMode {
    /// 0: refused (NaN).
    None,
    /// 1: the border offset alone.
    ExZero,
    /// 2: the value at the border (the default), plus the offset.
    ExKeep,
    /// 3: the grid repeated (no offset).
    Repeat,
    /// 4: the grid reflected at its borders (no offset).
    Reflect,
}

/// The data formats of the `#:` line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Text, 10-character fields, 8 per 80-character record; each row on new records.
    Lrfi,
    /// Text, 20-character fields, 4 per record.
    Ldfi,
    /// Binary big-endian `f32`, records filled one after another.
    Krbi,
    /// Binary big-endian `f64`.
    Kdbi,
}

impl Format {
    fn from_name(s: &str) -> Option<Format> {
        Some(match s {
            "LRFI" => Format::Lrfi,
            "LDFI" => Format::Ldfi,
            "KRBI" => Format::Krbi,
            "KDBI" => Format::Kdbi,
            _ => return None,
        })
    }
}

/// A CRG surface, read and checked: every evaluation is total.
#[derive(Clone, Debug, PartialEq)]
pub struct Crg {
    /// `u` of the first cross section \[m\].
    pub u_first: f64,
    /// Spacing of the cross sections \[m\].
    pub u_increment: f64,
    /// Number of cross sections (at least 2).
    pub nu: usize,
    /// The long sections' `v`, increasing (right to left) \[m\].
    pub v: Vec<f64>,
    /// The grid, `nu` rows of `v.len()` \[m\] (NaN where `GRID_NAN_MODE = 0` kept one).
    pub z: Vec<f64>,
    /// The reference line's height at each cross section \[m\].
    pub z_ref: Vec<f64>,
    /// The banking at each cross section \[m/m\].
    pub bank: Vec<f64>,
    /// Border modes and offsets \[m\], in `u` and in `v`.
    pub border_u: (BorderMode, f64),
    /// In `v`.
    pub border_v: (BorderMode, f64),
}

/// Reads a CRG file (a regular file within [`FILE_LIMIT`]).
pub fn read(path: &Path) -> Result<Crg, CrgError> {
    let name = path.display().to_string();
    let bytes = jounce_io::read_bytes(path, FILE_LIMIT, "an OpenCRG file")
        .map_err(|e| ParamError::new("path", &name, e.reason))?;
    parse(&bytes, &name)
}

#[derive(Default)]
struct Header {
    start_u: Option<f64>,
    end_u: Option<f64>,
    increment: Option<f64>,
    v_right: Option<f64>,
    v_left: Option<f64>,
    v_increment: Option<f64>,
    start_z: Option<f64>,
    end_z: Option<f64>,
    start_s: Option<f64>,
    start_b: Option<f64>,
    border: [(Option<f64>, Option<f64>); 2],
    mods_block: bool,
    nan_mode: Option<f64>,
    nan_offset: Option<f64>,
    scale: [Option<f64>; 3],
    /// REFPOINT_U, _U_FRACTION, _U_OFFSET, _V, _V_FRACTION, _V_OFFSET, _Z; and whether
    /// any reference-point modifier (those, or _X, _Y, _PHI) is given.
    refpoint: [Option<f64>; 7],
    refpoint_given: bool,
    refline_offset_z: Option<f64>,
}

/// What a `D:` channel holds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    /// A long section: its `v` when written `at v = …`.
    Section(Option<f64>),
    Slope,
    Bank,
    /// Read and not used (phi, x, y: the road's place in the plane).
    Ignored,
}

#[derive(Clone, Copy, PartialEq)]
enum Block {
    None,
    Comment,
    Road,
    Opts,
    Mods,
    Projection,
    Definition,
}

/// Parses a CRG file's bytes; `name` names it in errors.
pub fn parse(bytes: &[u8], name: &str) -> Result<Crg, CrgError> {
    let fail = |line: Option<u64>, key: &str, value: &str, reason: String| {
        ParamError::new(key, value, reason).read_at(name, line)
    };
    // The header is ISO-8859-1 text, lines up to the `$$$$` separator.
    let mut h = Header::default();
    let mut format = None;
    let mut channels: Vec<Channel> = vec![];
    let mut block = Block::None;
    let mut pos = 0;
    let mut line_no = 0u64;
    let data_start = loop {
        if pos >= bytes.len() {
            return Err(fail(None, "$$$$", "", "no data separator line (`$$$$…`): the file is truncated".into()));
        }
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| pos + i);
        line_no += 1;
        let raw: String = bytes[pos..end].iter().map(|&b| b as char).collect();
        pos = (end + 1).min(bytes.len());
        let text = raw.trim_end_matches('\r');
        let line = Some(line_no);
        if text.starts_with("$$$$") {
            break pos;
        }
        if text.starts_with('*') {
            continue;
        }
        if let Some(rest) = text.strip_prefix('$') {
            let word: String = rest.split(['!', ' ', '\t']).next().unwrap_or("").to_ascii_uppercase();
            block = match word.as_str() {
                "" => Block::None,
                "CT" => Block::Comment,
                "ROAD_CRG" => Block::Road,
                "ROAD_CRG_OPTS" => Block::Opts,
                "ROAD_CRG_MODS" => {
                    h.mods_block = true;
                    Block::Mods
                }
                "ROAD_CRG_MPRO" => Block::Projection,
                "KD_DEFINITION" => Block::Definition,
                "ROAD_CRG_FILE" => {
                    return Err(fail(
                        line,
                        "$ROAD_CRG_FILE",
                        text.trim(),
                        "file references are not read: give the file it refers to".into(),
                    ))
                }
                _ => return Err(fail(line, "block", text.trim(), "not an OpenCRG block".into())),
            };
            continue;
        }
        let content = match block {
            Block::Comment | Block::Projection => continue,
            _ => text.split('!').next().unwrap_or("").trim(),
        };
        if content.is_empty() {
            continue;
        }
        match block {
            Block::None => {
                return Err(fail(line, "line", content, "outside any block (a `$NAME` line starts one)".into()))
            }
            Block::Comment | Block::Projection => {}
            Block::Definition => {
                if let Some(f) = content.strip_prefix("#:") {
                    let f = f.trim().to_ascii_uppercase();
                    format = Some(Format::from_name(&f).ok_or_else(|| {
                        fail(line, "#:", &f, "not an OpenCRG data format (LRFI, LDFI, KRBI, KDBI)".into())
                    })?);
                } else if content.starts_with("U:") {
                    // The virtual u channel: in the header only.
                } else if let Some(def) = content.strip_prefix("D:") {
                    channels.push(channel(def).map_err(|reason| fail(line, "D:", def.trim(), reason))?);
                } else {
                    return Err(fail(line, "$KD_Definition", content, "not a `#:`, `U:` or `D:` line".into()));
                }
            }
            Block::Road | Block::Opts | Block::Mods => {
                let Some((key, value)) = content.split_once('=') else {
                    return Err(fail(line, "line", content, "not `KEYWORD = value`".into()));
                };
                let key = key.trim().to_ascii_uppercase();
                let text = value.trim();
                let v: f64 = text.parse().map_err(|_| fail(line, &key, text, "not a number".into()))?;
                if !v.is_finite() {
                    return Err(fail(line, &key, text, "must be a finite number".into()));
                }
                keyword(&mut h, block, &key, v).map_err(|reason| {
                    fail(line, &key, text, reason.unwrap_or_else(|| "not an OpenCRG keyword of this block".into()))
                })?;
            }
        }
    };
    let format = format.ok_or_else(|| fail(None, "#:", "", "the $KD_Definition block names no data format".into()))?;
    let sections = channels.iter().filter(|c| matches!(c, Channel::Section(_))).count();
    if sections < 2 {
        return Err(fail(None, "D:", &sections.to_string(), "at least two long sections are needed".into()));
    }
    let nc = channels.len();
    let values = data(&bytes[data_start..], format, nc, line_no, name)?;
    let expected = match (h.start_u, h.end_u, h.increment) {
        (_, _, None) => return Err(fail(None, "REFERENCE_LINE_INCREMENT", "", "missing".into())),
        (_, _, Some(inc)) if inc <= 0.0 => {
            return Err(fail(None, "REFERENCE_LINE_INCREMENT", &inc.to_string(), "must be positive".into()))
        }
        (s, Some(e), Some(inc)) => {
            let n = (e - s.unwrap_or(0.0)) / inc;
            if n < 0.5 || (n - n.round()).abs() > 1e-6 * n.max(1.0) {
                return Err(fail(
                    None,
                    "REFERENCE_LINE_END_U",
                    &e.to_string(),
                    format!("not a whole number of increments ({inc} m) past the start"),
                ));
            }
            Some(n.round() as usize + 1)
        }
        _ => None,
    };
    let rows_held = values.len() / nc;
    let nu = match expected {
        Some(n) if n > rows_held => {
            return Err(fail(
                None,
                "data",
                &format!("{rows_held} rows"),
                format!("the u range of the header needs {n} rows of {nc} channels: the data is truncated"),
            ))
        }
        Some(n) => {
            if values[n * nc..].iter().any(|v| !v.is_nan()) {
                return Err(fail(
                    None,
                    "data",
                    &format!("{rows_held} rows"),
                    format!(
                        "more rows than the header's u range holds ({n}), or a shifted binary block (what follows \
                         the last row is not NaN padding)"
                    ),
                ));
            }
            n
        }
        // Without an end, the data's whole rows; a binary file's last record is padded
        // with NaN, which is no row.
        None => {
            let mut n = rows_held;
            while n > 0 && values[(n - 1) * nc..n * nc].iter().all(|v| v.is_nan()) && format_pads(format) {
                n -= 1;
            }
            n
        }
    };
    if nu < 2 {
        return Err(fail(None, "data", &nu.to_string(), "at least two cross sections are needed".into()));
    }
    let inc = h.increment.expect("checked");
    // The v axis: explicit in the channels' names, or evenly spaced by the header.
    let explicit: Vec<Option<f64>> =
        channels.iter().filter_map(|c| if let Channel::Section(v) = c { Some(*v) } else { None }).collect();
    let v: Vec<f64> = if explicit.iter().all(Option::is_some) {
        explicit.iter().map(|v| v.expect("all some")).collect()
    } else if explicit.iter().all(Option::is_none) {
        let dv = h.v_increment.ok_or_else(|| {
            fail(None, "LONG_SECTION_V_INCREMENT", "", "missing: the long sections give no `at v = …`".into())
        })?;
        if dv <= 0.0 {
            return Err(fail(None, "LONG_SECTION_V_INCREMENT", &dv.to_string(), "must be positive".into()));
        }
        let width = (sections - 1) as f64 * dv;
        let right = match (h.v_right, h.v_left) {
            (Some(r), Some(l)) => {
                if ((l - r) - width).abs() > 1e-6 * width {
                    return Err(fail(
                        None,
                        "LONG_SECTION_V_LEFT",
                        &l.to_string(),
                        format!(
                            "{sections} long sections {dv} m apart span {width} m, not the {} m from \
                             LONG_SECTION_V_RIGHT = {r}",
                            l - r
                        ),
                    ));
                }
                r
            }
            (Some(r), None) => r,
            (None, Some(l)) => l - width,
            (None, None) => -0.5 * width,
        };
        (0..sections).map(|j| right + j as f64 * dv).collect()
    } else {
        return Err(fail(None, "D:", "", "either every long section gives `at v = …` or none does".into()));
    };
    if let Some(j) = (1..v.len()).find(|&j| v[j] <= v[j - 1]) {
        return Err(fail(
            None,
            "D:",
            &v[j].to_string(),
            format!("long sections must increase in v (after {})", v[j - 1]),
        ));
    }
    let nv = v.len();
    let (scale_z, scale_s, scale_b) = (h.scale[0].unwrap_or(1.0), h.scale[1].unwrap_or(1.0), h.scale[2].unwrap_or(1.0));
    let mut z = Vec::with_capacity(nu * nv);
    let (mut slope, mut bank) = (vec![], vec![]);
    for row in values.chunks_exact(nc).take(nu) {
        for (c, &x) in channels.iter().zip(row) {
            match c {
                Channel::Section(_) => z.push(x * scale_z),
                Channel::Slope => slope.push(x * scale_s),
                Channel::Bank => bank.push(x * scale_b),
                Channel::Ignored => {}
            }
        }
    }
    let nan_mode = match h.nan_mode {
        None if h.mods_block => 0,
        None => 2,
        Some(m) => m as i64,
    };
    treat_nans(&mut z, nv, nan_mode, h.nan_offset.unwrap_or(0.0));
    let finite = |what: &str, xs: &[f64]| match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(fail(None, what, "NaN", format!("at a cross section ({i}): the channel must be finite"))),
        None => Ok(()),
    };
    // The slope of a cross section is the step into it: the first one's is unused
    // (written `*unused*` in the manual's samples).
    finite("reference line slope", slope.get(1..).unwrap_or(&[]))?;
    finite("reference line banking", &bank)?;
    let slope_at = |i: usize| if slope.is_empty() { h.start_s.unwrap_or(0.0) * scale_s } else { slope[i] };
    let z0 = h.start_z.unwrap_or(0.0);
    let mut z_ref = vec![z0; nu];
    if !slope.is_empty() || h.start_s.is_some_and(|s| s != 0.0) {
        match h.end_z {
            None => {
                for i in 0..nu - 1 {
                    z_ref[i + 1] = z_ref[i] + slope_at(i + 1) * inc;
                }
            }
            Some(z1) => {
                // Back from the end, then forward, blended towards the backward values so
                // that both ends hold.
                z_ref[nu - 1] = z1;
                for i in (1..nu).rev() {
                    z_ref[i - 1] = z_ref[i] - slope_at(i) * inc;
                }
                z_ref[0] = z0;
                for i in 0..nu - 2 {
                    let w = i as f64 / (nu - 1) as f64;
                    z_ref[i + 1] = (1.0 - w) * (z_ref[i] + slope_at(i + 1) * inc) + w * z_ref[i + 1];
                }
            }
        }
    }
    let bank = if bank.is_empty() { vec![h.start_b.unwrap_or(0.0) * scale_b; nu] } else { bank };
    let mode = |m: Option<f64>, key: &str| -> Result<BorderMode, CrgError> {
        Ok(match m.map(|m| m as i64) {
            None | Some(2) => BorderMode::ExKeep,
            Some(0) => BorderMode::None,
            Some(1) => BorderMode::ExZero,
            Some(3) => BorderMode::Repeat,
            Some(4) => BorderMode::Reflect,
            Some(other) => return Err(fail(None, key, &other.to_string(), "must be 0, 1, 2, 3 or 4".into())),
        })
    };
    let border_u = (mode(h.border[0].0, "BORDER_MODE_U")?, h.border[0].1.unwrap_or(0.0));
    let border_v = (mode(h.border[1].0, "BORDER_MODE_V")?, h.border[1].1.unwrap_or(0.0));
    let mut crg =
        Crg { u_first: h.start_u.unwrap_or(0.0), u_increment: inc, nu, v, z, z_ref, bank, border_u, border_v };
    // The surface placed in z: by its reference point (by default — without a
    // $ROAD_CRG_MODS block — the reference line's start, brought to z = 0), or by a plain
    // REFLINE_OFFSET_Z.
    let shift = if !h.mods_block || h.refpoint_given {
        let [u_at, u_frac, u_off, v_at, v_frac, v_off, z_to] = h.refpoint;
        let u = match (u_at, u_frac) {
            (_, Some(f)) => crg.u_first + f * (crg.u_last() - crg.u_first) + u_off.unwrap_or(0.0),
            (Some(u), None) => u,
            (None, None) => crg.u_first,
        };
        let (v_lo, v_hi) = (crg.v[0], crg.v[crg.v.len() - 1]);
        let v = match (v_at, v_frac) {
            (_, Some(f)) => v_lo + f * (v_hi - v_lo) + v_off.unwrap_or(0.0),
            (Some(v), None) => v,
            (None, None) => 0.0,
        };
        let from = crg.elevation(u, v);
        if !from.is_finite() {
            return Err(fail(
                None,
                "REFPOINT",
                &format!("u = {u}, v = {v}"),
                "the reference point is not on the surface (a NaN cell, or beyond a border of mode 0)".into(),
            ));
        }
        z_to.unwrap_or(0.0) - from
    } else {
        h.refline_offset_z.unwrap_or(0.0)
    };
    if shift != 0.0 {
        crg.z_ref.iter_mut().for_each(|z| *z += shift);
    }
    Ok(crg)
}

/// Whether a format's last record is padded (with NaN) past the data.
fn format_pads(f: Format) -> bool {
    matches!(f, Format::Krbi | Format::Kdbi)
}

/// A `D:` line's channel, from its name (`long section 3`, `long section at v = -1.25`,
/// `reference line slope`…) and unit.
fn channel(def: &str) -> Result<Channel, String> {
    let mut parts = def.split(',');
    let name = parts.next().unwrap_or("").trim().to_ascii_lowercase();
    let unit = parts.next().map(|u| u.trim().to_ascii_lowercase()).unwrap_or_default();
    let want = |u: &str, c: Channel| {
        if unit == u {
            Ok(c)
        } else {
            Err(format!("the unit of `{name}` must be {u}, not `{unit}`"))
        }
    };
    if let Some(rest) = name.strip_prefix("long section") {
        let rest = rest.trim();
        if let Some(v) = rest.strip_prefix("at v").map(|r| r.trim_start().trim_start_matches('=').trim()) {
            let v: f64 = v.parse().map_err(|_| format!("`{v}` is not a v position [m]"))?;
            return want("m", Channel::Section(Some(v)));
        }
        return match rest.parse::<u64>() {
            Ok(_) => want("m", Channel::Section(None)),
            Err(_) => Err("a long section is `long section N` or `long section at v = …`".into()),
        };
    }
    match name.as_str() {
        "reference line slope" => want("m/m", Channel::Slope),
        "reference line banking" => want("m/m", Channel::Bank),
        "reference line phi" => want("rad", Channel::Ignored),
        "reference line x" | "reference line y" => want("m", Channel::Ignored),
        _ => Err(format!("`{name}` is not an OpenCRG channel")),
    }
}

/// A header keyword into `h`: `Err(None)` for a keyword this block does not have,
/// `Err(Some(reason))` for one that is refused.
fn keyword(h: &mut Header, block: Block, key: &str, v: f64) -> Result<(), Option<String>> {
    let unsupported = |what: &str| Err(Some(format!("{what} is not supported by jounce's reader")));
    let slot = match (block, key) {
        (Block::Road, "REFERENCE_LINE_START_U") => &mut h.start_u,
        (Block::Road, "REFERENCE_LINE_END_U") => &mut h.end_u,
        (Block::Road, "REFERENCE_LINE_INCREMENT") => &mut h.increment,
        (Block::Road, "LONG_SECTION_V_RIGHT") => &mut h.v_right,
        (Block::Road, "LONG_SECTION_V_LEFT") => &mut h.v_left,
        (Block::Road, "LONG_SECTION_V_INCREMENT") => &mut h.v_increment,
        (Block::Road, "REFERENCE_LINE_START_Z") => &mut h.start_z,
        (Block::Road, "REFERENCE_LINE_END_Z") => &mut h.end_z,
        (Block::Road, "REFERENCE_LINE_START_S") => &mut h.start_s,
        (Block::Road, "REFERENCE_LINE_START_B") => &mut h.start_b,
        // The road's place in the plane and on the globe, and the ends' slope and banking
        // (which the data or the start values define): read, not used.
        (Block::Road, k)
            if [
                "REFERENCE_LINE_START_X",
                "REFERENCE_LINE_START_Y",
                "REFERENCE_LINE_START_PHI",
                "REFERENCE_LINE_END_X",
                "REFERENCE_LINE_END_Y",
                "REFERENCE_LINE_END_PHI",
                "REFERENCE_LINE_END_S",
                "REFERENCE_LINE_END_B",
                "REFERENCE_LINE_OFFSET_X",
                "REFERENCE_LINE_OFFSET_Y",
                "REFERENCE_LINE_OFFSET_Z",
                "REFERENCE_LINE_OFFSET_PHI",
                "REFERENCE_LINE_START_LON",
                "REFERENCE_LINE_START_LAT",
                "REFERENCE_LINE_START_ALT",
                "REFERENCE_LINE_END_LON",
                "REFERENCE_LINE_END_LAT",
                "REFERENCE_LINE_END_ALT",
            ]
            .contains(&k) =>
        {
            return Ok(())
        }
        (Block::Opts, "BORDER_MODE_U") => &mut h.border[0].0,
        (Block::Opts, "BORDER_OFFSET_U") => &mut h.border[0].1,
        (Block::Opts, "BORDER_MODE_V") => &mut h.border[1].0,
        (Block::Opts, "BORDER_OFFSET_V") => &mut h.border[1].1,
        (Block::Opts, "BORDER_SMOOTH_UBEG" | "BORDER_SMOOTH_UEND") => return unsupported("smoothing at the u borders"),
        // Options of x-y queries, messages and checks: nothing a u-v evaluation reads.
        (Block::Opts, k) if ["REFLINE_", "WARN_", "LOG_", "CHECK_"].iter().any(|p| k.starts_with(p)) => return Ok(()),
        (Block::Mods, "GRID_NAN_MODE") => &mut h.nan_mode,
        (Block::Mods, "GRID_NAN_OFFSET") => &mut h.nan_offset,
        (Block::Mods, "SCALE_Z_GRID") => &mut h.scale[0],
        (Block::Mods, "SCALE_SLOPE") => &mut h.scale[1],
        (Block::Mods, "SCALE_BANKING") => &mut h.scale[2],
        (Block::Mods, "REFPOINT_U") => &mut h.refpoint[0],
        (Block::Mods, "REFPOINT_U_FRACTION") => &mut h.refpoint[1],
        (Block::Mods, "REFPOINT_U_OFFSET") => &mut h.refpoint[2],
        (Block::Mods, "REFPOINT_V") => &mut h.refpoint[3],
        (Block::Mods, "REFPOINT_V_FRACTION") => &mut h.refpoint[4],
        (Block::Mods, "REFPOINT_V_OFFSET") => &mut h.refpoint[5],
        (Block::Mods, "REFPOINT_Z") => &mut h.refpoint[6],
        (Block::Mods, "REFLINE_OFFSET_Z") => &mut h.refline_offset_z,
        // Where the road lies in the plane: nothing a u-v evaluation reads.
        (Block::Mods, "REFPOINT_X" | "REFPOINT_Y" | "REFPOINT_PHI") => {
            h.refpoint_given = true;
            return Ok(());
        }
        (
            Block::Mods,
            "REFLINE_OFFSET_X"
            | "REFLINE_OFFSET_Y"
            | "REFLINE_OFFSET_PHI"
            | "REFLINE_ROTCENTER_X"
            | "REFLINE_ROTCENTER_Y",
        ) => return Ok(()),
        (Block::Mods, "SCALE_LENGTH" | "SCALE_WIDTH" | "SCALE_CURVATURE") => {
            return unsupported("a modifier that stretches the grid or bends the reference line")
        }
        _ => return Err(None),
    };
    if key.starts_with("REFPOINT_") && key != "REFPOINT_U_OFFSET" && key != "REFPOINT_V_OFFSET" {
        h.refpoint_given = true;
    }
    if key.starts_with("GRID_NAN_MODE") && ![0.0, 1.0, 2.0].contains(&v) {
        return Err(Some("must be 0 (keep), 1 (set to the offset) or 2 (keep the last value)".into()));
    }
    *slot = Some(v);
    Ok(())
}

/// The data block's values in order (row after row of `nc` channels).
fn data(bytes: &[u8], format: Format, nc: usize, header_lines: u64, name: &str) -> Result<Vec<f64>, CrgError> {
    match format {
        Format::Krbi => {
            Ok(bytes.chunks_exact(4).map(|b| f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64).collect())
        }
        Format::Kdbi => Ok(bytes.chunks_exact(8).map(|b| f64::from_be_bytes(b.try_into().expect("8 bytes"))).collect()),
        Format::Lrfi | Format::Ldfi => {
            let (width, per) = if format == Format::Lrfi { (10, 8) } else { (20, 4) };
            let records_per_row = nc.div_ceil(per);
            let mut out = Vec::new();
            let mut k = 0; // record within the row
            let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
            let last = lines.iter().rposition(|l| !l.iter().all(u8::is_ascii_whitespace));
            for (i, raw) in lines.iter().enumerate() {
                let line = header_lines + 1 + i as u64;
                let text: String = raw.iter().map(|&b| b as char).collect();
                let text = text.trim_end_matches('\r');
                if text.trim().is_empty() {
                    continue;
                }
                let want = if k + 1 == records_per_row { nc - per * k } else { per };
                let chars: Vec<char> = text.chars().collect();
                let fields: Vec<String> = chars
                    .chunks(width)
                    .map(|c| c.iter().collect::<String>())
                    .filter(|s| !s.trim().is_empty())
                    .collect();
                if fields.len() != want {
                    let end = if Some(i) == last && fields.len() < want {
                        ": the file ends inside a row, it is truncated"
                    } else {
                        ""
                    };
                    return Err(ParamError::new(
                        "data",
                        text.trim(),
                        format!(
                            "{} values in this record, the row of {nc} channels needs {want} here ({width}-character \
                             fields, {per} a record){end}",
                            fields.len()
                        ),
                    )
                    .read_at(name, Some(line)));
                }
                for f in fields {
                    let f = f.trim();
                    if f.starts_with('*') {
                        out.push(f64::NAN);
                    } else {
                        let v: f64 = f.parse().map_err(|_| {
                            ParamError::new("data", f, "not a number (NaN is written `*…`)").read_at(name, Some(line))
                        })?;
                        out.push(v);
                    }
                }
                k = (k + 1) % records_per_row;
            }
            if k != 0 {
                return Err(
                    ParamError::new("data", "", "the last row is cut short: the file is truncated").read_at(name, None)
                );
            }
            Ok(out)
        }
    }
}

/// `GRID_NAN_MODE` on the grid: `nv` cells a row.
fn treat_nans(z: &mut [f64], nv: usize, mode: i64, offset: f64) {
    if mode == 0 {
        return;
    }
    for row in z.chunks_exact_mut(nv) {
        if mode == 1 {
            row.iter_mut().filter(|x| x.is_nan()).for_each(|x| *x = offset);
            continue;
        }
        // Mode 2: the nearest valid value on the right (lower v); the first valid one
        // for the cells right of it. A row without one stays NaN.
        let Some(first) = row.iter().position(|x| !x.is_nan()) else { continue };
        let mut last = row[first];
        for (j, x) in row.iter_mut().enumerate() {
            if j < first {
                continue;
            }
            if x.is_nan() {
                *x = last + offset;
            } else {
                last = *x;
            }
        }
        let v0 = row[first];
        for x in row.iter_mut().take(first) {
            *x = v0 + offset;
        }
    }
}

impl Crg {
    /// `u` of the last cross section \[m\].
    pub fn u_last(&self) -> f64 {
        self.u_first + (self.nu - 1) as f64 * self.u_increment
    }

    /// The elevation at `(u, v)` \[m\], as the module's documentation defines it: NaN
    /// where a border mode 0 refuses the point, or in a NaN cell the file kept.
    pub fn elevation(&self, u: f64, v: f64) -> f64 {
        let nv = self.v.len();
        let (v_min, v_max) = (self.v[0], self.v[nv - 1]);
        let (u_min, u_max) = (self.u_first, self.u_last());
        let out_u = !(u_min..=u_max).contains(&u);
        let out_v = !(v_min..=v_max).contains(&v);
        let mut offset = 0.0;
        let mut place = |x: f64, lo: f64, hi: f64, out: bool, (mode, off): (BorderMode, f64)| -> Option<f64> {
            if !out {
                return Some(x);
            }
            // The offset marks a border kept or zeroed; a repeated or reflected grid
            // goes on without it (as the OpenCRG C API evaluates).
            if matches!(mode, BorderMode::ExZero | BorderMode::ExKeep) {
                offset += off;
            }
            let span = hi - lo;
            Some(match mode {
                BorderMode::None => return None,
                BorderMode::ExZero | BorderMode::ExKeep => x.clamp(lo, hi),
                BorderMode::Repeat => lo + (x - lo).rem_euclid(span),
                BorderMode::Reflect => {
                    let t = (x - lo).rem_euclid(2.0 * span);
                    lo + if t > span { 2.0 * span - t } else { t }
                }
            })
        };
        let Some(uq) = place(u, u_min, u_max, out_u, self.border_u) else { return f64::NAN };
        let Some(vq) = place(v, v_min, v_max, out_v, self.border_v) else { return f64::NAN };
        // Where the point is outside, the u border decides (the manual's order).
        let decides = if out_u {
            Some(self.border_u.0)
        } else if out_v {
            Some(self.border_v.0)
        } else {
            None
        };
        if decides == Some(BorderMode::ExZero) {
            return offset;
        }
        // The cell and the fraction within it.
        let fu = ((uq - u_min) / self.u_increment).clamp(0.0, (self.nu - 1) as f64);
        let i = (fu as usize).min(self.nu - 2);
        self.at(i, fu - i as f64, vq) + offset
    }

    /// The elevation in cell `i` (between cross sections `i` and `i + 1`) at fraction `a`
    /// of it, at `vq` (inside the grid's width, or as a border mode placed it).
    fn at(&self, i: usize, a: f64, vq: f64) -> f64 {
        let nv = self.v.len();
        let (v_min, v_max) = (self.v[0], self.v[nv - 1]);
        let j = self.v.partition_point(|&x| x <= vq).clamp(1, nv - 1) - 1;
        let b = ((vq - self.v[j]) / (self.v[j + 1] - self.v[j])).clamp(0.0, 1.0);
        let z = |i: usize, j: usize| self.z[i * nv + j];
        // A corner of zero weight adds nothing, even a NaN one (a kept NaN cell is felt
        // inside the cells around it, not at the grid points beside it).
        let w = |weight: f64, x: f64| if weight == 0.0 { 0.0 } else { weight * x };
        let grid =
            w(1.0 - a, w(1.0 - b, z(i, j)) + w(b, z(i, j + 1))) + w(a, w(1.0 - b, z(i + 1, j)) + w(b, z(i + 1, j + 1)));
        let lerp = |xs: &[f64]| xs[i] + a * (xs[i + 1] - xs[i]);
        grid + lerp(&self.z_ref) + lerp(&self.bank) * vq.clamp(v_min, v_max)
    }

    /// A surface from its long sections: `tracks[j]` the heights \[m\] at `v[j]`
    /// (increasing) on cross sections `u_first + i·u_increment`; flat reference line, no
    /// banking, the default border modes. Refused unless there are at least two long
    /// sections of at least two finite heights each, all as long.
    pub fn from_tracks(u_first: f64, u_increment: f64, v: Vec<f64>, tracks: &[&[f64]]) -> Result<Crg, CrgError> {
        if !(u_increment > 0.0 && u_increment.is_finite() && u_first.is_finite()) {
            return Err(ParamError::new("u_increment", u_increment, "must be positive and finite"));
        }
        if v.len() != tracks.len() || v.len() < 2 {
            return Err(ParamError::new(
                "v",
                v.len(),
                format!("one per long section ({}), at least two", tracks.len()),
            ));
        }
        if let Some(j) = (1..v.len()).find(|&j| v[j] <= v[j - 1] || !v[j].is_finite() || !v[0].is_finite()) {
            return Err(ParamError::new(format!("v[{j}]"), v[j], "must increase"));
        }
        let nu = tracks[0].len();
        if nu < 2 || tracks.iter().any(|t| t.len() != nu) {
            return Err(ParamError::new(
                "tracks",
                nu,
                "every long section needs the same number (at least two) of heights",
            ));
        }
        if let Some((j, i)) =
            tracks.iter().enumerate().find_map(|(j, t)| t.iter().position(|z| !z.is_finite()).map(|i| (j, i)))
        {
            return Err(ParamError::new(format!("tracks[{j}][{i}]"), tracks[j][i], "must be finite"));
        }
        let nv = v.len();
        let z = (0..nu * nv).map(|k| tracks[k % nv][k / nv]).collect();
        Ok(Crg {
            u_first,
            u_increment,
            nu,
            v,
            z,
            z_ref: vec![0.0; nu],
            bank: vec![0.0; nu],
            border_u: (BorderMode::ExKeep, 0.0),
            border_v: (BorderMode::ExKeep, 0.0),
        })
    }

    /// The wheel track at lateral offset `v` \[m\] (positive left) as a sampled profile:
    /// the elevation at every cross section, at stations `u − u_first` (the run starts
    /// at the surface's first cross section). Refused where the track meets a NaN (a
    /// cell the file kept, or a border mode 0 across it), naming the cross section.
    pub fn track(&self, v: f64) -> Result<Sampled, CrgError> {
        let mut stations = Vec::with_capacity(self.nu);
        let mut heights = Vec::with_capacity(self.nu);
        let nv = self.v.len();
        let (v_min, v_max) = (self.v[0], self.v[nv - 1]);
        for i in 0..self.nu {
            let u = self.u_first + i as f64 * self.u_increment;
            // At the cross section itself (no round-off of u/du), then the v border.
            let (cell, a) = if i + 1 < self.nu { (i, 0.0) } else { (i - 1, 1.0) };
            let z = if (v_min..=v_max).contains(&v) { self.at(cell, a, v) } else { self.elevation(u, v) };
            if !z.is_finite() {
                return Err(ParamError::new(
                    "v",
                    v,
                    format!(
                        "the track meets a NaN at u = {u} m (cross section {i}): keep it on the surface, or give \
                         GRID_NAN_MODE = 2 in $ROAD_CRG_MODS"
                    ),
                ));
            }
            stations.push(i as f64 * self.u_increment);
            heights.push(z);
        }
        Sampled::new(stations, heights)
    }

    /// The file of this surface, in KDBI (binary doubles: the grid reads back to the same
    /// bits), KRBI (single precision) or
    /// LDFI (text, 20-character fields: to about 13 significant digits), with its slope
    /// and banking as channels, border options and `GRID_NAN_MODE = 0` (its NaN cells
    /// were treated when it was read).
    pub fn to_bytes(&self, format: Format, comment: &str) -> Vec<u8> {
        let nv = self.v.len();
        let mut h = String::new();
        h += "$CT\n";
        for l in comment.lines() {
            h += &format!("{}\n", l.chars().take(72).collect::<String>().replace('$', " "));
        }
        h += "$\n$ROAD_CRG\n";
        h += &format!("REFERENCE_LINE_START_U   = {:?}\n", self.u_first);
        h += &format!("REFERENCE_LINE_END_U     = {:?}\n", self.u_last());
        h += &format!("REFERENCE_LINE_INCREMENT = {:?}\n", self.u_increment);
        h += &format!("REFERENCE_LINE_START_Z   = {:?}\n", self.z_ref[0]);
        h += "$\n$ROAD_CRG_OPTS\n";
        let mode = |m: BorderMode| m as u8;
        h += &format!("BORDER_MODE_U   = {}\nBORDER_OFFSET_U = {:?}\n", mode(self.border_u.0), self.border_u.1);
        h += &format!("BORDER_MODE_V   = {}\nBORDER_OFFSET_V = {:?}\n", mode(self.border_v.0), self.border_v.1);
        h += "$\n$ROAD_CRG_MODS\nGRID_NAN_MODE = 0\n$\n$KD_Definition\n";
        h += match format {
            Format::Lrfi => "#:LRFI\n",
            Format::Ldfi => "#:LDFI\n",
            Format::Krbi => "#:KRBI\n",
            Format::Kdbi => "#:KDBI\n",
        };
        h += "D:reference line slope,m/m\nD:reference line banking,m/m\n";
        for v in &self.v {
            h += &format!("D:long section at v = {v:?},m\n");
        }
        h += "$\n";
        h += &"$".repeat(72);
        h += "\n";
        let mut out = h.into_bytes();
        // The slope that integrates back to z_ref (forward, from the start).
        let slope: Vec<f64> = (0..self.nu)
            .map(|i| if i == 0 { 0.0 } else { (self.z_ref[i] - self.z_ref[i - 1]) / self.u_increment })
            .collect();
        let row = |i: usize| -> Vec<f64> {
            let mut r = vec![slope[i], self.bank[i]];
            r.extend_from_slice(&self.z[i * nv..(i + 1) * nv]);
            r
        };
        match format {
            Format::Kdbi | Format::Krbi => {
                let size = if format == Format::Kdbi { 8 } else { 4 };
                let mut n = 0;
                for i in 0..self.nu {
                    for x in row(i) {
                        if size == 8 {
                            out.extend_from_slice(&x.to_be_bytes());
                        } else {
                            out.extend_from_slice(&(x as f32).to_be_bytes());
                        }
                        n += size;
                    }
                }
                // The last 80-byte record filled with NaN.
                while n % 80 != 0 {
                    if size == 8 {
                        out.extend_from_slice(&f64::NAN.to_be_bytes());
                    } else {
                        out.extend_from_slice(&f32::NAN.to_be_bytes());
                    }
                    n += size;
                }
            }
            Format::Lrfi | Format::Ldfi => {
                let (width, per) = if format == Format::Lrfi { (10, 8) } else { (20, 4) };
                for i in 0..self.nu {
                    for chunk in row(i).chunks(per) {
                        for &x in chunk {
                            let f = if x.is_nan() {
                                format!("{:>width$}", "*NaN")
                            } else if width == 10 {
                                format!("{x:>10.3e}")
                            } else {
                                format!("{x:>20.12e}")
                            };
                            out.extend_from_slice(f.as_bytes());
                        }
                        out.push(b'\n');
                    }
                }
            }
        }
        out
    }
}
