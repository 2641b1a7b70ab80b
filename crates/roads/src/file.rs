//! Road files: CSV with a header, a station column and one height column per track.
//!
//! ```text
//! # a comment line
//! station [m],left [m],right [m]
//! 0,0.0012,0.0009
//! 0.05,0.0015,0.0011
//! ```
//!
//! Every header field is `name [unit]`, the unit `m` or `mm`; the first column is the
//! station, strictly increasing; one column may serve both tracks. Numbers are written
//! in the shortest form that reads back to the same bits, so a road written by jounce
//! and read back gives the same run, bit for bit.

use std::io::{Read, Write};
use std::path::Path;

use jounce_mbd::road::Sampled;
use jounce_mbd::ParamError;

/// A road file that cannot be used: the one parameter-error shape, read at the file
/// (and the line, where one applies), its key the header or column at fault.
pub type RoadFileError = ParamError;

/// A column's name and its scale to metres, from a header field `name [unit]`.
fn column(field: &str) -> Result<(String, f64), ParamError> {
    let field = field.trim();
    let bad = |reason: String| ParamError::new("header", field, reason);
    let (name, unit) = match (field.find('['), field.strip_suffix(']')) {
        (Some(i), Some(_)) => (field[..i].trim(), field[i + 1..field.len() - 1].trim()),
        _ => return Err(bad("the field has no unit: write it `name [m]` or `name [mm]`".into())),
    };
    let scale = match unit {
        "m" => 1.0,
        "mm" => 1e-3,
        other => return Err(bad(format!("unit `{other}` is not a length unit (m or mm)"))),
    };
    if name.is_empty() {
        return Err(bad("the field has no name".into()));
    }
    Ok((name.to_string(), scale))
}

/// Reads the track `column` (or the only height column, when `None`) of a road file.
///
/// Only a regular file of at most [`FILE_LIMIT`] bytes is read: a FIFO would block until
/// a writer came and `/dev/zero` would be read until memory ran out.
pub fn read(path: &Path, column: Option<&str>) -> Result<Sampled, RoadFileError> {
    let name = path.display().to_string();
    let refuse = |reason: String| ParamError::new("path", &name, reason);
    // jounce_io opens regular files only, within the bound (a FIFO is not waited on,
    // /dev/zero not read), as every input of jounce is.
    let file =
        jounce_io::open(path, FILE_LIMIT, "a road file (some ten million samples at most; resample a longer one)")
            .map_err(|e| refuse(e.reason))?;
    read_from(file, &name, column)
}

/// The largest road file read \[bytes\]: 256 MiB, some ten million samples of a line
/// each (500 km at 5 cm), where a run's road samples are held as doubles.
pub const FILE_LIMIT: u64 = 256 << 20;

/// [`read`] from any reader; `name` names it in errors.
pub fn read_from<R: Read>(reader: R, name: &str, column_name: Option<&str>) -> Result<Sampled, RoadFileError> {
    let at = |e: ParamError, line: Option<u64>| e.read_at(name, line);
    let err = |line: Option<u64>, key: &str, value: &str, reason: String| at(ParamError::new(key, value, reason), line);
    let mut rdr =
        csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).has_headers(true).from_reader(reader);
    let headers = rdr.headers().map_err(|e| err(e.position().map(|p| p.line()), "header", "", e.to_string()))?.clone();
    let header_line = Some(headers.position().map_or(1, |p| p.line()));
    let columns: Vec<(String, f64)> =
        headers.iter().map(column).collect::<Result<_, _>>().map_err(|e| at(e, header_line))?;
    if columns.len() < 2 {
        let all = headers.iter().collect::<Vec<_>>().join(",");
        return Err(err(header_line, "header", &all, "needs a station column and at least one height column".into()));
    }
    if columns[0].0 != "station" {
        return Err(err(header_line, "header", &headers[0], "the first column must be `station [m]`".into()));
    }
    let heights: Vec<&str> = columns[1..].iter().map(|(n, _)| n.as_str()).collect();
    if let Some((i, h)) = heights.iter().enumerate().find(|(i, h)| heights[..*i].contains(h)) {
        return Err(err(
            header_line,
            "header",
            h,
            format!(
                "two height columns are named `{h}` (columns {} and {}): name each once",
                1 + heights.iter().position(|x| x == h).unwrap_or(0) + 1,
                i + 2
            ),
        ));
    }
    let col = match column_name {
        Some(c) => {
            1 + heights.iter().position(|h| *h == c).ok_or_else(|| {
                err(header_line, "column", c, format!("no such column (the height columns are {})", heights.join(", ")))
            })?
        }
        None if heights.len() == 1 => 1,
        None => {
            return Err(err(
                header_line,
                "column",
                "",
                format!("several height columns ({}): say which with `column`", heights.join(", ")),
            ))
        }
    };
    let (mut xs, mut zs) = (vec![], vec![]);
    for record in rdr.records() {
        let record = record.map_err(|e| err(e.position().map(|p| p.line()), "", "", e.to_string()))?;
        let line = record.position().map(|p| p.line());
        let number = |i: usize| -> Result<f64, RoadFileError> {
            let text = &record[i];
            let v: f64 = text.parse().map_err(|_| err(line, &headers[i], text, "not a number".into()))?;
            if !v.is_finite() {
                return Err(err(line, &headers[i], text, "must be a finite number".into()));
            }
            Ok(v * columns[i].1)
        };
        let (x, z) = (number(0)?, number(col)?);
        if let Some(&prev) = xs.last() {
            if x <= prev {
                return Err(err(
                    line,
                    &headers[0],
                    &record[0],
                    format!("does not increase (the station before is {prev} m): sort the file, without repeats"),
                ));
            }
        }
        xs.push(x);
        zs.push(z);
    }
    if xs.len() < 2 {
        return Err(err(None, "", "", format!("{} sample(s): a road needs at least two", xs.len())));
    }
    Sampled::new(xs, zs).map_err(|e| at(e, None))
}

/// Writes a road file: `stations` \[m\] and one height column \[m\] per `(name, heights)`.
pub fn write<W: Write>(w: W, stations: &[f64], columns: &[(&str, &[f64])]) -> std::io::Result<()> {
    let mut wtr = csv::Writer::from_writer(w);
    let mut header = vec!["station [m]".to_string()];
    header.extend(columns.iter().map(|(n, _)| format!("{n} [m]")));
    wtr.write_record(&header)?;
    for (j, x) in stations.iter().enumerate() {
        let mut row = vec![x.to_string()];
        row.extend(columns.iter().map(|(_, z)| z[j].to_string()));
        wtr.write_record(&row)?;
    }
    wtr.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_text(text: &str, column: Option<&str>) -> Result<Sampled, RoadFileError> {
        read_from(text.as_bytes(), "road.csv", column)
    }

    /// Two height columns of one name are refused (which one would `column` pick?), and
    /// a path that is not a regular file is refused before it is opened: `/dev/zero`
    /// would be read until memory ran out, a FIFO would block.
    #[test]
    fn a_repeated_column_and_a_device_are_refused() {
        let e = read_text("station [m],left [m],left [mm]\n0,1,2\n1,1,2\n", Some("left")).unwrap_err().to_string();
        assert!(e.contains("two height columns are named `left` (columns 2 and 3)"), "{e}");
        #[cfg(unix)]
        {
            let e = read(Path::new("/dev/zero"), None).unwrap_err().to_string();
            assert!(e.contains("/dev/zero") && e.contains("not a regular file"), "{e}");
        }
        let dir = std::env::temp_dir();
        let e = read(&dir, None).unwrap_err().to_string();
        assert!(e.contains("it is a folder"), "{e}");
    }

    #[test]
    fn a_written_road_reads_back_bit_for_bit() {
        let xs: Vec<f64> = (0..50).map(|j| j as f64 * 0.05 + 1.0 / 3.0).collect();
        let left: Vec<f64> = (0..50).map(|j| (j as f64 * 0.7).sin() * 1e-3 / 7.0).collect();
        let right: Vec<f64> = left.iter().map(|z| -z * std::f64::consts::E).collect();
        let mut buf = vec![];
        write(&mut buf, &xs, &[("left", &left), ("right", &right)]).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let l = read_text(&text, Some("left")).unwrap();
        let r = read_text(&text, Some("right")).unwrap();
        assert_eq!((l.stations(), l.heights()), (&xs[..], &left[..]));
        assert_eq!(r.heights(), &right[..]);
    }

    #[test]
    fn millimetres_and_comments_are_read() {
        let s = read_text("# measured\nstation [m], z [mm]\n0, 1.5\n# mid\n1, -2\n", None).unwrap();
        assert_eq!(s.heights(), &[1.5e-3, -2e-3]);
    }

    /// Each bad file names the file, the line and the reason.
    #[test]
    fn bad_files_name_file_line_and_reason() {
        let cases: [(&str, Option<&str>, &str); 9] = [
            ("station [m],z [m]\n0,0\n1,0\n1,0\n", None, ":4: station [m] = 1: does not increase"),
            ("station [m],z [m]\n0,0\n2,0\n1,0\n", None, ":4: station [m] = 1: does not increase"),
            ("station [m],z [m]\n0,0\n1,inf\n", None, ":3: z [m] = inf: must be a finite number"),
            ("station [m],z [m]\n0,0\n1,abc\n", None, ":3: z [m] = abc: not a number"),
            ("station [m],z [m]\n0,0\n1\n", None, ":3: "),
            ("station [m],z [in]\n0,0\n1,0\n", None, ":1: header = z [in]: unit `in`"),
            ("station,z [m]\n0,0\n1,0\n", None, ":1: header = station: the field has no unit"),
            ("station [m],left [m],right [m]\n0,0,0\n1,0,0\n", None, "several height columns (left, right)"),
            (
                "station [m],left [m]\n0,0\n1,0\n",
                Some("right"),
                "column = right: no such column (the height columns are left)",
            ),
        ];
        for (text, col, want) in cases {
            let e = read_text(text, col).unwrap_err();
            assert!(e.at.as_ref().is_some_and(|p| p.file == "road.csv"), "{e:?}");
            let e = e.to_string();
            assert!(e.starts_with("road.csv") && e.contains(want), "{text:?}: {e}");
        }
        assert!(read_text("station [m],z [m]\n0,0\n", None).unwrap_err().to_string().contains("at least two"));
    }
}
