//! Lines of a live sensor stream: CSV or whitespace-separated numbers (`ax,ay,az[,wx,wy,wz]`,
//! with or without a leading time column, an optional header line of column names), or
//! MotionCal/Adafruit `Raw:ax,ay,az,gx,gy,gz,mx,my,mz` lines. The layout is fixed by the
//! first line that parses; a later line that does not fit it is reported, never fatal.

use crate::io::log::default_columns;
use nalgebra::Vector3;

/// One parsed sample, with the text of its numbers as they arrived (so that the log keeps
/// them digit for digit).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time from the stream's `t` column (s), None when it has none.
    pub t: Option<f64>,
    /// Raw accelerometer reading.
    pub accel: Vector3<f64>,
    /// Raw gyroscope reading, when the stream has one.
    pub gyro: Option<Vector3<f64>>,
    /// The cells ax, ay, az[, wx, wy, wz] as they arrived.
    pub cells: Vec<String>,
}

/// What a line of the stream is.
#[derive(Clone, Debug, PartialEq)]
pub enum Line {
    /// A reading.
    Sample(Sample),
    /// Blank, a comment (`#…`), or the header line naming the columns.
    Ignored,
    /// A line that is not a reading of the stream's layout, and why.
    Bad(String),
}

/// Where each quantity sits in a line.
#[derive(Clone, Debug, PartialEq)]
struct Layout {
    width: usize,
    raw_prefix: bool,
    t: Option<usize>,
    accel: [usize; 3],
    gyro: Option<[usize; 3]>,
}

/// Parses the lines of one stream (the layout is learnt from its first good line).
#[derive(Clone, Debug, Default)]
pub struct LineParser {
    /// Names the user gave (`--columns`), in order; `-` skips a column.
    names: Vec<String>,
    layout: Option<Layout>,
    last_t: Option<f64>,
}

fn layout_from_names(names: &[&str], width: usize, raw_prefix: bool) -> Result<Layout, String> {
    let find = |n: &str| names.iter().position(|c| *c == n);
    let triple = |a: &str, b: &str, c: &str| match (find(a), find(b), find(c)) {
        (Some(x), Some(y), Some(z)) => Some([x, y, z]),
        _ => None,
    };
    let accel = triple("ax", "ay", "az")
        .ok_or_else(|| format!("no columns ax, ay, az among {}", names.join(",")))?;
    Ok(Layout {
        width,
        raw_prefix,
        t: find("t"),
        accel,
        gyro: triple("wx", "wy", "wz"),
    })
}

fn split(body: &str) -> Vec<&str> {
    if body.contains(',') {
        body.split(',').map(str::trim).collect()
    } else {
        body.split_ascii_whitespace().collect()
    }
}

impl LineParser {
    /// A parser; `columns` names the columns in order as `--columns` does (empty: the
    /// header line's names, or the default names for the width, as for a log file).
    pub fn new(columns: &[String]) -> LineParser {
        LineParser {
            names: columns.to_vec(),
            ..LineParser::default()
        }
    }

    /// True once the stream's layout is known and has a time column.
    pub fn has_time(&self) -> Option<bool> {
        self.layout.as_ref().map(|l| l.t.is_some())
    }

    /// True once the layout is known and has a gyroscope.
    pub fn has_gyro(&self) -> bool {
        self.layout.as_ref().is_some_and(|l| l.gyro.is_some())
    }

    /// Parses one line (without its line break).
    pub fn parse(&mut self, line: &str) -> Line {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            return Line::Ignored;
        }
        let (raw_prefix, body) = match line.strip_prefix("Raw:") {
            Some(rest) => (true, rest),
            None => (false, line),
        };
        let cells = split(body);
        if self.layout.is_none() {
            let header = !raw_prefix
                && self.names.is_empty()
                && cells
                    .iter()
                    .all(|c| c.chars().next().is_some_and(|ch| ch.is_ascii_alphabetic()));
            if header {
                return match layout_from_names(&cells, cells.len(), false) {
                    Ok(layout) => {
                        self.layout = Some(layout);
                        Line::Ignored
                    }
                    Err(e) => Line::Bad(format!("a header line, but {e}")),
                };
            }
            let names: Vec<String> = if !self.names.is_empty() {
                self.names.clone()
            } else if raw_prefix {
                // MotionCal's order: accelerometer, gyroscope, magnetometer; no time.
                ["ax", "ay", "az", "wx", "wy", "wz"]
                    .iter()
                    .take(if cells.len() >= 6 { 6 } else { 3 })
                    .map(|s| s.to_string())
                    .collect()
            } else {
                match default_columns(cells.len()) {
                    Some(n) => n.iter().map(|s| s.to_string()).collect(),
                    None => {
                        return Line::Bad(format!(
                            "{} fields: name the columns with --columns (e.g. t,ax,ay,az)",
                            cells.len()
                        ));
                    }
                }
            };
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            if !raw_prefix && names.len() > cells.len() {
                return Line::Bad(format!(
                    "--columns names {} columns but the line has {}",
                    names.len(),
                    cells.len()
                ));
            }
            match layout_from_names(&names, cells.len(), raw_prefix) {
                Ok(layout) => self.layout = Some(layout),
                Err(e) => return Line::Bad(e),
            }
        }
        let layout = self.layout.as_ref().expect("layout learnt above");
        if raw_prefix != layout.raw_prefix || cells.len() != layout.width {
            return Line::Bad(format!(
                "{} fields{}, but the stream's lines have {}{}",
                cells.len(),
                if raw_prefix { " after Raw:" } else { "" },
                layout.width,
                if layout.raw_prefix { " after Raw:" } else { "" }
            ));
        }
        let number = |i: usize| -> Result<f64, String> {
            cells[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("field {} '{}' is not a finite number", i + 1, cells[i]))
        };
        let vector = |idx: [usize; 3]| -> Result<Vector3<f64>, String> {
            Ok(Vector3::new(
                number(idx[0])?,
                number(idx[1])?,
                number(idx[2])?,
            ))
        };
        let parsed = (|| -> Result<Sample, String> {
            let t = layout.t.map(number).transpose()?;
            let accel = vector(layout.accel)?;
            let gyro = layout.gyro.map(vector).transpose()?;
            let mut idx: Vec<usize> = layout.accel.to_vec();
            idx.extend(layout.gyro.iter().flatten());
            Ok(Sample {
                t,
                accel,
                gyro,
                cells: idx.iter().map(|&i| cells[i].to_string()).collect(),
            })
        })();
        match parsed {
            Ok(sample) => {
                if let (Some(t), Some(last)) = (sample.t, self.last_t)
                    && t <= last
                {
                    return Line::Bad(format!(
                        "time {t} does not increase (previous sample: {last})"
                    ));
                }
                if sample.t.is_some() {
                    self.last_t = sample.t;
                }
                Line::Sample(sample)
            }
            Err(e) => Line::Bad(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(l: Line) -> Sample {
        match l {
            Line::Sample(s) => s,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn csv_with_header_and_time() {
        let mut p = LineParser::new(&[]);
        assert_eq!(p.parse("t,ax,ay,az"), Line::Ignored);
        let s = sample(p.parse("0.01, 1.5,-2,3\r"));
        assert_eq!(s.t, Some(0.01));
        assert_eq!(s.accel, Vector3::new(1.5, -2.0, 3.0));
        assert_eq!(s.cells, ["1.5", "-2", "3"]);
        assert!(matches!(p.parse("0.005,1,2,3"), Line::Bad(m) if m.contains("does not increase")));
        assert!(matches!(p.parse("0.02,1,x,3"), Line::Bad(m) if m.contains("'x'")));
        assert!(matches!(p.parse("0.02,1,3"), Line::Bad(m) if m.contains("3 fields")));
    }

    #[test]
    fn motioncal_raw_lines_give_accelerometer_and_gyroscope() {
        let mut p = LineParser::new(&[]);
        let s = sample(p.parse("Raw:-7,12,8190,3,-2,1,250,-31,400"));
        assert_eq!(s.t, None);
        assert_eq!(s.accel, Vector3::new(-7.0, 12.0, 8190.0));
        assert_eq!(s.gyro, Some(Vector3::new(3.0, -2.0, 1.0)));
        assert!(p.has_gyro());
        assert!(matches!(p.parse("Cal1:0,0,0"), Line::Bad(_)));
        assert!(matches!(p.parse("1 2 3 4 5 6 7 8 9"), Line::Bad(m) if m.contains("after Raw:")));
    }

    #[test]
    fn headerless_widths_and_named_columns() {
        let mut p = LineParser::new(&[]);
        assert_eq!(sample(p.parse("1 2 3")).t, None);
        assert_eq!(p.has_time(), Some(false));
        let names: Vec<String> = ["-", "t", "ax", "ay", "az"].map(String::from).to_vec();
        let mut p = LineParser::new(&names);
        let s = sample(p.parse("9 0.5 1 2 3"));
        assert_eq!((s.t, s.accel.z), (Some(0.5), 3.0));
    }
}
