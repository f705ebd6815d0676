//! Tables of numbers read from CSV with a header or from whitespace-separated text without
//! one. Cells are parsed when a column is asked for, so that every error names the file, the
//! line and the column.

use crate::error::{Error, Result};
use std::path::Path;

/// How a table file is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Guess: a first line containing letters is a CSV header, otherwise whitespace text.
    Auto,
    /// Comma-separated with a header line.
    Csv,
    /// Whitespace-separated numbers, no header (e.g. imu_tk's `t x y z`).
    Text,
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Format::Auto),
            "csv" => Ok(Format::Csv),
            "text" => Ok(Format::Text),
            _ => Err(format!("unknown format '{s}' (expected csv, text or auto)")),
        }
    }
}

/// A table: named columns of text cells, each row with its line number in the file.
#[derive(Clone, Debug)]
pub struct Table {
    /// The file, as named by the user.
    pub file: String,
    /// Column names (from the header, from `--columns`, or "1", "2", … for headerless text).
    pub columns: Vec<String>,
    rows: Vec<(usize, csv::StringRecord)>,
}

impl Table {
    /// Reads `path` in `format`.
    pub fn read(path: &Path, format: Format) -> Result<Table> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| Error::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Table::parse(&file, &text, format)
    }

    /// Parses `text` (the content of `file`) in `format`.
    pub fn parse(file: &str, text: &str, format: Format) -> Result<Table> {
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))
            .ok_or_else(|| Error::File {
                file: file.to_string(),
                message: "the file is empty".into(),
            })?;
        let format = match format {
            Format::Auto
                if first
                    .chars()
                    .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E') =>
            {
                Format::Csv
            }
            Format::Auto if first.contains(',') => Format::Csv,
            Format::Auto => Format::Text,
            f => f,
        };
        match format {
            Format::Csv => Table::parse_csv(file, text),
            _ => Table::parse_text(file, text),
        }
    }

    fn parse_csv(file: &str, text: &str) -> Result<Table> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let columns: Vec<String> = reader
            .headers()
            .map_err(|e| Error::File {
                file: file.to_string(),
                message: format!("cannot read the header: {e}"),
            })?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line() as usize);
                Error::Input {
                    file: file.to_string(),
                    line,
                    column: "-".into(),
                    message: format!("{e}"),
                }
            })?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            if record.iter().all(str::is_empty) {
                continue;
            }
            rows.push((line, record));
        }
        Ok(Table {
            file: file.to_string(),
            columns,
            rows,
        })
    }

    fn parse_text(file: &str, text: &str) -> Result<Table> {
        let mut rows = Vec::new();
        let mut width = None;
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            let body = line.split('#').next().unwrap_or("").trim();
            if body.is_empty() {
                continue;
            }
            let record: csv::StringRecord = body.split_whitespace().collect();
            match width {
                None => width = Some(record.len()),
                Some(w) if w != record.len() => {
                    return Err(Error::Input {
                        file: file.to_string(),
                        line: line_no,
                        column: (record.len().min(w) + 1).to_string(),
                        message: format!("{} fields, but the first row has {w}", record.len()),
                    });
                }
                _ => {}
            }
            rows.push((line_no, record));
        }
        let columns = (1..=width.unwrap_or(0)).map(|k| k.to_string()).collect();
        Ok(Table {
            file: file.to_string(),
            columns,
            rows,
        })
    }

    /// Renames the columns in order (the `--columns` option); `-` leaves a column unnamed so
    /// it is skipped. Fewer names than columns leave the rest as they were.
    pub fn rename(&mut self, names: &[String]) -> Result<()> {
        if names.len() > self.columns.len() {
            return Err(Error::File {
                file: self.file.clone(),
                message: format!(
                    "--columns names {} columns but the file has {}",
                    names.len(),
                    self.columns.len()
                ),
            });
        }
        for (col, name) in self.columns.iter_mut().zip(names) {
            *col = if name == "-" {
                String::new()
            } else {
                name.clone()
            };
        }
        Ok(())
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when the table has no data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// True when a column of this name exists.
    pub fn has(&self, name: &str) -> bool {
        self.index(name).is_some()
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    fn require(&self, name: &str) -> Result<usize> {
        self.index(name).ok_or_else(|| Error::File {
            file: self.file.clone(),
            message: format!(
                "no column '{name}' (columns: {})",
                self.columns
                    .iter()
                    .filter(|c| !c.is_empty())
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })
    }

    /// Line number in the file of data row `row`.
    pub fn line(&self, row: usize) -> usize {
        self.rows[row].0
    }

    /// The column `name` as finite numbers; an error names the first bad cell.
    pub fn numeric(&self, name: &str) -> Result<Vec<f64>> {
        let col = self.require(name)?;
        let mut out = Vec::with_capacity(self.rows.len());
        for (line, record) in &self.rows {
            let cell = record.get(col).unwrap_or("");
            let bad = |message: String| Error::Input {
                file: self.file.clone(),
                line: *line,
                column: name.to_string(),
                message,
            };
            let v: f64 = cell
                .parse()
                .map_err(|_| bad(format!("'{cell}' is not a number")))?;
            if !v.is_finite() {
                return Err(bad(format!("'{cell}' is not a finite number")));
            }
            out.push(v);
        }
        Ok(out)
    }

    /// The column `name` as text cells.
    pub fn text(&self, name: &str) -> Result<Vec<&str>> {
        let col = self.require(name)?;
        Ok(self
            .rows
            .iter()
            .map(|(_, r)| r.get(col).unwrap_or(""))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_file_line_and_column() {
        let t = Table::parse("p.csv", "ax,ay,az\n1,2,3\n4,x,6\n", Format::Auto).unwrap();
        assert_eq!(t.numeric("ax").unwrap(), vec![1.0, 4.0]);
        let e = t.numeric("ay").unwrap_err().to_string();
        assert_eq!(e, "p.csv:3: column 'ay': 'x' is not a number");
        let e = t.numeric("wx").unwrap_err().to_string();
        assert!(e.contains("no column 'wx'"), "{e}");
    }

    #[test]
    fn nan_and_infinity_are_rejected() {
        let t = Table::parse("p.csv", "ax\n1\nNaN\n", Format::Csv).unwrap();
        assert!(t.numeric("ax").unwrap_err().to_string().contains("p.csv:3"));
        let t = Table::parse("p.csv", "ax\ninf\n", Format::Csv).unwrap();
        assert!(t.numeric("ax").is_err());
    }

    #[test]
    fn headerless_text_gets_numbered_columns_and_can_be_renamed() {
        let mut t = Table::parse("l.txt", "0.0 1 2 3\n0.01  4 5 6\n", Format::Auto).unwrap();
        assert_eq!(t.columns, ["1", "2", "3", "4"]);
        t.rename(&["t".into(), "-".into(), "ay".into()]).unwrap();
        assert_eq!(t.numeric("ay").unwrap(), vec![2.0, 5.0]);
        assert!(!t.has("2"));
        let ragged = Table::parse("l.txt", "1 2 3\n4 5\n", Format::Text).unwrap_err();
        assert!(ragged.to_string().starts_with("l.txt:2:"), "{ragged}");
    }

    #[test]
    fn exponent_notation_is_not_mistaken_for_a_header() {
        let t = Table::parse("l.txt", "1e-3 2E+1\n", Format::Auto).unwrap();
        assert_eq!(t.numeric("2").unwrap(), vec![20.0]);
    }

    #[test]
    fn empty_files_are_an_error() {
        assert!(Table::parse("e.csv", "", Format::Auto).is_err());
        assert!(Table::parse("e.csv", "\n  \n", Format::Auto).is_err());
    }
}
