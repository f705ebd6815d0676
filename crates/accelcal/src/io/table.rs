//! Tables of numbers read from CSV with a header or from whitespace-separated text without
//! one. Cells are parsed when a column is asked for, so that every error names the file, the
//! line and the column.

use crate::error::{Error, Result};
use nalgebra::Vector3;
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

/// A table: named columns, each row with its line number in the file.
#[derive(Clone, Debug)]
pub struct Table {
    /// The file, as named by the user.
    pub file: String,
    /// Column names (from the header, from `--columns`, or "1", "2", … for headerless text).
    pub columns: Vec<String>,
    /// 1-based line number of every data row.
    lines: Vec<usize>,
    cells: Cells,
}

/// How the cells are held.
#[derive(Clone, Debug)]
enum Cells {
    /// CSV: the text of every row, parsed when a column is asked for (a CSV may hold text
    /// columns, like imucal's `part`).
    Text(Vec<csv::StringRecord>),
    /// Headerless text: numbers only, parsed once at read time (a 51 000-row log is read in a
    /// few milliseconds), row-major. A cell that is not a finite number is stored as NaN and
    /// the first such cell of each column is kept for its error message.
    Numbers {
        values: Vec<f64>,
        first_bad: Vec<Option<(usize, String)>>,
    },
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
        let mut lines = Vec::new();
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
            lines.push(line);
            rows.push(record);
        }
        Ok(Table {
            file: file.to_string(),
            columns,
            lines,
            cells: Cells::Text(rows),
        })
    }

    fn parse_text(file: &str, text: &str) -> Result<Table> {
        // About one number per 8 bytes of text: reserve once instead of growing.
        let mut values = Vec::with_capacity(text.len() / 8 + 1);
        let mut lines = Vec::with_capacity(text.len() / 32 + 1);
        let mut first_bad: Vec<Option<(usize, String)>> = Vec::new();
        let mut width = None;
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            let body = match line.as_bytes().iter().position(|&b| b == b'#') {
                Some(at) => &line[..at],
                None => line,
            };
            let mut count = 0;
            for (col, cell) in body.split_ascii_whitespace().enumerate() {
                let v = match parse_number(cell) {
                    Some(v) if v.is_finite() => v,
                    _ => {
                        if first_bad.len() <= col {
                            first_bad.resize(col + 1, None);
                        }
                        if first_bad[col].is_none() {
                            first_bad[col] = Some((lines.len(), cell.to_string()));
                        }
                        f64::NAN
                    }
                };
                values.push(v);
                count += 1;
            }
            if count == 0 {
                continue;
            }
            match width {
                None => width = Some(count),
                Some(w) if w != count => {
                    return Err(Error::Input {
                        file: file.to_string(),
                        line: line_no,
                        column: (count.min(w) + 1).to_string(),
                        message: format!("{count} fields, but the first row has {w}"),
                    });
                }
                _ => {}
            }
            lines.push(line_no);
        }
        let width = width.unwrap_or(0);
        first_bad.resize(width, None);
        Ok(Table {
            file: file.to_string(),
            columns: (1..=width).map(|k| k.to_string()).collect(),
            lines,
            cells: Cells::Numbers { values, first_bad },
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
        self.lines.len()
    }

    /// True when the table has no data rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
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
        self.lines[row]
    }

    /// The column `name` as finite numbers; an error names the first bad cell.
    pub fn numeric(&self, name: &str) -> Result<Vec<f64>> {
        let col = self.require(name)?;
        let bad = |row: usize, cell: &str| {
            let message = if cell.parse::<f64>().is_ok() {
                format!("'{cell}' is not a finite number")
            } else {
                format!("'{cell}' is not a number")
            };
            Error::Input {
                file: self.file.clone(),
                line: self.lines[row],
                column: name.to_string(),
                message,
            }
        };
        match &self.cells {
            Cells::Numbers { values, first_bad } => {
                if let Some((row, cell)) = &first_bad[col] {
                    return Err(bad(*row, cell));
                }
                let width = self.columns.len();
                Ok(values.iter().skip(col).step_by(width).copied().collect())
            }
            Cells::Text(rows) => rows
                .iter()
                .enumerate()
                .map(|(row, record)| {
                    let cell = record.get(col).unwrap_or("");
                    match cell.parse::<f64>() {
                        Ok(v) if v.is_finite() => Ok(v),
                        _ => Err(bad(row, cell)),
                    }
                })
                .collect(),
        }
    }

    /// The three columns `names` as vectors (e.g. ax, ay, az), None when none of them is
    /// present; having only some of the three is an error.
    pub fn vectors(&self, names: [&str; 3]) -> Result<Option<Vec<Vector3<f64>>>> {
        let present = names.iter().filter(|n| self.has(n)).count();
        if present == 0 {
            return Ok(None);
        }
        if present < 3 {
            let missing: Vec<_> = names.iter().filter(|n| !self.has(n)).copied().collect();
            return Err(Error::File {
                file: self.file.clone(),
                message: format!(
                    "columns {} go together: missing {}",
                    names.join(", "),
                    missing.join(", ")
                ),
            });
        }
        let [x, y, z] = names.map(|n| self.numeric(n));
        let (x, y, z) = (x?, y?, z?);
        Ok(Some(
            (0..x.len())
                .map(|j| Vector3::new(x[j], y[j], z[j]))
                .collect(),
        ))
    }

    /// The column `name` as text cells (CSV tables; a headerless text table holds numbers only).
    pub fn text(&self, name: &str) -> Result<Vec<&str>> {
        let col = self.require(name)?;
        match &self.cells {
            Cells::Text(rows) => Ok(rows.iter().map(|r| r.get(col).unwrap_or("")).collect()),
            Cells::Numbers { .. } => Err(Error::File {
                file: self.file.clone(),
                message: format!(
                    "column '{name}' holds numbers, not labels (a headerless text file)"
                ),
            }),
        }
    }
}

/// Powers of ten that f64 holds exactly.
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a number exactly as `str::parse::<f64>` does, faster for the plain decimals of
/// sensor logs ("-0.43603"): when all digits fit in 2⁵³ and there are at most 22 after the
/// point, mantissa / 10^k is one correctly rounded division of two exact numbers (Clinger's
/// fast path), so the result is bit-identical. Anything else goes to the standard parser.
fn parse_number(cell: &str) -> Option<f64> {
    let bytes = cell.as_bytes();
    let (negative, digits) = match bytes.first() {
        Some(b'-') => (true, &bytes[1..]),
        Some(b'+') => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    let mut mantissa: u64 = 0;
    let mut count = 0usize;
    let mut fraction = None;
    for (i, &b) in digits.iter().enumerate() {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa * 10 + u64::from(b - b'0');
                count += 1;
                if count > 15 {
                    return cell.parse().ok();
                }
            }
            b'.' if fraction.is_none() => fraction = Some(digits.len() - i - 1),
            _ => return cell.parse().ok(),
        }
    }
    if count == 0 {
        return cell.parse().ok();
    }
    let k = fraction.unwrap_or(0);
    if k >= EXACT_POWERS_OF_TEN.len() {
        return cell.parse().ok();
    }
    let v = mantissa as f64 / EXACT_POWERS_OF_TEN[k];
    Some(if negative { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_number_parsing_is_bit_identical_to_the_standard_parser() {
        let cases = [
            "-0.43603",
            "9.11537",
            "0",
            "-0",
            "12",
            "1.",
            ".5",
            "-.25",
            "0.1",
            "0.3",
            "123456789012345",
            "1234567890123456",
            "0.0000000000000000000001",
            "1e-3",
            "-9.8e+0",
            "inf",
            "NaN",
            "",
            "-",
            ".",
            "1.2.3",
            "+7.25",
            "00012.500",
        ];
        for c in cases {
            let want = c.parse::<f64>().ok();
            let got = parse_number(c);
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{c}");
        }
        // Every 5-decimal value of a ±16 g log, as the mpu9150 files print them.
        for i in (-1_600_000..1_600_000).step_by(7) {
            let c = format!("{:.5}", i as f64 / 1e5);
            assert_eq!(
                parse_number(&c).map(f64::to_bits),
                c.parse::<f64>().ok().map(f64::to_bits),
                "{c}"
            );
        }
    }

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
