//! Lines of a live sensor stream: CSV or whitespace-separated numbers (`ax,ay,az[,wx,wy,wz]`,
//! with or without a leading time column, an optional header line of column names), or
//! MotionCal/Adafruit `Raw:ax,ay,az,gx,gy,gz,mx,my,mz` lines.
//!
//! The columns are named as a log file's are ([`crate::io::log`]: `--columns`, else the
//! header, else the width), with the same aliases (`time`, `acc_x`, `gyroX`, …). The layout is
//! fixed by the first line whose cells are all numbers, so a boot banner before the readings
//! is text, not a layout; the header is the text line right before that first reading when it
//! has as many cells. A header that names no accelerometer is refused ([`Line::Refused`]):
//! the stream's order is then not guessed. A later line that does not fit the layout is
//! reported, never fatal.
//!
//! The times of the readings go through a [`Clock`]: one timestamp that breaks the sequence
//! (a lost decimal point) is rejected alone, and a device that restarts its clock starts a new
//! segment whose times continue the log's.

use crate::io::log::{default_columns, find_roles};
use crate::io::table::{shown, shown_number};
use nalgebra::Vector3;
use std::collections::VecDeque;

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
    /// Raw magnetometer reading, when the stream has one.
    pub mag: Option<Vector3<f64>>,
    /// The cells ax, ay, az[, wx, wy, wz][, mx, my, mz] as they arrived.
    pub cells: Vec<String>,
}

/// What a line of the stream is.
#[derive(Clone, Debug, PartialEq)]
pub enum Line {
    /// A reading.
    Sample(Sample),
    /// Blank, a comment (`#…`), the header line, or text before the first reading (a boot
    /// banner).
    Ignored,
    /// A line that is not a reading of the stream's layout, and why.
    Bad(String),
    /// The stream cannot be read as it is (a header without accelerometer columns): the user
    /// must name the columns.
    Refused(String),
}

/// Where each quantity sits in a line.
#[derive(Clone, Debug, PartialEq)]
struct Layout {
    width: usize,
    raw_prefix: bool,
    t: Option<usize>,
    accel: [usize; 3],
    gyro: Option<[usize; 3]>,
    mag: Option<[usize; 3]>,
}

/// Parses the lines of one stream (the layout is learnt from its first reading).
#[derive(Clone, Debug, Default)]
pub struct LineParser {
    /// Names the user gave (`--columns`), in order; `-` skips a column.
    names: Vec<String>,
    layout: Option<Layout>,
    /// The last text line before the first reading, split: the header if it fits.
    last_text: Option<Vec<String>>,
}

/// The stream as a file name in messages.
const STREAM: &str = "the stream";

fn layout_from_names(names: &[String], width: usize, raw_prefix: bool) -> Result<Layout, String> {
    let names: Vec<String> = names
        .iter()
        .map(|n| if n == "-" { String::new() } else { n.clone() })
        .collect();
    let roles = find_roles(STREAM, &names, false).map_err(|e| match e {
        crate::Error::File { message, .. } => message,
        other => other.to_string(),
    })?;
    // find_roles without gyro_only requires the accelerometer's columns.
    let accel = roles.accel.ok_or("no accelerometer columns (ax, ay, az)")?;
    // A name past the line's fields (--columns longer than a Raw: line) would be read from
    // a field that is not there.
    let last = roles
        .t
        .into_iter()
        .chain(accel)
        .chain(roles.gyro.into_iter().flatten())
        .chain(roles.mag.into_iter().flatten())
        .max()
        .unwrap_or(0);
    if last >= width {
        return Err(format!(
            "the columns name {} fields ({}), but the line has {width}",
            last + 1,
            names[last]
        ));
    }
    Ok(Layout {
        width,
        raw_prefix,
        t: roles.t,
        accel,
        gyro: roles.gyro,
        mag: roles.mag,
    })
}

fn split(body: &str) -> Vec<&str> {
    if body.contains(',') {
        body.split(',').map(str::trim).collect()
    } else {
        body.split_ascii_whitespace().collect()
    }
}

fn number(cell: &str) -> Option<f64> {
    cell.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// True when `cells` look like column names (each starts with a letter or `_`).
fn names_like(cells: &[&str]) -> bool {
    cells.iter().all(|c| {
        c.chars()
            .next()
            .is_some_and(|ch| ch.is_alphabetic() || ch == '_')
    })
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

    /// Checks the names given with `--columns` (before any line arrives).
    pub fn check_columns(&self) -> Result<(), String> {
        if self.names.is_empty() {
            return Ok(());
        }
        layout_from_names(&self.names, self.names.len(), false).map(|_| ())
    }

    /// True when `--columns` names a time column.
    pub fn named_time(&self) -> bool {
        !self.names.is_empty()
            && layout_from_names(&self.names, self.names.len(), false).is_ok_and(|l| l.t.is_some())
    }

    /// True once the stream's layout is known and has a time column.
    pub fn has_time(&self) -> Option<bool> {
        self.layout.as_ref().map(|l| l.t.is_some())
    }

    /// True once the layout is known and has a gyroscope.
    pub fn has_gyro(&self) -> bool {
        self.layout.as_ref().is_some_and(|l| l.gyro.is_some())
    }

    /// The names of a reading's [`Sample::cells`] once the layout is known (`ax, ay, az`,
    /// then `wx, wy, wz` and `mx, my, mz` when the stream has them): the columns of the log
    /// that `record` writes after its time.
    pub fn cell_names(&self) -> Option<Vec<&'static str>> {
        let layout = self.layout.as_ref()?;
        let mut names = vec!["ax", "ay", "az"];
        if layout.gyro.is_some() {
            names.extend(["wx", "wy", "wz"]);
        }
        if layout.mag.is_some() {
            names.extend(["mx", "my", "mz"]);
        }
        Some(names)
    }

    /// The layout for the first reading, `cells` (all numbers); else what the line is
    /// (boxed: a [`Line`] is as large as a reading).
    fn learn(&mut self, cells: &[&str], raw_prefix: bool) -> Result<Layout, Box<Line>> {
        let header = self.last_text.take().filter(|h| h.len() == cells.len());
        let names: Vec<String> = if !self.names.is_empty() {
            if !raw_prefix && self.names.len() > cells.len() {
                return Err(Box::new(Line::Bad(format!(
                    "--columns names {} columns but the line has {}",
                    self.names.len(),
                    cells.len()
                ))));
            }
            self.names.clone()
        } else if raw_prefix {
            // MotionCal's order: accelerometer, gyroscope, magnetometer; no time. Its three
            // fields are always logged: a magnetometer not ready yet, or a board without one
            // (Adafruit's sketches), sends 0,0,0, which no magnetometer reads in the Earth's
            // field, so such a line has no reading (the calibration leaves them out, and a
            // magnetometer that never reads is none).
            ["ax", "ay", "az", "wx", "wy", "wz", "mx", "my", "mz"]
                .iter()
                .take(match cells.len() {
                    9.. => 9,
                    6.. => 6,
                    _ => 3,
                })
                .map(|s| s.to_string())
                .collect()
        } else if let Some(header) = header {
            return layout_from_names(&header, cells.len(), false).map_err(|e| {
                Box::new(Line::Refused(format!(
                    "the header '{}' does not say where the accelerometer is ({e}); the \
                     order of the columns is not guessed: name them with --columns (e.g. \
                     t,ax,ay,az,wx,wy,wz)",
                    shown(&header.join(","))
                )))
            });
        } else {
            match default_columns(cells.len()) {
                Some(n) => n.iter().map(|s| s.to_string()).collect(),
                None => {
                    return Err(Box::new(Line::Bad(format!(
                        "{} fields: name the columns with --columns (e.g. t,ax,ay,az)",
                        cells.len()
                    ))));
                }
            }
        };
        layout_from_names(&names, cells.len(), raw_prefix).map_err(|e| Box::new(Line::Refused(e)))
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
        if cells.is_empty() {
            // Only `Raw:` alone gets here (a line cut after its prefix).
            return Line::Bad("a Raw: line without fields".into());
        }
        if self.layout.is_none() {
            if !cells.iter().all(|c| number(c).is_some()) {
                if raw_prefix {
                    return Line::Bad("a Raw: line whose fields are not all numbers".into());
                }
                // Text before the readings: a banner, or the header if a reading follows.
                self.last_text =
                    names_like(&cells).then(|| cells.iter().map(|c| c.to_string()).collect());
                return Line::Ignored;
            }
            match self.learn(&cells, raw_prefix) {
                Ok(layout) => self.layout = Some(layout),
                Err(line) => return *line,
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
        let value = |i: usize| -> Result<f64, String> {
            number(cells[i]).ok_or_else(|| {
                format!(
                    "field {} '{}' is not a finite number",
                    i + 1,
                    shown(cells[i])
                )
            })
        };
        let vector = |idx: [usize; 3]| -> Result<Vector3<f64>, String> {
            Ok(Vector3::new(value(idx[0])?, value(idx[1])?, value(idx[2])?))
        };
        let parsed = (|| -> Result<Sample, String> {
            let t = layout.t.map(value).transpose()?;
            let accel = vector(layout.accel)?;
            let gyro = layout.gyro.map(vector).transpose()?;
            let mag = layout
                .mag
                .map(vector)
                .transpose()?
                .filter(|m| *m != Vector3::zeros());
            let mut idx: Vec<usize> = layout.accel.to_vec();
            idx.extend(layout.gyro.iter().flatten());
            idx.extend(layout.mag.iter().flatten());
            Ok(Sample {
                t,
                accel,
                gyro,
                mag,
                cells: idx.iter().map(|&i| cells[i].to_string()).collect(),
            })
        })();
        match parsed {
            Ok(sample) => Line::Sample(sample),
            Err(e) => Line::Bad(e),
        }
    }
}

/// Steps kept for the median step.
const STEPS: usize = 32;
/// Steps needed before a jump can be told from the rhythm of the stream.
const MIN_STEPS: usize = 8;
/// A step longer than this many median steps (and than [`JUMP_MIN_S`]) breaks the sequence.
const JUMP_STEPS: f64 = 100.0;
/// Shortest step that can break the sequence (s): a serial hiccup is not a jump.
const JUMP_MIN_S: f64 = 1.0;

/// What the clock says of one reading's time.
#[derive(Clone, Debug, PartialEq)]
pub enum Timed {
    /// Accepted at this time on the log's clock (the stream's time, shifted after a
    /// restart), with a note when it starts a new segment.
    At(f64, Option<String>),
    /// Rejected, and why.
    Rejected(String),
}

/// The stream's clock: accepts the readings' times in order, rejecting one time that breaks
/// the sequence (compared with the median step) and starting a new segment when the device
/// restarts its clock. A time that breaks the sequence is held until the next reading says
/// whether it was a glitch (the next continues from before it) or a new segment (the next
/// continues from it), so [`Clock::push`] may return the held reading with the new one.
#[derive(Clone, Debug)]
pub struct Clock<T> {
    steps: VecDeque<f64>,
    /// The last accepted time, on the stream's clock.
    last: Option<f64>,
    /// Added to the stream's times since the last restart.
    offset: f64,
    pending: Option<(f64, T)>,
}

impl<T> Default for Clock<T> {
    fn default() -> Self {
        Clock {
            steps: VecDeque::with_capacity(STEPS),
            last: None,
            offset: 0.0,
            pending: None,
        }
    }
}

impl<T> Clock<T> {
    /// The median of the recent steps (s), None before [`MIN_STEPS`] of them.
    pub fn median_step(&self) -> Option<f64> {
        if self.steps.len() < MIN_STEPS {
            return None;
        }
        let mut s: Vec<f64> = self.steps.iter().copied().collect();
        s.sort_by(f64::total_cmp);
        Some(s[s.len() / 2])
    }

    /// True when `b` follows `a` in the rhythm of the stream.
    fn follows(&self, a: f64, b: f64) -> bool {
        let limit = self
            .median_step()
            .map_or(f64::INFINITY, |m| (JUMP_STEPS * m).max(JUMP_MIN_S));
        b > a && b - a <= limit
    }

    fn accept(&mut self, t: f64, item: T, note: Option<String>, out: &mut Vec<(T, Timed)>) {
        if let Some(last) = self.last
            && note.is_none()
        {
            if self.steps.len() == STEPS {
                self.steps.pop_front();
            }
            self.steps.push_back(t - last);
        }
        self.last = Some(t);
        out.push((item, Timed::At(t + self.offset, note)));
    }

    /// The reading `item` at stream time `t`: what is decided now (in stream order).
    pub fn push(&mut self, t: f64, item: T) -> Vec<(T, Timed)> {
        let mut out = Vec::new();
        if let Some((tp, held)) = self.pending.take() {
            let last = self
                .last
                .expect("a time is held only after one was accepted");
            if self.follows(tp, t) {
                let m = self.median_step().unwrap_or(0.0);
                let note = if tp < last {
                    // The log's time goes on one step after the last reading.
                    self.offset += last + m - tp;
                    format!(
                        "the device's time went back from {} to {}: a restart; the log's \
                         times go on from {}",
                        shown_number(last),
                        shown_number(tp),
                        shown_number(tp + self.offset)
                    )
                } else {
                    format!(
                        "no reading for {} s (from {} to {})",
                        shown_number(tp - last),
                        shown_number(last),
                        shown_number(tp)
                    )
                };
                self.accept(tp, held, Some(note), &mut out);
            } else {
                out.push((
                    held,
                    Timed::Rejected(format!(
                        "time {} breaks the sequence (the readings around it are at {} and {})",
                        shown_number(tp),
                        shown_number(last),
                        shown_number(t)
                    )),
                ));
            }
        }
        match self.last {
            None => self.accept(t, item, None, &mut out),
            Some(last) if self.follows(last, t) => self.accept(t, item, None, &mut out),
            Some(_) if self.median_step().is_some() => self.pending = Some((t, item)),
            Some(last) => out.push((
                item,
                Timed::Rejected(format!(
                    "time {} does not increase (previous sample: {})",
                    shown_number(t),
                    shown_number(last)
                )),
            )),
        }
        out
    }

    /// The stream ended: a held time has nothing after it to confirm it, and is rejected.
    pub fn finish(&mut self) -> Option<(T, Timed)> {
        self.pending.take().map(|(t, item)| {
            (
                item,
                Timed::Rejected(format!(
                    "time {} breaks the sequence, and no reading came after it",
                    shown_number(t)
                )),
            )
        })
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

    /// Found by the fuzz target's corpus test: a `Raw:` line without fields, or with fewer
    /// than --columns names, indexed past its fields.
    #[test]
    fn raw_lines_shorter_than_their_names_are_no_readings() {
        let mut p = LineParser::new(&[]);
        assert!(matches!(p.parse("Raw:"), Line::Bad(m) if m.contains("without fields")));
        let named: Vec<String> = ["t", "ax", "ay", "az", "wx", "wy", "wz"]
            .map(String::from)
            .to_vec();
        let mut p = LineParser::new(&named);
        match p.parse("Raw:1,2,3") {
            Line::Refused(m) => {
                assert!(m.contains("name 7 fields (wz), but the line has 3"), "{m}")
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(p.parse("Raw:"), Line::Bad(_)));
    }

    #[test]
    fn csv_with_header_and_time() {
        let mut p = LineParser::new(&[]);
        assert_eq!(p.parse("t,ax,ay,az"), Line::Ignored);
        let s = sample(p.parse("0.01, 1.5,-2,3\r"));
        assert_eq!(s.t, Some(0.01));
        assert_eq!(s.accel, Vector3::new(1.5, -2.0, 3.0));
        assert_eq!(s.cells, ["1.5", "-2", "3"]);
        assert!(matches!(p.parse("0.02,1,x,3"), Line::Bad(m) if m.contains("'x'")));
        assert!(matches!(p.parse("0.02,1,3"), Line::Bad(m) if m.contains("3 fields")));
    }

    #[test]
    fn motioncal_raw_lines_give_all_three_sensors() {
        let mut p = LineParser::new(&[]);
        let s = sample(p.parse("Raw:-7,12,8190,3,-2,1,250,-31,400"));
        assert_eq!(s.t, None);
        assert_eq!(s.accel, Vector3::new(-7.0, 12.0, 8190.0));
        assert_eq!(s.gyro, Some(Vector3::new(3.0, -2.0, 1.0)));
        assert_eq!(s.mag, Some(Vector3::new(250.0, -31.0, 400.0)));
        assert_eq!(s.cells[6..], ["250", "-31", "400"]);
        assert!(p.has_gyro());
        assert_eq!(p.cell_names().unwrap().len(), 9);
        // A magnetometer not ready yet (or none) sends zeros there: no reading, but the
        // cells are logged, and a later line's reading is one.
        let mut p = LineParser::new(&[]);
        let s = sample(p.parse("Raw:-7,12,8190,3,-2,1,0,0,0"));
        assert_eq!((s.mag, s.cells.len()), (None, 9));
        let s = sample(p.parse("Raw:-7,12,8190,3,-2,1,250,-31,400"));
        assert_eq!(s.mag, Some(Vector3::new(250.0, -31.0, 400.0)));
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
        // A magnetometer without a gyroscope, named: its cells follow the accelerometer's.
        let names: Vec<String> = ["t", "mx", "my", "mz", "ax", "ay", "az"]
            .map(String::from)
            .to_vec();
        let mut p = LineParser::new(&names);
        let s = sample(p.parse("0.5 40 -2 7 1 2 3"));
        assert_eq!((s.gyro, s.mag), (None, Some(Vector3::new(40.0, -2.0, 7.0))));
        assert_eq!(s.cells, ["1", "2", "3", "40", "-2", "7"]);
        assert_eq!(
            p.cell_names().unwrap(),
            ["ax", "ay", "az", "mx", "my", "mz"]
        );
    }

    #[test]
    fn a_banner_is_text_and_the_first_reading_fixes_the_layout() {
        let mut p = LineParser::new(&[]);
        for l in [
            "Adafruit MPU6050 test!",
            "MPU6050 Found!",
            "Gyro range set to: +- 500 deg/s",
        ] {
            assert_eq!(p.parse(l), Line::Ignored, "{l}");
        }
        let s = sample(p.parse("1 2 4100 0.1 0.2 0.3"));
        assert_eq!(s.accel, Vector3::new(1.0, 2.0, 4100.0));
        assert_eq!(s.gyro, Some(Vector3::new(0.1, 0.2, 0.3)));
    }

    #[test]
    fn headers_use_the_file_readers_aliases_and_a_rejected_one_is_not_guessed() {
        let mut p = LineParser::new(&[]);
        assert_eq!(p.parse("gyroX,gyroY,gyroZ,accX,accY,accZ"), Line::Ignored);
        let s = sample(p.parse("0.1,0.2,0.3,1,2,4100"));
        assert_eq!(s.accel, Vector3::new(1.0, 2.0, 4100.0));
        assert_eq!(s.gyro, Some(Vector3::new(0.1, 0.2, 0.3)));
        assert_eq!(s.cells, ["1", "2", "4100", "0.1", "0.2", "0.3"]);
        let mut p = LineParser::new(&[]);
        assert_eq!(p.parse("time,AX,AY,AZ"), Line::Ignored);
        assert_eq!(sample(p.parse("0.5,1,2,3")).t, Some(0.5));
        let mut p = LineParser::new(&[]);
        assert_eq!(p.parse("u,v,w,x,y,z"), Line::Ignored);
        match p.parse("1,2,3,4,5,6") {
            Line::Refused(m) => assert!(m.contains("--columns") && m.contains("u,v,w"), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn control_characters_in_a_bad_cell_are_escaped() {
        let mut p = LineParser::new(&[]);
        sample(p.parse("0.1,1,2,3"));
        match p.parse("0.5,\u{1b}]0;title\u{7},2,3") {
            Line::Bad(m) => {
                assert!(!m.chars().any(char::is_control), "{m:?}");
                assert!(m.contains("\\u{1b}]0;title\\u{7}"), "{m}");
            }
            other => panic!("{other:?}"),
        }
    }

    fn times(clock: &mut Clock<usize>, ts: &[f64]) -> Vec<(usize, Timed)> {
        let mut out = Vec::new();
        for (i, &t) in ts.iter().enumerate() {
            out.extend(clock.push(t, i));
        }
        out.extend(clock.finish());
        out
    }

    #[test]
    fn one_glitched_time_is_rejected_alone() {
        let mut ts: Vec<f64> = (0..40).map(|i| i as f64 * 0.01).collect();
        ts[20] = 20.0e4; // 0.20 with its decimal point lost
        let out = times(&mut Clock::default(), &ts);
        assert_eq!(out.len(), 40);
        for (i, timed) in &out {
            match timed {
                Timed::Rejected(m) => {
                    assert_eq!(*i, 20);
                    assert!(m.contains("200000"), "{m}");
                }
                Timed::At(t, note) => {
                    assert_eq!(*t, ts[*i]);
                    assert!(note.is_none());
                }
            }
        }
        assert_eq!(
            out.iter().map(|o| o.0).collect::<Vec<_>>(),
            (0..40).collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_restart_starts_a_segment_that_continues_the_log() {
        let ts: Vec<f64> = (0..30)
            .map(|i| i as f64 * 0.01)
            .chain((0..30).map(|i| i as f64 * 0.01))
            .collect();
        let out = times(&mut Clock::default(), &ts);
        let at: Vec<f64> = out
            .iter()
            .map(|(_, t)| match t {
                Timed::At(t, _) => *t,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(at.len(), 60);
        // After the restart the log's times go on one step (0.01 s) after 0.29 s.
        assert!((at[30] - 0.30).abs() < 1e-9, "{}", at[30]);
        assert!(at.windows(2).all(|w| w[1] > w[0]));
        assert!(matches!(&out[30].1, Timed::At(_, Some(n)) if n.contains("went back")));
    }

    #[test]
    fn a_pause_is_a_gap_not_a_glitch() {
        let ts: Vec<f64> = (0..20)
            .map(|i| i as f64 * 0.01)
            .chain((0..20).map(|i| 10.0 + i as f64 * 0.01))
            .collect();
        let out = times(&mut Clock::default(), &ts);
        assert!(
            out.iter()
                .all(|(i, t)| matches!(t, Timed::At(x, _) if *x == ts[*i]))
        );
        assert!(matches!(&out[20].1, Timed::At(_, Some(n)) if n.contains("no reading for")));
    }

    #[test]
    fn numbers_beyond_a_sane_range_use_exponents() {
        assert_eq!(shown_number(1e300), "1e300");
        assert_eq!(shown_number(14.99), "14.99");
        assert_eq!(shown_number(-2.5e-7), "-2.5e-7");
    }
}
