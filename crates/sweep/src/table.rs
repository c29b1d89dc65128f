//! A sweep's table: one row per case and method, with the case's number,
//! the method, the parameters, the metrics, the status and the error; as
//! CSV and Parquet.

use std::io::{BufWriter, Write};
use std::path::Path;

use vehsim_driver::Method;

/// One row: a case run with one method.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The case's number.
    pub case: u64,
    /// The method.
    pub method: Method,
    /// The parameters, then the metrics, in the table's column order
    /// (`NaN` where a metric has no value: a failed run, a tire that never
    /// lifts off, a method without constraints).
    pub values: Vec<f64>,
    /// Why the run failed (`None`: it did not).
    pub error: Option<String>,
}

impl Row {
    /// `"ok"` or `"failed"`.
    pub fn status(&self) -> &'static str {
        if self.error.is_some() { "failed" } else { "ok" }
    }

    /// Whether two rows hold the same numbers to the bit (`NaN` equal to
    /// `NaN`): what "the same table" means.
    pub fn same(&self, other: &Row) -> bool {
        self.case == other.case
            && self.method == other.method
            && self.error == other.error
            && self.values.len() == other.values.len()
            && self
                .values
                .iter()
                .zip(&other.values)
                .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()))
    }
}

/// A sweep's table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The parameters' and metrics' column names (between `case, method`
    /// and `status, error`).
    pub names: Vec<String>,
    /// How many of [`names`](Self::names) are parameters.
    pub parameters: usize,
    /// The rows, by case and then in the sweep's method order.
    pub rows: Vec<Row>,
}

impl Table {
    /// Every column's name: `case`, `method`, the parameters, the metrics,
    /// `status`, `error`.
    pub fn header(&self) -> Vec<&str> {
        ["case", "method"]
            .into_iter()
            .chain(self.names.iter().map(String::as_str))
            .chain(["status", "error"])
            .collect()
    }

    /// A numeric column by name (a parameter or a metric).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r.values[k]).collect())
    }

    /// Whether two tables hold the same rows to the bit.
    pub fn same(&self, other: &Table) -> bool {
        self.names == other.names
            && self.rows.len() == other.rows.len()
            && self.rows.iter().zip(&other.rows).all(|(a, b)| a.same(b))
    }

    /// Writes the table as CSV: the header, then one line per row. Numbers
    /// are written exactly (they read back to the same bits), a missing
    /// value as an empty field.
    ///
    /// # Errors
    /// The writer's.
    pub fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_header(&self.header(), w)?;
        write_rows(&self.rows, w)
    }

    /// Writes the table as Parquet (Snappy): `case` as UInt64, `method`,
    /// `status` and `error` as strings (`error` null when the run did not
    /// fail), every other column as nullable Float64 (null where the CSV
    /// has an empty field).
    ///
    /// # Errors
    /// The writer's, or Parquet's.
    #[cfg(feature = "parquet")]
    pub fn write_parquet<W: Write + Send>(&self, w: W) -> std::io::Result<()> {
        use std::sync::Arc;

        use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
        use arrow_schema::{DataType, Field, Schema};
        use parquet::arrow::ArrowWriter;
        use parquet::basic::Compression;
        use parquet::file::properties::WriterProperties;

        let mut fields = vec![
            Field::new("case", DataType::UInt64, false),
            Field::new("method", DataType::Utf8, false),
        ];
        fields.extend(self.names.iter().map(|n| Field::new(n, DataType::Float64, true)));
        fields.push(Field::new("status", DataType::Utf8, false));
        fields.push(Field::new("error", DataType::Utf8, true));
        let schema = Arc::new(Schema::new(fields));
        let mut columns: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from_iter_values(self.rows.iter().map(|r| r.case))),
            Arc::new(StringArray::from_iter_values(self.rows.iter().map(|r| r.method.name()))),
        ];
        for k in 0..self.names.len() {
            let values = self.rows.iter().map(|r| Some(r.values[k]).filter(|x| !x.is_nan()));
            columns.push(Arc::new(values.collect::<Float64Array>()));
        }
        columns.push(Arc::new(StringArray::from_iter_values(self.rows.iter().map(Row::status))));
        columns
            .push(Arc::new(self.rows.iter().map(|r| r.error.as_deref()).collect::<StringArray>()));
        let batch =
            RecordBatch::try_new(Arc::clone(&schema), columns).map_err(std::io::Error::other)?;
        let properties = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
        let mut writer =
            ArrowWriter::try_new(w, schema, Some(properties)).map_err(std::io::Error::other)?;
        writer.write(&batch).map_err(std::io::Error::other)?;
        writer.close().map_err(std::io::Error::other)?;
        Ok(())
    }

    /// Reads rows written by [`write_csv`](Self::write_csv) (the resumed
    /// chunks of a sweep) under the `header` they must have.
    ///
    /// # Errors
    /// A message naming the line that does not fit.
    pub(crate) fn read_rows(text: &str, header: &[&str]) -> Result<Vec<Row>, String> {
        let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
        let found: Vec<String> =
            reader.headers().map_err(|e| e.to_string())?.iter().map(str::to_owned).collect();
        if found != header {
            return Err("its header is not this sweep's".to_owned());
        }
        let width = header.len() - 4;
        let mut rows = Vec::new();
        for (line, record) in reader.records().enumerate() {
            let at = |what: &str| format!("line {}: {what}", line + 2);
            let record = record.map_err(|e| at(&e.to_string()))?;
            let field = |k: usize| record.get(k).unwrap_or_default();
            let case = field(0).parse().map_err(|_| at("the case is not a number"))?;
            let method: Method = field(1).parse().map_err(|e: String| at(&e))?;
            let values = (0..width)
                .map(|k| match field(2 + k) {
                    "" => Ok(f64::NAN),
                    x => x.parse::<f64>().map_err(|_| at(&format!("'{x}' is not a number"))),
                })
                .collect::<Result<Vec<f64>, String>>()?;
            let error = match (field(2 + width), field(3 + width)) {
                ("ok", "") => None,
                ("failed", e) => Some(e.to_owned()),
                (s, _) => return Err(at(&format!("unknown status '{s}'"))),
            };
            rows.push(Row { case, method, values, error });
        }
        Ok(rows)
    }
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

pub(crate) fn write_header(header: &[&str], w: &mut dyn Write) -> std::io::Result<()> {
    let fields: Vec<_> = header.iter().map(|h| field(h)).collect();
    writeln!(w, "{}", fields.join(","))
}

pub(crate) fn write_rows(rows: &[Row], w: &mut dyn Write) -> std::io::Result<()> {
    for r in rows {
        write!(w, "{},{}", r.case, r.method.name())?;
        for x in &r.values {
            if x.is_nan() {
                w.write_all(b",")?;
            } else {
                write!(w, ",{x}")?;
            }
        }
        writeln!(w, ",{},{}", r.status(), field(r.error.as_deref().unwrap_or_default()))?;
    }
    Ok(())
}

/// Writes a file through a temporary file in the same folder, renamed into
/// place only when `write` has succeeded and the data is on disk: a failed
/// or interrupted write (a crash, `kill -9`) leaves no partial file and
/// never replaces an earlier good one.
///
/// # Errors
/// The file system's, or `write`'s.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"))?;
    let temp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let mut out = BufWriter::new(std::fs::File::create(&temp)?);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        Table {
            names: vec!["run.speed".into(), "y_B.max".into()],
            parameters: 1,
            rows: vec![
                Row {
                    case: 0,
                    method: Method::Recursive,
                    values: vec![4.0, 0.1 + 0.2],
                    error: None,
                },
                Row {
                    case: 1,
                    method: Method::Cartesian,
                    values: vec![1e-300, f64::NAN],
                    error: Some("cartesian diverged at t = 0.5 s: \"y_B\", far, out".into()),
                },
            ],
        }
    }

    #[test]
    fn csv_reads_back_to_the_same_bits() {
        let t = table();
        let mut out = Vec::new();
        t.write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with(
            "case,method,run.speed,y_B.max,status,error\n0,recursive,4,0.30000000000000004,ok,\n"
        ));
        let rows = Table::read_rows(&text, &t.header()).unwrap();
        assert!(Table { rows, ..t.clone() }.same(&t));
        assert!(Table::read_rows(&text, &["case", "method", "x", "status", "error"]).is_err());
        let bad = text.replace("0.30000000000000004", "0.3x");
        assert_eq!(
            Table::read_rows(&bad, &t.header()).unwrap_err(),
            "line 2: '0.3x' is not a number"
        );
    }

    #[cfg(feature = "parquet")]
    #[test]
    fn parquet_is_written() {
        let mut out = Vec::new();
        table().write_parquet(&mut out).unwrap();
        assert_eq!(&out[..4], b"PAR1");
        assert_eq!(&out[out.len() - 4..], b"PAR1");
    }
}
