//! The OpenCRG reader against the ASAM OpenCRG sample files (tests/data/opencrg), whose
//! grids, slopes and bankings are written in them: every elevation is known in closed
//! form from the data lines, read here independently of the reader (fixed 10-character
//! fields, `*…` for NaN). Then the border modes and NaN modes as the user manual defines
//! them, the four formats written and read back, and bad files refused by line.

// The C API's elevations are written as it printed them (17 significant digits).
#![allow(clippy::excessive_precision)]

use std::path::PathBuf;

use jounce_roads::crg::{self, BorderMode, Crg, Format};

fn sample(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/opencrg").join(name)
}

fn text(name: &str) -> String {
    std::fs::read_to_string(sample(name)).unwrap()
}

/// The data rows of an LRFI sample, parsed here: 10-character fields, `*…` is NaN.
fn rows(name: &str) -> Vec<Vec<f64>> {
    let t = text(name);
    let data = &t[t.find("\n$$$$").unwrap() + 1..];
    data.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<char> = l.chars().collect();
            c.chunks(10)
                .map(|f| f.iter().collect::<String>())
                .filter(|f| !f.trim().is_empty())
                .map(|f| if f.trim().starts_with('*') { f64::NAN } else { f.trim().parse().unwrap() })
                .collect()
        })
        .collect()
}

/// The sample with `block` (e.g. a `$ROAD_CRG_OPTS` block) inserted before its
/// `$KD_Definition`.
fn with_block(name: &str, block: &str) -> Crg {
    let t = text(name);
    let i = t.find("$KD_Definition").unwrap();
    let changed = format!("{}{block}\n$\n{}", &t[..i], &t[i..]);
    crg::parse(changed.as_bytes(), name).unwrap()
}

const TIGHT: f64 = 1e-12; // [m] round-off of sums of a few 7-digit values

#[test]
fn the_straight_sample_is_its_grid_with_the_border_nans_kept_last() {
    let c = crg::read(&sample("handmade_straight.crg")).unwrap();
    let r = rows("handmade_straight.crg");
    assert_eq!((c.u_first, c.u_increment, c.nu, c.u_last()), (0.0, 1.0, 23, 22.0));
    assert_eq!(c.v, [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5]);
    for (i, row) in r.iter().enumerate() {
        for (j, &z) in row.iter().enumerate() {
            let got = c.elevation(i as f64, c.v[j]);
            if z.is_nan() {
                // GRID_NAN_MODE 2 by default: the nearest valid cell on the right (lower
                // v), or, at the right edge, the first valid one on the left.
                let right = (0..j).rev().map(|k| row[k]).find(|x| !x.is_nan());
                let expected = right.unwrap_or_else(|| row[j..].iter().copied().find(|x| !x.is_nan()).unwrap());
                assert_eq!(got, expected, "NaN cell ({i}, {j})");
            } else {
                assert_eq!(got, z, "({i}, {j})");
            }
        }
    }
    // Bilinear inside a cell: the mean of its corners at its centre.
    let mid = 0.25 * (r[3][1] + r[3][2] + r[4][1] + r[4][2]);
    assert!((c.elevation(3.5, -0.75) - mid).abs() < TIGHT);
    // The minimalist sample is, as the manual says, the same surface.
    assert_eq!(crg::read(&sample("handmade_straight_minimalist.crg")).unwrap(), c);
    // As a track: the elevations at the cross sections, from station 0.
    let t = c.track(0.0).unwrap();
    assert_eq!(t.stations().len(), 23);
    assert_eq!(t.heights()[6], r[6][3]);
}

#[test]
fn the_sloped_sample_adds_its_integrated_slope() {
    let c = crg::read(&sample("handmade_sloped.crg")).unwrap();
    let r = rows("handmade_sloped.crg");
    assert_eq!(c.v, [-1.5, -1.25, -1.0, 0.0, 1.0, 1.25, 1.5]);
    // The slope column rises 0.011 a cross section up to the 11th: z_ref(i) =
    // Σ_{k=1..i} slope_k = 0.011·i(i−1)/2 there, 0.605 m at u = 11.
    for i in 0..=11 {
        let closed = 0.011 * (i * (i - 1).max(0)) as f64 / 2.0;
        assert!((c.z_ref[i as usize] - closed).abs() < TIGHT, "z_ref[{i}] = {}", c.z_ref[i as usize]);
    }
    let mut z_ref = 0.0;
    for (i, row) in r.iter().enumerate() {
        if i > 0 {
            z_ref += row[0];
        }
        for (j, &z) in row[1..].iter().enumerate() {
            assert!((c.elevation(i as f64, c.v[j]) - (z + z_ref)).abs() < TIGHT, "({i}, {j})");
        }
    }
    // Between cross sections the reference line is linear.
    let half = 0.5 * (c.elevation(5.0, 0.0) + c.elevation(6.0, 0.0));
    assert!((c.elevation(5.5, 0.0) - half).abs() < TIGHT);
}

#[test]
fn the_banked_sample_tilts_by_its_banking_held_at_the_edges() {
    let c = crg::read(&sample("handmade_banked.crg")).unwrap();
    let r = rows("handmade_banked.crg");
    for (i, row) in r.iter().enumerate() {
        for (j, &z) in row[1..].iter().enumerate() {
            let v = c.v[j];
            assert!((c.elevation(i as f64, v) - (z + row[0] * v)).abs() < TIGHT, "({i}, {j})");
        }
    }
    // Beyond the left edge (border mode v 2): the edge's grid value and banking at v_max.
    let (i, edge) = (3, r[3].len() - 1);
    assert!((c.elevation(3.0, 2.5) - (r[i][edge] + r[i][0] * 1.5)).abs() < TIGHT);
    assert!((r[i][0] - 0.022).abs() < 1e-12, "banking 0.022 at u = 3");
}

#[test]
fn border_modes_are_the_manuals() {
    // handmade_vtest: every cross section 0, 0, 2.22, 3.33, 4.44, 5.56, 5.56 across v =
    // −1.5…1.5; v = 2.0 is 0.5 beyond the left edge, v = −2.0 beyond the right one.
    let opts = |mode: u8, offset: f64| -> Crg {
        with_block("handmade_vtest.crg", &format!("$ROAD_CRG_OPTS\nBORDER_MODE_V = {mode}\nBORDER_OFFSET_V = {offset}"))
    };
    let r = rows("handmade_vtest.crg");
    // Without a $ROAD_CRG_MODS block the default modifiers bring the reference line's
    // start (u = 0, v = 0: 3.3333333 in the grid) to z = 0: every elevation is the grid's
    // less 3.3333333 (the OpenCRG C API gives −3.3333333 at (0, −1.5) and 0 at (0, 0)).
    let shift = -r[0][3];
    let row: Vec<f64> = r[4].iter().map(|z| z + shift).collect();
    let default = crg::read(&sample("handmade_vtest.crg")).unwrap();
    assert_eq!(default.border_v, (BorderMode::ExKeep, 0.0));
    assert_eq!(default.elevation(0.0, 0.0), 0.0);
    assert_eq!(default.elevation(4.0, 2.0), row[6]);
    assert!(opts(0, 0.0).elevation(4.0, 2.0).is_nan());
    assert_eq!(opts(1, 0.1).elevation(4.0, 2.0), 0.1, "mode 1: the offset alone");
    assert_eq!(opts(2, 0.1).elevation(4.0, 2.0), row[6] + 0.1);
    assert_eq!(opts(2, 0.1).elevation(4.0, -2.0), row[0] + 0.1);
    // Repeat: v = 2.0 is v = −1.0 of the next copy (period 3 m); −2.0 is 1.0.
    assert_eq!(opts(3, 0.0).elevation(4.0, 2.0), row[1]);
    assert_eq!(opts(3, 0.0).elevation(4.0, -2.0), row[5]);
    // Reflect: v = 2.0 mirrors to 1.0; −2.0 to −1.0; 5.0 (past a whole width) to −1.0.
    assert_eq!(opts(4, 0.0).elevation(4.0, 2.0), row[5]);
    assert_eq!(opts(4, 0.0).elevation(4.0, -2.0), row[1]);
    assert_eq!(opts(4, 0.0).elevation(4.0, 5.0), row[1]);
    // Inside, no mode changes anything.
    for m in 0..5 {
        assert_eq!(opts(m, 0.3).elevation(4.0, 0.5), row[4]);
    }

    // In u, on the sloped sample (22 m long): 23 m is 1 m past the end.
    let u = |mode: u8| {
        with_block("handmade_sloped.crg", &format!("$ROAD_CRG_OPTS\nBORDER_MODE_U = {mode}\nBORDER_OFFSET_U = -1.0"))
    };
    let plain = crg::read(&sample("handmade_sloped.crg")).unwrap();
    assert!(u(0).elevation(23.0, 0.0).is_nan());
    assert_eq!(u(1).elevation(23.0, 0.0), -1.0);
    assert_eq!(u(2).elevation(23.0, 0.0), plain.elevation(22.0, 0.0) - 1.0);
    // Repeated and reflected, the grid goes on without the offset.
    assert!((u(3).elevation(23.0, 0.0) - plain.elevation(1.0, 0.0)).abs() < TIGHT);
    assert!((u(4).elevation(23.0, 0.0) - plain.elevation(21.0, 0.0)).abs() < TIGHT);
    assert!((u(4).elevation(-1.0, 0.0) - plain.elevation(1.0, 0.0)).abs() < TIGHT);
    // The sloped sample with options says what the default is.
    assert_eq!(crg::read(&sample("handmade_sloped_opts.crg")).unwrap(), plain);
}

#[test]
fn nan_cells_are_kept_set_or_filled_as_grid_nan_mode_says() {
    // handmade_straight: cross section 7 has NaN at both edges, 8 at the right edge.
    let r = rows("handmade_straight.crg");
    let keep = with_block("handmade_straight.crg", "$ROAD_CRG_MODS\nGRID_NAN_MODE = 0");
    assert!(keep.elevation(7.0, -1.5).is_nan() && keep.elevation(7.0, 1.5).is_nan());
    assert_eq!(keep.elevation(7.0, 0.0), r[7][3]);
    // A modifier block replaces the defaults: an empty one keeps the NaNs too.
    let same = |a: &Crg, b: &Crg| format!("{a:?}") == format!("{b:?}"); // NaN cells compare as text
    assert!(same(&with_block("handmade_straight.crg", "$ROAD_CRG_MODS"), &keep));
    let e = keep.track(-1.5).unwrap_err().to_string();
    assert!(e.contains("u = 7") && e.contains("GRID_NAN_MODE"), "{e}");
    assert!(keep.track(0.0).is_ok(), "a track clear of the NaN cells runs");
    // A track between the NaN edge and its neighbour meets the NaN in the cell; at the
    // grid points beside the NaN cells (u = 6, 9) the surface is defined.
    assert!(keep.track(-1.25).is_err());
    assert_eq!(keep.elevation(6.0, -1.5), r[6][0]);
    assert!(keep.elevation(6.5, -1.5).is_nan());

    let zero = with_block("handmade_straight.crg", "$ROAD_CRG_MODS\nGRID_NAN_MODE = 1\nGRID_NAN_OFFSET = 0.5");
    assert_eq!(zero.elevation(7.0, -1.5), 0.5);
    assert_eq!(zero.elevation(8.0, -1.5), 0.5);
    let last = with_block("handmade_straight.crg", "$ROAD_CRG_MODS\nGRID_NAN_MODE = 2\nGRID_NAN_OFFSET = 0.1");
    assert_eq!(last.elevation(7.0, 1.5), r[7][5] + 0.1);
    assert_eq!(last.elevation(7.0, -1.5), r[7][1] + 0.1);
    assert_eq!(last.elevation(7.0, 0.0), r[7][3], "valid cells keep their value");
    // Scaling modifiers.
    let scaled = with_block("handmade_sloped.crg", "$ROAD_CRG_MODS\nSCALE_Z_GRID = 2.0\nSCALE_SLOPE = 0.5");
    let plain = crg::read(&sample("handmade_sloped.crg")).unwrap();
    let grid = plain.elevation(11.0, 0.0) - plain.z_ref[11];
    assert!((scaled.elevation(11.0, 0.0) - (2.0 * grid + 0.5 * plain.z_ref[11])).abs() < TIGHT);
}

#[test]
fn written_surfaces_read_back_in_every_format() {
    let c = crg::read(&sample("handmade_banked.crg")).unwrap();
    let c = Crg { z_ref: (0..c.nu).map(|i| 0.01 * i as f64).collect(), ..c };
    for (format, tol) in [(Format::Kdbi, 0.0), (Format::Krbi, 1e-7), (Format::Ldfi, 1e-12), (Format::Lrfi, 2e-4)] {
        let bytes = c.to_bytes(format, "written by jounce's tests");
        let back = crg::parse(&bytes, "written.crg").unwrap();
        assert_eq!((back.nu, back.u_first, back.u_increment), (c.nu, c.u_first, c.u_increment), "{format:?}");
        assert_eq!(back.v, c.v, "{format:?}");
        for (a, b) in back.z.iter().zip(&c.z) {
            assert!((a - b).abs() <= tol * b.abs().max(1.0), "{format:?}: {a} against {b}");
        }
        for u in [0.0, 3.3, 21.9] {
            for v in [-1.5, 0.2, 1.5] {
                let (a, b) = (back.elevation(u, v), c.elevation(u, v));
                assert!((a - b).abs() <= 1e-12 + 4.0 * tol, "{format:?} at ({u}, {v}): {a} against {b}");
            }
        }
        if format == Format::Kdbi {
            assert_eq!(back.z, c.z, "KDBI: the grid's bits");
            assert_eq!(back.bank, c.bank);
        }
    }
}

#[test]
fn bad_files_are_refused_naming_the_line_and_the_reason() {
    let t = text("handmade_straight.crg");
    let refused = |changed: &str, needles: &[&str]| {
        let e = crg::parse(changed.as_bytes(), "bad.crg").unwrap_err().to_string();
        assert!(e.contains("bad.crg"), "{e}");
        for n in needles {
            assert!(e.contains(n), "{n:?} not in: {e}");
        }
    };
    // Truncated: the last rows cut off, or a row cut in the middle.
    let cut = &t[..t.len() - 300];
    refused(cut, &["truncated"]);
    let mid = &t[..t.rfind("0.0000000 0.0000000 0.0000000 0.0000000").unwrap() + 20];
    refused(mid, &["needs 7", "truncated"]);
    let gap = t.replace(
        " 0.0111111 0.0000000 0.0000000 0.0111111 0.0000000 0.0000000 0.0111111\n",
        " 0.0111111 0.0000000 0.0000000\n",
    );
    refused(&gap, &["3 values in this record", "needs 7"]);
    // Wrong counts: the header's end past the data; a v width the sections do not span.
    refused(
        &t.replace("REFERENCE_LINE_END_U     = 22.0", "REFERENCE_LINE_END_U     = 30.0"),
        &["truncated", "31 rows"],
    );
    refused(&t.replace("REFERENCE_LINE_END_U     = 22.0", "REFERENCE_LINE_END_U     = 12.0"), &["more rows"]);
    refused(&t.replace("LONG_SECTION_V_LEFT      = 1.50", "LONG_SECTION_V_LEFT      = 2.50"), &["LONG_SECTION_V_LEFT"]);
    // Unknown keywords, blocks, channels and formats, by line.
    refused(
        &t.replace("REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMEN = 1.0"),
        &["bad.crg:32", "REFERENCE_LINE_INCREMEN", "not an OpenCRG keyword"],
    );
    refused(&t.replace("$ROAD_CRG ", "$ROAD_CRGX "), &["bad.crg:23", "not an OpenCRG block"]);
    refused(&t.replace("D:long section 7,m", "D:long sektion 7,m"), &["long sektion 7", "not an OpenCRG channel"]);
    refused(&t.replace("#:LRFI", "#:XRFI"), &["XRFI", "not an OpenCRG data format"]);
    refused(&t.replace("REFERENCE_LINE_INCREMENT = 1.0", "REFERENCE_LINE_INCREMENT = one"), &["not a number"]);
    refused(
        &t.replace(
            " 0.0111111 0.0000000 0.0000000 0.0111111 0.0000000 0.0000000 0.0111111",
            " 0.0111111 0.00x0000 0.0000000 0.0111111 0.0000000 0.0000000 0.0111111",
        ),
        &["0.00x0000", "not a number"],
    );
    refused(&t.replace("$ROAD_CRG ", "$ROAD_CRG_FILE\n./other.crg\n$\n$ROAD_CRG "), &["file references"]);
    refused(&t[..t.find("$$$$").unwrap()], &["no data separator"]);
    // A missing file names its path.
    let e = crg::read(&sample("no_such.crg")).unwrap_err().to_string();
    assert!(e.contains("no_such.crg"), "{e}");
}

/// The binary sample (KRBI: big-endian f32, records filled one after another, the last
/// padded with NaN): a scanned Belgian block road, 10 m × 3.4 m at 1 cm, 341 long
/// sections and the heading channel. Its cells are the file's floats, decoded here
/// independently; the scan's ragged NaN edges are filled (GRID_NAN_MODE 2).
#[test]
fn the_binary_sample_is_its_floats() {
    let path = sample("belgian_block.crg");
    let c = crg::read(&path).unwrap();
    assert_eq!((c.u_first, c.u_increment, c.nu, c.v.len()), (730.0, 0.01, 1001, 341));
    assert!((c.v[0] + 1.7).abs() < 1e-12 && (c.v[340] - 1.7).abs() < 1e-12);
    let bytes = std::fs::read(&path).unwrap();
    let start = bytes.windows(5).position(|w| w == b"\n$$$$").unwrap() + 1;
    let start = start + bytes[start..].iter().position(|&b| b == b'\n').unwrap() + 1;
    let float = |k: usize| f32::from_be_bytes(bytes[start + 4 * k..start + 4 * k + 4].try_into().unwrap()) as f64;
    // Row i, long section j is value i·342 + 1 + j (the heading channel first).
    let (mut checked, mut filled) = (0, 0);
    for i in (0..1001).step_by(97) {
        for j in (0..341).step_by(17) {
            let x = float(i * 342 + 1 + j);
            if x.is_nan() {
                filled += 1;
            } else {
                assert_eq!(c.z[i * 341 + j], x, "({i}, {j})");
                checked += 1;
            }
        }
    }
    assert!(checked > 200 && filled > 0, "{checked} cells checked, {filled} NaN cells met");
    assert!(c.z.iter().all(|z| z.is_finite()), "every NaN cell filled");
    // Negative control: five bytes lost mid-file (what a line-ending conversion does to
    // a binary file; the project's own crg-bin copy has met it) shifts every float after
    // them, and the padding past the last row is no longer NaN: refused.
    let mut lost = bytes.clone();
    lost.drain(start + 400_000..start + 400_005);
    let e = crg::parse(&lost, "lost.crg").unwrap_err().to_string();
    assert!(e.contains("lost.crg") && e.contains("more rows"), "{e}");
    // A track across the scan: finite, 1001 stations 1 cm apart from 0.
    let t = c.track(0.3).unwrap();
    assert_eq!(t.stations().len(), 1001);
    assert!((t.stations()[1000] - 10.0).abs() < 1e-9);
}

/// Elevations the ASAM OpenCRG C API gives for the samples (recorded by the
/// libopencrg-rs project's oracle, `tests/oracle/*.txt`, Apache 2.0): grid points, points
/// inside cells, beyond the borders. The C API holds the grid in single precision, so
/// they match to its rounding: 2e-7 of the value (2⁻²⁴ ≈ 6e-8 of each of the few grid
/// values a point blends, with margin).
#[test]
fn elevations_are_the_c_apis() {
    type Points = &'static [(f64, f64, f64)];
    let cases: &[(&str, Points)] = &[
        (
            "handmade_vtest.crg",
            &[
                (0.0, -1.5, -3.3333332538604736),
                (0.0, 0.5, 1.1111109256744385),
                (11.0, -2.25, -3.3333332538604736),
                (-1.1, 2.25, 2.2222220897674561),
                (23.1, 0.0, 0.0),
                (17.888609078893719, 0.75361778307874605, 1.6747060260570699),
                (3.2792106253929485, -0.54056138814918753, -1.2913839895665307),
                (10.645532542162357, -0.80601394411922156, -2.4711730568902137),
                (0.66755558632666046, 0.33596393656263324, 0.746586401094671),
            ],
        ),
        (
            "handmade_straight.crg",
            &[
                (2.0, -0.5, 0.01111110020428896),
                (6.0, 1.5, 0.022222200408577919),
                (14.0, 1.5, -0.022222200408577919),
                (2.2775301542028461, 0.93891973522907124, 0.0040643010453485316),
                (15.066797295569815, 1.833870243320181, -0.032591110037527904),
                (9.5005372273738207, -1.7239127221861448, 0.0055495809149614713),
                (13.180627055596853, 2.0452543542698276, -0.013118065518631265),
                (6.1058576787849219, -0.0092961561210902488, 2.1868189836098977e-05),
                (18.298609660285805, -0.3844412435472202, 0.016996951970827172),
                (-0.14035869158821135, -0.11315631627252154, 0.0),
            ],
        ),
    ];
    // handmade_straight with both borders reflecting, offsets 0.1 and 0.2 (which a
    // reflected grid does not add), beyond each border.
    let reflect: &[(f64, f64, f64)] = &[
        (8.4406685709677021, -2.0981394568682368, 0.0049949558049118825),
        (-0.77522077042386917, 0.27232651599791202, 0.0039221564538011178),
        (17.64428280133022, 2.1683755705218655, 0.0024106972836546348),
        (3.0180476344740241, -2.245055094126172, 0.011008852471940745),
        (-0.22661369271884391, 0.31679748490769333, 0.00092258128239035514),
        (15.133122557510214, 2.1181284435410648, -0.018117988386307786),
    ];
    let reflecting = with_block(
        "handmade_straight.crg",
        "$ROAD_CRG_OPTS\nBORDER_MODE_U = 4\nBORDER_MODE_V = 4\nBORDER_OFFSET_U = 0.1\nBORDER_OFFSET_V = 0.2",
    );
    for &(u, v, z) in reflect {
        let got = reflecting.elevation(u, v);
        assert!((got - z).abs() <= 2e-7 * z.abs().max(1e-2), "reflected at ({u}, {v}): {got} against the C API's {z}");
    }
    // Kept borders with offsets (0.25 in u, −0.5 in v): each border crossed adds its own.
    let offsets: &[(f64, f64, f64)] = &[
        (22.521784495479327, -0.32875744443328925, 0.25),
        (14.084862247754289, 2.023102935065098, -0.52316511342597116),
        (-0.20579027650216153, -2.1044337716207067, -0.25),
        (17.928103419033857, -1.81596129507104, -0.4992011498845394),
        (9.5365894392303137, -1.5510672253095859, -0.49485099882356226),
        (7.5982229909385666, 2.0331462467010812, -0.47777779959142208),
    ];
    let offset = with_block("handmade_straight.crg", "$ROAD_CRG_OPTS\nBORDER_OFFSET_U = 0.25\nBORDER_OFFSET_V = -0.5");
    for &(u, v, z) in offsets {
        let got = offset.elevation(u, v);
        assert!((got - z).abs() <= 2e-7 * z.abs().max(1e-2), "offset at ({u}, {v}): {got} against the C API's {z}");
    }
    for (file, points) in cases {
        let c = crg::read(&sample(file)).unwrap();
        for &(u, v, z) in *points {
            let got = c.elevation(u, v);
            assert!((got - z).abs() <= 2e-7 * z.abs().max(1e-2), "{file} at ({u}, {v}): {got} against the C API's {z}");
        }
    }
}
