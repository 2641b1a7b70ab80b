//! The results table: one row per design, `design`, the factors, the outputs, `error`
//! (empty for a design that ran; the outputs empty for one that failed). Written as
//! CSV (numbers shortest-round-trip, so a value read back is the value written) and as
//! Parquet; files are written whole to a temporary file and renamed, so a reader (or a
//! killed run) never sees half a table.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::StudyError;

/// One design's results.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Its index in the design (0-based).
    pub design: usize,
    /// The factors' values.
    pub factors: Vec<f64>,
    /// The outputs, or why the design failed.
    pub outcome: Result<Vec<f64>, String>,
}

/// A study's results, rows in design order.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// Factor columns.
    pub factors: Vec<String>,
    /// Output columns.
    pub outputs: Vec<String>,
    /// Rows, by increasing design index, each design at most once.
    pub rows: Vec<Row>,
}

/// Writes `bytes` to `path` as every writer of jounce does (`jounce_io::write`: a
/// temporary file in the same folder, synced, renamed over `path`; a symlink's target;
/// a device in place; a read-only file refused).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    jounce_io::write_bytes(path, bytes)
        .map(|_| ())
        .map_err(|e| StudyError::Io { path: e.path.clone(), source: std::io::Error::other(e.reason) })
}

/// The largest results file (CSV) read \[bytes\]: a million designs of 50 outputs.
pub const RESULTS_LIMIT: u64 = 1 << 30;

impl Results {
    /// The header: `design`, factors, outputs, `error`.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["design".to_string()];
        h.extend(self.factors.iter().cloned());
        h.extend(self.outputs.iter().cloned());
        h.push("error".into());
        h
    }

    /// One row as CSV fields.
    fn record(&self, r: &Row) -> Vec<String> {
        let mut rec: Vec<String> = vec![r.design.to_string()];
        rec.extend(r.factors.iter().map(f64::to_string));
        match &r.outcome {
            Ok(v) => {
                rec.extend(v.iter().map(f64::to_string));
                rec.push(String::new());
            }
            Err(e) => {
                rec.extend(self.outputs.iter().map(|_| String::new()));
                rec.push(e.clone());
            }
        }
        rec
    }

    /// `rows` as CSV, after the header if `header`.
    fn csv_of<'a>(&self, header: bool, rows: impl IntoIterator<Item = &'a Row>) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(vec![]);
        if header {
            w.write_record(self.header()).expect("writing to memory");
        }
        for r in rows {
            w.write_record(self.record(r)).expect("writing to memory");
        }
        w.into_inner().expect("writing to memory")
    }

    /// The table as CSV.
    pub fn to_csv(&self) -> Vec<u8> {
        self.csv_of(true, &self.rows)
    }

    /// Reads the results file `path` on its own, without its study file: its columns
    /// from its identity (`<results>.identity`, which names the factors and outputs),
    /// its rows checked as a resume checks them (the columns the identity's, designs
    /// increasing, every number a number). What Python's `read_results` reads.
    pub fn read_file(path: &Path) -> Result<Results, StudyError> {
        let id = crate::identity::Identity::read(path)?;
        let list = |k: &str| -> Vec<String> {
            id.0.get(k).map(|v| v.split(' ').filter(|s| !s.is_empty()).map(String::from).collect()).unwrap_or_default()
        };
        let mut t = Results { factors: list("factors"), outputs: list("outputs"), rows: vec![] };
        t.read_csv(path)?;
        Ok(t)
    }

    /// Reads a results CSV that must have exactly this table's columns; its rows
    /// replace this table's. Rows must be in increasing design order.
    pub fn read_csv(&mut self, path: &Path) -> Result<(), StudyError> {
        let text = jounce_io::read_text(path, RESULTS_LIMIT, "a results table").map_err(|e| StudyError::Results {
            path: path.display().to_string(),
            line: None,
            reason: e.reason,
        })?;
        self.rows = self.parse(&text, path, true)?;
        Ok(())
    }

    /// The rows of CSV `text` (with this table's header); `ordered`: designs must
    /// increase (a table), else only be distinct (a journal, which appends in the order
    /// designs finished).
    fn parse(&self, text: &str, path: &Path, ordered: bool) -> Result<Vec<Row>, StudyError> {
        let p = path.display().to_string();
        let bad = |line: Option<u64>, reason: String| StudyError::Results { path: p.clone(), line, reason };
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> =
            r.headers().map_err(|e| bad(Some(1), e.to_string()))?.iter().map(String::from).collect();
        if header != self.header() {
            return Err(bad(
                Some(1),
                format!(
                    "its columns are not this study's (has {}; this study's are {}): remove it or write elsewhere",
                    header.join(","),
                    self.header().join(",")
                ),
            ));
        }
        let (nf, no) = (self.factors.len(), self.outputs.len());
        let mut rows: Vec<Row> = vec![];
        for rec in r.records() {
            let rec = rec.map_err(|e| bad(e.position().map(|p| p.line()), e.to_string()))?;
            let line = rec.position().map(|p| p.line());
            let num = |i: usize| -> Result<f64, StudyError> {
                rec[i]
                    .parse::<f64>()
                    .map_err(|_| bad(line, format!("column {} = `{}` is not a number", header[i], &rec[i])))
            };
            let design: usize =
                rec[0].parse().map_err(|_| bad(line, format!("design = `{}` is not a design index", &rec[0])))?;
            if ordered && rows.last().is_some_and(|l| l.design >= design) {
                return Err(bad(line, format!("design {design} is out of order or repeated")));
            }
            let factors = (1..=nf).map(num).collect::<Result<Vec<_>, _>>()?;
            let error = &rec[1 + nf + no];
            let outcome = if error.is_empty() {
                Ok((1 + nf..1 + nf + no).map(num).collect::<Result<Vec<_>, _>>()?)
            } else {
                Err(error.to_string())
            };
            rows.push(Row { design, factors, outcome });
        }
        if !ordered {
            rows.sort_by_key(|r| r.design);
            if let Some(w) = rows.windows(2).find(|w| w[0].design == w[1].design) {
                return Err(bad(None, format!("design {} is in it twice", w[0].design)));
            }
        }
        Ok(rows)
    }

    /// The table as a Parquet file: `design` INT64, the factors DOUBLE, the outputs
    /// DOUBLE (null where the design failed), `error` UTF-8 (null where it ran); one row
    /// group, uncompressed (pandas, polars, R's arrow and DuckDB read it as is).
    pub fn to_parquet(&self, path_for_errors: &Path) -> Result<Vec<u8>, StudyError> {
        use parquet::basic::{LogicalType, Repetition, Type as Physical};
        use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
        use parquet::file::properties::WriterProperties;
        use parquet::file::writer::SerializedFileWriter;
        use parquet::schema::types::Type;
        let err = |e: parquet::errors::ParquetError| StudyError::Parquet {
            path: path_for_errors.display().to_string(),
            message: e.to_string(),
        };
        let column = |name: &str, t: Physical, rep: Repetition| {
            Type::primitive_type_builder(name, t).with_repetition(rep).build().map(Arc::new)
        };
        let mut fields = vec![column("design", Physical::INT64, Repetition::REQUIRED).map_err(err)?];
        for f in &self.factors {
            fields.push(column(f, Physical::DOUBLE, Repetition::REQUIRED).map_err(err)?);
        }
        for o in &self.outputs {
            fields.push(column(o, Physical::DOUBLE, Repetition::OPTIONAL).map_err(err)?);
        }
        fields.push(Arc::new(
            Type::primitive_type_builder("error", Physical::BYTE_ARRAY)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(Some(LogicalType::String))
                .build()
                .map_err(err)?,
        ));
        let schema = Arc::new(Type::group_type_builder("study").with_fields(fields).build().map_err(err)?);
        let props = Arc::new(WriterProperties::builder().set_created_by("jounce".into()).build());
        let mut out = vec![];
        let mut w = SerializedFileWriter::new(&mut out, schema, props).map_err(err)?;
        let mut g = w.next_row_group().map_err(err)?;
        let mut col = 0;
        while let Some(mut c) = g.next_column().map_err(err)? {
            let (nf, no) = (self.factors.len(), self.outputs.len());
            if col == 0 {
                let v: Vec<i64> = self.rows.iter().map(|r| r.design as i64).collect();
                c.typed::<Int64Type>().write_batch(&v, None, None).map_err(err)?;
            } else if col <= nf {
                let v: Vec<f64> = self.rows.iter().map(|r| r.factors[col - 1]).collect();
                c.typed::<DoubleType>().write_batch(&v, None, None).map_err(err)?;
            } else if col <= nf + no {
                let k = col - 1 - nf;
                let v: Vec<f64> = self.rows.iter().filter_map(|r| r.outcome.as_ref().ok().map(|o| o[k])).collect();
                let def: Vec<i16> = self.rows.iter().map(|r| i16::from(r.outcome.is_ok())).collect();
                c.typed::<DoubleType>().write_batch(&v, Some(&def), None).map_err(err)?;
            } else {
                let v: Vec<ByteArray> = self
                    .rows
                    .iter()
                    .filter_map(|r| r.outcome.as_ref().err().map(|e| ByteArray::from(e.as_str())))
                    .collect();
                let def: Vec<i16> = self.rows.iter().map(|r| i16::from(r.outcome.is_err())).collect();
                c.typed::<ByteArrayType>().write_batch(&v, Some(&def), None).map_err(err)?;
            }
            c.close().map_err(err)?;
            col += 1;
        }
        g.close().map_err(err)?;
        w.close().map_err(err)?;
        Ok(out)
    }

    /// The output column `name`'s values of the designs that ran, with their rows.
    pub fn output(&self, name: &str) -> Option<Vec<(usize, f64)>> {
        let k = self.outputs.iter().position(|o| o == name)?;
        Some(self.rows.iter().filter_map(|r| r.outcome.as_ref().ok().map(|o| (r.design, o[k]))).collect())
    }
}

/// The journal of a results file (`<results>.journal`): the rows of a run in progress,
/// appended batch by batch — one write and one `fsync` a batch — so that saving a batch
/// costs the batch, not the table (rewriting the table after each batch made a study's
/// cost grow with the square of its designs). The sorted table is written once, when
/// the run ends or stops, and the journal removed; a killed run leaves the journal,
/// which the next run (and every reader of the results) takes in.
///
/// The journal is CSV with the table's header. A kill during an append can leave a
/// torn last record: a journal that does not end with a newline loses its last record
/// (that design runs again), and is cut back to its last whole record before anything
/// more is appended.
pub struct Journal {
    path: PathBuf,
    file: std::fs::File,
}

/// The journal beside `results`.
pub fn journal_path(results: &Path) -> PathBuf {
    crate::identity::beside(results, ".journal")
}

impl Journal {
    /// The rows of `results`' journal, if it has one (none if not), its torn last
    /// record dropped; `table` gives the columns.
    pub fn read(results: &Path, table: &Results) -> Result<Vec<Row>, StudyError> {
        let path = journal_path(results);
        if !path.exists() {
            return Ok(vec![]);
        }
        match whole_records(&path)?.as_str() {
            // Killed before its header was whole: no rows.
            "" => Ok(vec![]),
            whole => table.parse(whole, &path, false),
        }
    }

    /// Opens (or makes, with the header) the journal of `results` for appending, cut
    /// back to its last whole record.
    pub fn open(results: &Path, table: &Results) -> Result<Self, StudyError> {
        use std::io::Write;
        let path = journal_path(results);
        let io = |source| StudyError::Io { path: path.display().to_string(), source };
        let mut file = std::fs::OpenOptions::new().read(true).append(true).create(true).open(&path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let keep = if len == 0 { 0 } else { whole_records(&path)?.len() as u64 };
        if keep < len {
            file.set_len(keep).map_err(io)?;
        }
        if keep == 0 {
            file.write_all(&table.csv_of(true, [])).map_err(io)?;
        }
        file.sync_data().map_err(io)?;
        Ok(Journal { path, file })
    }

    /// Appends `rows` and syncs them to disk: once this returns, a kill loses none of them.
    pub fn append(&mut self, table: &Results, rows: &[Row]) -> Result<(), StudyError> {
        use std::io::Write;
        let io = |source| StudyError::Io { path: self.path.display().to_string(), source };
        self.file.write_all(&table.csv_of(false, rows)).map_err(io)?;
        self.file.sync_data().map_err(io)
    }

    /// Writes the whole sorted `table` to `results` (atomically) and removes the
    /// journal: the rows are then in the table alone.
    pub fn finish(self, results: &Path, table: &Results) -> Result<(), StudyError> {
        write_atomic(results, &table.to_csv())?;
        std::fs::remove_file(&self.path)
            .map_err(|source| StudyError::Io { path: self.path.display().to_string(), source })
    }
}

/// The journal at `path` up to and including its last newline: its whole records only.
fn whole_records(path: &Path) -> Result<String, StudyError> {
    let mut text = jounce_io::read_text(path, RESULTS_LIMIT, "a results journal").map_err(|e| StudyError::Results {
        path: path.display().to_string(),
        line: None,
        reason: e.reason,
    })?;
    text.truncate(text.rfind('\n').map_or(0, |i| i + 1));
    Ok(text)
}
