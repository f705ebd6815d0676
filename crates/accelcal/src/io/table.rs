//! Tables of numbers read from CSV or from whitespace-separated text, with or without a header,
//! after any lines of metadata. One streaming scanner serves both layouts, so a CSV is read as
//! fast as text and no file is held in memory whole; rows of numbers are parsed straight from
//! the bytes (the text path only serves headers, labels and errors) by `fast-float2`
//! (correctly rounded, so bit-identical to the standard parser, and several times faster).
//! Every error names the file, the line and the column.

use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::io::{BufRead, Read};
use std::path::Path;

/// How a table file is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Guess from the first line of the table: commas make it CSV, otherwise whitespace.
    Auto,
    /// Comma-separated.
    Csv,
    /// Whitespace-separated (e.g. imu_tk's `t x y z`).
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

/// How to find the table in a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The layout; None guesses it.
    pub format: Option<Format>,
    /// Lines before the table (header or first row) to skip whatever they hold; None finds
    /// the table by itself: the first line followed by a row of numbers with as many fields.
    pub skip_rows: Option<usize>,
}

/// The line in the file of every data row, held as the runs of consecutive lines (a log has
/// one run unless it has blank or comment lines), so that it costs nothing per sample.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LineNumbers {
    /// (first row, its line) of every run of consecutive lines.
    runs: Vec<(usize, usize)>,
    len: usize,
}

impl LineNumbers {
    /// Rows numbered from line `first` on, one per line.
    pub fn consecutive(first: usize, len: usize) -> LineNumbers {
        LineNumbers {
            runs: if len > 0 {
                vec![(0, first)]
            } else {
                Vec::new()
            },
            len,
        }
    }

    /// Appends the next row, found on `line`.
    pub fn push(&mut self, line: usize) {
        let next = self.runs.last().map(|&(row, l)| l + (self.len - row));
        if next != Some(line) {
            self.runs.push((self.len, line));
        }
        self.len += 1;
    }

    /// The line of row `row` (rows past the end continue the last run).
    pub fn get(&self, row: usize) -> usize {
        let k = self.runs.partition_point(|&(r, _)| r <= row);
        match k.checked_sub(1) {
            Some(k) => self.runs[k].1 + (row - self.runs[k].0),
            None => row + 1,
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Keeps the first `n` rows.
    pub fn truncate(&mut self, n: usize) {
        self.runs.retain(|&(row, _)| row < n);
        self.len = self.len.min(n);
    }

    /// Removes rows `range` (the later rows keep their lines).
    pub fn remove(&mut self, range: std::ops::Range<usize>) {
        let lines: Vec<usize> = (0..self.len)
            .filter(|r| !range.contains(r))
            .map(|r| self.get(r))
            .collect();
        *self = LineNumbers::default();
        for l in lines {
            self.push(l);
        }
    }
}

impl FromIterator<usize> for LineNumbers {
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Self {
        let mut lines = LineNumbers::default();
        for l in iter {
            lines.push(l);
        }
        lines
    }
}

/// Longest piece of a cell echoed in a message: a 10 MB field must not flood the terminal.
const SHOWN_CHARS: usize = 40;

/// `cell` cut to a readable length for a message, its control characters escaped (`\u{1b}`),
/// so that text from a file or a device cannot drive the terminal it is shown on.
pub fn shown(cell: &str) -> String {
    let (kept, cut) = match cell.char_indices().nth(SHOWN_CHARS) {
        Some((at, _)) => (&cell[..at], true),
        None => (cell, false),
    };
    let mut text: String = kept
        .chars()
        .map(|c| {
            if c.is_control() {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect();
    if cut {
        text += &format!("… ({} bytes)", cell.len());
    }
    text
}

/// `x` for a message: plain decimals in a readable range, exponent notation beyond it (a
/// number of 300 digits says nothing to a reader).
pub fn shown_number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` with `decimals` decimals for a message, in exponent notation from a million on (a
/// corrupt reading of 1e300 would otherwise print 300 digits).
pub fn shown_fixed(x: f64, decimals: usize) -> String {
    if !x.is_finite() || x.abs() < 1e6 {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Parses a number as `str::parse::<f64>` does (same results to the bit), by `fast-float2`.
pub(crate) fn parse_number(cell: &str) -> Option<f64> {
    fast_float2::parse::<f64, _>(cell).ok()
}

/// A cell that is not a finite number, as an error naming where it is.
pub(crate) fn bad_cell(file: &str, line: usize, column: &str, cell: &str) -> Error {
    let message = if cell.is_empty() {
        "the cell is empty".to_string()
    } else if parse_number(cell).is_some() {
        format!("'{}' is not a finite number", shown(cell))
    } else {
        format!("'{}' is not a number", shown(cell))
    };
    Error::Input {
        file: file.to_string(),
        line,
        column: shown(column),
        message,
    }
}

/// Lines looked at for the start of the table before giving up.
const PREAMBLE_MAX: usize = 200;

/// How the cells of a line are separated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Delimiter {
    Comma,
    Whitespace,
}

/// Splits `line` into trimmed cells; `owned` holds unquoted copies of quoted CSV cells.
fn split<'a>(
    line: &'a str,
    delimiter: Delimiter,
    out: &mut Vec<&'a str>,
    owned: &'a mut Vec<String>,
) {
    out.clear();
    match delimiter {
        Delimiter::Whitespace => {
            let body = line.split('#').next().unwrap_or("");
            out.extend(body.split_ascii_whitespace());
        }
        Delimiter::Comma if !line.contains('"') => out.extend(line.split(',').map(str::trim_ascii)),
        Delimiter::Comma => {
            // Quoted cells ("a, b" or "x""y"): unquote into owned strings.
            owned.clear();
            let mut cell = String::new();
            let mut quoted = false;
            let mut chars = line.chars().peekable();
            while let Some(c) = chars.next() {
                match c {
                    '"' if quoted && chars.peek() == Some(&'"') => {
                        cell.push('"');
                        chars.next();
                    }
                    '"' => quoted = !quoted,
                    ',' if !quoted => owned.push(std::mem::take(&mut cell).trim().to_string()),
                    c => cell.push(c),
                }
            }
            owned.push(cell.trim().to_string());
            out.extend(owned.iter().map(String::as_str));
        }
    }
}

/// What receives the table as it is scanned.
pub(crate) trait Rows {
    /// The column names (from the header, or "1", "2", … without one) and whether there was a
    /// header.
    /// False stops the scan (only the header was wanted).
    fn header(&mut self, file: &str, columns: Vec<String>, has_header: bool) -> Result<bool>;
    /// One data row found on `line`.
    fn row(&mut self, file: &str, line: usize, cells: &[&str]) -> Result<()>;
    /// True while the receiver takes rows of numbers without their text ([`Rows::numbers`]).
    fn takes_numbers(&self) -> bool;
    /// One data row of finite numbers found on `line` (only while [`Rows::takes_numbers`]).
    fn numbers(&mut self, line: usize, values: &[f64]);
    /// Room for `rows` more rows (first estimated from the file's size, so that a long log is
    /// not copied as its columns grow; then before each block): Err when the memory is not
    /// there, which the reader reports in words instead of aborting.
    fn reserve(&mut self, rows: usize) -> std::result::Result<(), ()>;
}

/// What the scanner skipped before the table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Preamble {
    /// Lines skipped before the table that were not blank (metadata, comments).
    pub skipped: usize,
    /// The first of them (line, text cut to a readable length).
    pub first: Option<(usize, String)>,
    /// The line of the header, when the table has one.
    pub header_line: Option<usize>,
    /// Of the lines skipped, the comments (`#…`), which need no --skip-rows.
    pub comments: usize,
    /// True when --skip-rows said how many lines to skip.
    pub told: bool,
    /// What was read from a binary log (ULog, bag, MCAP), instead of a table.
    pub source: Option<super::read::Source>,
}

impl Preamble {
    /// A sentence for the user about the skipped lines other than comments, None when there
    /// were none or --skip-rows said how many.
    pub fn note(&self, file: &str) -> Option<String> {
        if self.told {
            return None;
        }
        let (line, text) = self.first.as_ref()?;
        let n = self.skipped - self.comments;
        Some(format!(
            "{file}: skipped {n} line{} before the table (line {line}: '{text}'); use \
             --skip-rows N to say how many",
            if n == 1 { "" } else { "s" }
        ))
    }
}

/// One line of the file, decoded.
fn decode<'a>(file: &str, line_no: usize, bytes: &'a [u8]) -> Result<&'a str> {
    let mut bytes = bytes;
    while let Some((b'\n' | b'\r', rest)) = bytes.split_last() {
        bytes = rest;
    }
    let text = std::str::from_utf8(bytes).map_err(|e| Error::File {
        file: file.to_string(),
        message: format!(
            "line {line_no}, byte {}: not valid UTF-8 text (a binary file, or text in another \
             encoding: save it as UTF-8)",
            e.valid_up_to() + 1
        ),
    })?;
    Ok(if line_no == 1 {
        text.strip_prefix('\u{feff}').unwrap_or(text)
    } else {
        text
    })
}

/// `v` emptied, with its allocation kept for cells of another lifetime.
fn recycle<'b>(mut v: Vec<&str>) -> Vec<&'b str> {
    v.clear();
    v.into_iter().map(|_| "").collect()
}

/// The cells of `text` (a line of the table), or None for a line without any.
fn cells_of<'a>(text: &'a str, delimiter: Delimiter, owned: &'a mut Vec<String>) -> Vec<&'a str> {
    let mut cells = Vec::new();
    split(text, delimiter, &mut cells, owned);
    cells
}

/// True when every cell is a number (a data row, not a header or metadata).
fn numeric(cells: &[&str]) -> bool {
    !cells.is_empty() && cells.iter().all(|c| parse_number(c).is_some())
}

/// Bytes of the file read and parsed at a time.
const BLOCK: usize = 1 << 18;
/// Buffers reused from line to line.
#[derive(Default)]
struct Scratch {
    values: Vec<f64>,
    cells: Vec<&'static str>,
}

/// The shape of the table once its start is found.
struct Shape {
    delimiter: Delimiter,
    width: usize,
    has_header: bool,
}

impl Shape {
    /// The line at the start of `bytes` as a row of finite numbers, parsed straight from the
    /// bytes, and where the next line starts; None for anything else (a blank line, a comment,
    /// a quote, an empty or non-finite cell, the wrong width, text that is not UTF-8), which
    /// the text path then reads or names in its error.
    fn numbers_at(&self, bytes: &[u8], out: &mut Vec<f64>) -> Option<usize> {
        out.clear();
        let space = |b: u8| matches!(b, b' ' | b'\t' | b'\r');
        let end_of_line =
            |i: usize| (i == bytes.len() || bytes[i] == b'\n').then(|| (i + 1).min(bytes.len()));
        let skip_space = |mut i: usize| {
            while i < bytes.len() && space(bytes[i]) {
                i += 1;
            }
            i
        };
        let mut i = skip_space(0);
        loop {
            let (value, len) = fast_float2::parse_partial::<f64, _>(&bytes[i..]).ok()?;
            if !value.is_finite() || out.len() == self.width {
                return None;
            }
            out.push(value);
            i = skip_space(i + len);
            if let Some(next) = end_of_line(i) {
                return (out.len() == self.width).then_some(next);
            }
            match self.delimiter {
                // Cells are separated by the spaces just skipped.
                Delimiter::Whitespace if space(bytes[i - 1]) => {}
                Delimiter::Comma if bytes[i] == b',' => i = skip_space(i + 1),
                _ => return None,
            }
        }
    }

    /// Reads the line at the start of `bytes` (line `line` of the file) into `rows` and
    /// returns where the next line starts.
    fn line(
        &self,
        file: &str,
        rows: &mut dyn Rows,
        line: usize,
        bytes: &[u8],
        scratch: &mut Scratch,
    ) -> Result<usize> {
        if rows.takes_numbers()
            && let Some(next) = self.numbers_at(bytes, &mut scratch.values)
        {
            rows.numbers(line, &scratch.values);
            return Ok(next);
        }
        let next = bytes
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |k| k + 1);
        // ASCII trimming: a Unicode space around a number is not a number anyway.
        let text = decode(file, line, &bytes[..next])?.trim_ascii();
        if !text.is_empty() && !text.starts_with('#') {
            self.emit(file, rows, line, text, &mut scratch.cells)?;
        }
        Ok(next)
    }

    /// Reads the whole lines `block` (the first is line `*line_no` + 1) into `rows`.
    fn block(
        &self,
        file: &str,
        rows: &mut dyn Rows,
        block: &[u8],
        line_no: &mut usize,
        scratch: &mut Scratch,
    ) -> Result<()> {
        let mut at = 0;
        while at < block.len() {
            *line_no += 1;
            at += self.line(file, rows, *line_no, &block[at..], scratch)?;
        }
        Ok(())
    }

    /// Splits the data line `text` and hands it to `rows`; a row of the wrong width is an error.
    fn emit(
        &self,
        file: &str,
        rows: &mut dyn Rows,
        line: usize,
        text: &str,
        spare: &mut Vec<&'static str>,
    ) -> Result<()> {
        let mut owned = Vec::new();
        let mut cells = recycle(std::mem::take(spare));
        split(text, self.delimiter, &mut cells, &mut owned);
        if cells.is_empty() {
            return Ok(());
        }
        if cells.len() != self.width {
            return Err(Error::Input {
                file: file.to_string(),
                line,
                column: (cells.len().min(self.width) + 1).to_string(),
                message: format!(
                    "{} cells, but the {} has {}",
                    cells.len(),
                    if self.has_header {
                        "header"
                    } else {
                        "first row"
                    },
                    self.width
                ),
            });
        }
        rows.row(file, line, &cells)?;
        *spare = recycle(cells);
        Ok(())
    }
}

/// Longest line before the table (bytes).
const MAX_HEAD_LINE: usize = 1 << 20;

/// The error of a reader that cannot get the memory for the rows after line `line`.
fn out_of_memory(file: &str, line: usize) -> Error {
    Error::File {
        file: file.to_string(),
        message: format!(
            "out of memory after line {line}: the file is larger than this computer can hold \
             (split it, or free memory)"
        ),
    }
}

/// Reads the table in `input` (the content of `file`) into `rows`.
pub(crate) fn scan(
    file: &str,
    (mut input, size): (impl BufRead, Option<u64>),
    opts: &ReadOptions,
    rows: &mut dyn Rows,
) -> Result<Preamble> {
    let format = opts.format.unwrap_or(Format::Auto);
    let delimiter_of = |line: &str| match format {
        Format::Csv => Delimiter::Comma,
        Format::Text => Delimiter::Whitespace,
        Format::Auto if line.contains(',') => Delimiter::Comma,
        Format::Auto => Delimiter::Whitespace,
    };
    let io = |error| Error::Io {
        path: file.into(),
        error,
    };
    let mut buf = Vec::new();
    let mut consumed = 0u64;
    let mut line_no = 0usize;
    let mut preamble = Preamble {
        told: opts.skip_rows.is_some(),
        ..Preamble::default()
    };
    let skip = |preamble: &mut Preamble, line: usize, text: &str| {
        preamble.skipped += 1;
        preamble.first.get_or_insert((line, shown(text)));
    };
    // Find the table: the first line followed by a numeric row of as many cells (or, with
    // --skip-rows, the first non-blank line after the skipped ones).
    let mut candidate: Option<(usize, String)> = None;
    let (start_line, start, second) = loop {
        buf.clear();
        // A line before the table is short (a header, metadata): a longer one is no log's.
        let read = (&mut input)
            .take(MAX_HEAD_LINE as u64 + 1)
            .read_until(b'\n', &mut buf)
            .map_err(io)?;
        if buf.len() > MAX_HEAD_LINE {
            return Err(Error::File {
                file: file.to_string(),
                message: format!(
                    "line {}: more than {} MiB without a line break before the table: not a \
                     log of readings",
                    line_no + 1,
                    MAX_HEAD_LINE >> 20
                ),
            });
        }
        if read == 0 {
            match candidate {
                Some((l, text)) => break (l, text, None),
                None => {
                    return Err(Error::File {
                        file: file.to_string(),
                        message: if preamble.skipped == 0 {
                            "the file is empty".into()
                        } else {
                            "the file holds no table (only comments or skipped lines)".into()
                        },
                    });
                }
            }
        }
        line_no += 1;
        consumed += buf.len() as u64;
        let text = decode(file, line_no, &buf)?.trim();
        if text.contains('\r') {
            return Err(Error::File {
                file: file.to_string(),
                message: format!(
                    "line {line_no} holds carriage returns (\\r) inside it: lines that end in \
                     \\r alone (old Mac text) read as one line; convert them first with \
                     tr '\\r' '\\n' < {file} > NEW"
                ),
            });
        }
        if opts.skip_rows.is_some_and(|n| line_no <= n) {
            if !text.is_empty() {
                skip(&mut preamble, line_no, text);
            }
            continue;
        }
        if text.is_empty() {
            continue;
        }
        if text.starts_with('#') {
            preamble.skipped += 1;
            preamble.comments += 1;
            continue;
        }
        // A row of numbers starts the table (a headerless one, or the row after a header).
        if opts.skip_rows.is_some()
            || (candidate.is_none()
                && numeric(&cells_of(text, delimiter_of(text), &mut Vec::new())))
        {
            break (line_no, text.to_string(), None);
        }
        if let Some((l, prev)) = candidate.take() {
            let d = delimiter_of(&prev);
            let (mut o1, mut o2) = (Vec::new(), Vec::new());
            let head = cells_of(&prev, d, &mut o1);
            let next = cells_of(text, d, &mut o2);
            // A header (or first row) and a data row: as many cells, and the second has more
            // numbers than the first, numbers in most of its cells (a label column like imucal's
            // `part` is allowed; `Firmware: 1.2` is not a row).
            let count = |c: &[&str]| c.iter().filter(|x| parse_number(x).is_some()).count();
            if next.len() == head.len()
                && count(&next) > count(&head)
                && 2 * count(&next) > next.len()
            {
                break (l, prev, Some((line_no, text.to_string())));
            }
            skip(&mut preamble, l, &prev);
            if preamble.skipped > PREAMBLE_MAX {
                return Err(Error::File {
                    file: file.to_string(),
                    message: format!(
                        "no table in the first {PREAMBLE_MAX} lines (a header or row followed \
                         by rows of numbers with as many cells): give the number of lines \
                         before it with --skip-rows N"
                    ),
                });
            }
        }
        candidate = Some((line_no, text.to_string()));
    };
    let delimiter = delimiter_of(&start);
    let mut owned = Vec::new();
    let first = cells_of(&start, delimiter, &mut owned);
    let shape = Shape {
        delimiter,
        width: first.len(),
        has_header: !numeric(&first),
    };
    if shape.has_header {
        preamble.header_line = Some(start_line);
        let names: Vec<String> = first
            .iter()
            .map(|c| c.trim_matches('"').trim().to_string())
            .collect();
        for (i, a) in names.iter().enumerate() {
            if let Some(b) = names[..i]
                .iter()
                .find(|b| !a.is_empty() && b.eq_ignore_ascii_case(a))
            {
                return Err(Error::File {
                    file: file.to_string(),
                    message: format!(
                        "line {start_line}: the header has two columns named '{}' ('{}' and \
                         '{}'): rename one",
                        shown(a),
                        shown(b),
                        shown(a)
                    ),
                });
            }
        }
        if !rows.header(file, names, true)? {
            return Ok(preamble);
        }
    } else if !rows.header(
        file,
        (1..=shape.width).map(|k| k.to_string()).collect(),
        false,
    )? {
        return Ok(preamble);
    }
    if let Some(size) = size {
        let row = second.as_ref().map_or(&start, |(_, text)| text);
        rows.reserve((size.saturating_sub(consumed) / (row.len() as u64 + 1)) as usize + 2)
            .map_err(|()| out_of_memory(file, line_no))?;
    }
    let mut scratch = Scratch::default();
    if !shape.has_header {
        shape.emit(file, rows, start_line, &start, &mut scratch.cells)?;
    }
    if let Some((l, text)) = &second {
        shape.emit(file, rows, *l, text, &mut scratch.cells)?;
    }
    // The body, a block of whole lines at a time; `block` starts with the unfinished line
    // left over from the one before.
    let mut block = Vec::with_capacity(BLOCK);
    loop {
        // A line longer than a block doubles the read, so that it costs linear time.
        let wanted = BLOCK.max(block.len()) as u64;
        block
            .try_reserve(wanted as usize)
            .map_err(|_| out_of_memory(file, line_no))?;
        let eof = (&mut input)
            .take(wanted)
            .read_to_end(&mut block)
            .map_err(io)?
            == 0;
        if block.is_empty() {
            break;
        }
        let end = match block.iter().rposition(|&b| b == b'\n') {
            _ if eof => block.len(),
            Some(k) => k + 1,
            None => continue,
        };
        let lines = block[..end].iter().filter(|&&b| b == b'\n').count() + 1;
        rows.reserve(lines)
            .map_err(|()| out_of_memory(file, line_no))?;
        shape.block(file, rows, &block[..end], &mut line_no, &mut scratch)?;
        block.drain(..end);
    }
    Ok(preamble)
}

/// One column of a table: numbers (NaN where a cell is not a finite number, the first such
/// cell kept for its message) and, once a cell is not a number at all, the text of every cell
/// (label columns like imucal's `part`).
#[derive(Clone, Debug, Default)]
struct Column {
    values: Vec<f64>,
    first_bad: Option<(usize, String)>,
    text: Option<Vec<String>>,
}

/// A table: named columns, each row with its line number in the file.
#[derive(Clone, Debug)]
pub struct Table {
    /// The file, as named by the user.
    pub file: String,
    /// Column names (from the header, from `--columns`, or "1", "2", … without a header).
    pub columns: Vec<String>,
    /// True when the file had a header line.
    pub has_header: bool,
    /// What was skipped before the table.
    pub preamble: Preamble,
    lines: LineNumbers,
    cells: Vec<Column>,
    head_only: bool,
}

impl Rows for Table {
    fn header(&mut self, _file: &str, columns: Vec<String>, has_header: bool) -> Result<bool> {
        self.cells = vec![Column::default(); columns.len()];
        self.columns = columns;
        self.has_header = has_header;
        Ok(!self.head_only)
    }

    fn takes_numbers(&self) -> bool {
        // A label column keeps the text of every cell.
        self.cells.iter().all(|c| c.text.is_none())
    }

    fn reserve(&mut self, rows: usize) -> std::result::Result<(), ()> {
        for col in &mut self.cells {
            col.values.try_reserve(rows).map_err(|_| ())?;
            if let Some(text) = &mut col.text {
                text.try_reserve(rows).map_err(|_| ())?;
            }
        }
        Ok(())
    }

    fn numbers(&mut self, line: usize, values: &[f64]) {
        self.lines.push(line);
        for (col, &v) in self.cells.iter_mut().zip(values) {
            col.values.push(v);
        }
    }

    fn row(&mut self, _file: &str, line: usize, cells: &[&str]) -> Result<()> {
        let row = self.lines.len();
        self.lines.push(line);
        for (col, cell) in self.cells.iter_mut().zip(cells) {
            let v = parse_number(cell);
            let finite = v.filter(|v| v.is_finite());
            col.values.push(finite.unwrap_or(f64::NAN));
            if finite.is_none() && col.first_bad.is_none() {
                col.first_bad = Some((row, cell.to_string()));
            }
            if v.is_none() && col.text.is_none() {
                col.text = Some(col.values[..row].iter().map(f64::to_string).collect());
            }
            if let Some(text) = &mut col.text {
                text.push(cell.to_string());
            }
        }
        Ok(())
    }
}

impl Table {
    fn empty(file: &str) -> Table {
        Table {
            file: file.to_string(),
            columns: Vec::new(),
            has_header: false,
            preamble: Preamble::default(),
            lines: LineNumbers::default(),
            cells: Vec::new(),
            head_only: false,
        }
    }

    /// A table of numbers in memory: the columns `names` with their `values` (each as long as
    /// `lines`, the rows' line or message numbers), as if read from `file` with a header.
    pub fn from_columns(
        file: &str,
        names: Vec<String>,
        values: Vec<Vec<f64>>,
        lines: LineNumbers,
    ) -> Table {
        let mut table = Table::empty(file);
        table.has_header = true;
        table.columns = names;
        table.lines = lines;
        table.cells = values
            .into_iter()
            .map(|values| Column {
                values,
                ..Column::default()
            })
            .collect();
        table
    }

    /// Reads only the header of `path` (or the numbered columns of a headerless file) and
    /// what precedes it: enough to tell a log from a positions file without reading it all.
    pub fn read_head(path: &Path, opts: &ReadOptions) -> Result<Table> {
        let file = path.display().to_string();
        let mut table = Table::empty(&file);
        table.head_only = true;
        table.preamble = scan(&file, open(path)?, opts, &mut table)?;
        Ok(table)
    }

    /// Reads `path` in `format`.
    pub fn read(path: &Path, format: Format) -> Result<Table> {
        Table::read_with(
            path,
            &ReadOptions {
                format: Some(format),
                skip_rows: None,
            },
        )
    }

    /// Reads `path` as `opts` say.
    pub fn read_with(path: &Path, opts: &ReadOptions) -> Result<Table> {
        let file = path.display().to_string();
        let input = open(path)?;
        let mut table = Table::empty(&file);
        table.preamble = scan(&file, input, opts, &mut table)?;
        Ok(table)
    }

    /// Parses `text` (the content of `file`) in `format`.
    pub fn parse(file: &str, text: &str, format: Format) -> Result<Table> {
        let mut table = Table::empty(file);
        let opts = ReadOptions {
            format: Some(format),
            skip_rows: None,
        };
        let input = (text.as_bytes(), Some(text.len() as u64));
        table.preamble = scan(file, input, &opts, &mut table)?;
        Ok(table)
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

    /// True when a column of this name exists (names compare without regard to case).
    pub fn has(&self, name: &str) -> bool {
        self.index(name).is_some()
    }

    /// The index of the column called `name` (without regard to case).
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns
            .iter()
            .position(|c| !c.is_empty() && c.eq_ignore_ascii_case(name))
    }

    /// The one column called by any of `aliases` (e.g. ax, acc_x, accel_x), None when none
    /// is; two columns answering to them are an error.
    pub fn find(&self, aliases: &[&str]) -> Result<Option<usize>> {
        find_in(&self.file, &self.columns, aliases)
    }

    /// The named columns, for a message.
    pub fn column_list(&self) -> String {
        self.columns
            .iter()
            .filter(|c| !c.is_empty())
            .map(|c| shown(c))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn require(&self, name: &str) -> Result<usize> {
        self.index(name).ok_or_else(|| Error::File {
            file: self.file.clone(),
            message: format!("no column '{name}' (columns: {})", self.column_list()),
        })
    }

    /// Line number in the file of data row `row`.
    pub fn line(&self, row: usize) -> usize {
        self.lines.get(row)
    }

    /// The line numbers of all rows.
    pub fn lines(&self) -> &LineNumbers {
        &self.lines
    }

    /// Column `col` (an index) as finite numbers; an error names the first bad cell.
    pub fn numeric_at(&self, col: usize) -> Result<Vec<f64>> {
        let c = &self.cells[col];
        if let Some((row, cell)) = &c.first_bad {
            return Err(bad_cell(
                &self.file,
                self.line(*row),
                &self.columns[col],
                cell,
            ));
        }
        Ok(c.values.clone())
    }

    /// The column `name` as finite numbers; an error names the first bad cell.
    pub fn numeric(&self, name: &str) -> Result<Vec<f64>> {
        self.numeric_at(self.require(name)?)
    }

    /// The three columns `cols` (indices) as vectors.
    pub fn vectors_at(&self, cols: [usize; 3]) -> Result<Vec<Vector3<f64>>> {
        let [x, y, z] = cols.map(|c| self.numeric_at(c));
        let (x, y, z) = (x?, y?, z?);
        Ok((0..x.len())
            .map(|j| Vector3::new(x[j], y[j], z[j]))
            .collect())
    }

    /// The three columns answering to `names` (each a list of aliases, the first the
    /// canonical name) as vectors, None when none of them is present; having only some of the
    /// three is an error.
    pub fn vectors_of(&self, names: [&[&str]; 3]) -> Result<Option<Vec<Vector3<f64>>>> {
        let found = [
            self.find(names[0])?,
            self.find(names[1])?,
            self.find(names[2])?,
        ];
        match found {
            [None, None, None] => Ok(None),
            [Some(x), Some(y), Some(z)] => self.vectors_at([x, y, z]).map(Some),
            _ => {
                let missing: Vec<&str> = (0..3)
                    .filter(|&k| found[k].is_none())
                    .map(|k| names[k][0])
                    .collect();
                Err(Error::File {
                    file: self.file.clone(),
                    message: format!(
                        "columns {}, {}, {} go together: missing {} (columns: {})",
                        names[0][0],
                        names[1][0],
                        names[2][0],
                        missing.join(", "),
                        self.column_list()
                    ),
                })
            }
        }
    }

    /// The three columns `names` as vectors (e.g. ax, ay, az), None when none of them is
    /// present; having only some of the three is an error.
    pub fn vectors(&self, names: [&str; 3]) -> Result<Option<Vec<Vector3<f64>>>> {
        self.vectors_of([&[names[0]], &[names[1]], &[names[2]]])
    }

    /// The column `name` as text cells (a label column; a column of numbers only is an
    /// error, since labels are words).
    pub fn text(&self, name: &str) -> Result<Vec<&str>> {
        let col = self.require(name)?;
        match &self.cells[col].text {
            Some(t) => Ok(t.iter().map(String::as_str).collect()),
            None => Err(Error::File {
                file: self.file.clone(),
                message: format!("column '{}' holds numbers, not labels", shown(name)),
            }),
        }
    }
}

/// The one of `columns` called by any of `aliases` (without regard to case), None when none
/// is; two columns answering to them are an error naming both.
pub fn find_in(file: &str, columns: &[String], aliases: &[&str]) -> Result<Option<usize>> {
    let found: Vec<usize> = (0..columns.len())
        .filter(|&i| {
            let c = &columns[i];
            !c.is_empty() && aliases.iter().any(|a| c.eq_ignore_ascii_case(a))
        })
        .collect();
    match found[..] {
        [] => Ok(None),
        [i] => Ok(Some(i)),
        _ => Err(Error::File {
            file: file.to_string(),
            message: format!(
                "columns {} both mean {}: drop one with --columns (- skips a column)",
                found
                    .iter()
                    .map(|&i| format!("'{}'", shown(&columns[i])))
                    .collect::<Vec<_>>()
                    .join(" and "),
                aliases[0]
            ),
        }),
    }
}

/// Opens `path` for buffered reading. A character device or a FIFO (a serial port, a
/// terminal, `/dev/zero`, a named pipe) is refused: it may never end, and a live sensor is
/// `accelcal record`'s to read.
pub(crate) fn open(path: &Path) -> Result<(std::io::BufReader<std::fs::File>, Option<u64>)> {
    use std::os::unix::fs::FileTypeExt;
    if let Ok(kind) = std::fs::metadata(path).map(|m| m.file_type())
        && (kind.is_char_device() || kind.is_fifo() || kind.is_socket())
    {
        return Err(Error::File {
            file: path.display().to_string(),
            message: format!(
                "is a {}, not a file: a stream may never end. To record a sensor's stream, \
                 use `accelcal record --port DEV` (or `record -` for a pipe); save a stream to \
                 a file first to read it here",
                if kind.is_char_device() {
                    "character device"
                } else if kind.is_fifo() {
                    "named pipe (FIFO)"
                } else {
                    "socket"
                }
            ),
        });
    }
    let f = std::fs::File::open(path).map_err(|error| Error::Io {
        path: path.to_path_buf(),
        error,
    })?;
    // The size of a regular file (not of a pipe or a device) sizes the columns.
    let size = f.metadata().ok().filter(|m| m.is_file()).map(|m| m.len());
    Ok((std::io::BufReader::with_capacity(1 << 16, f), size))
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

    /// The rows of `text` as an independent reader sees them: (line, numbers) of every line
    /// that is not blank or a comment, split on whitespace or commas, by the standard parser.
    fn reference_rows(text: &str, comma: bool) -> Vec<(usize, Vec<f64>)> {
        text.lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
            .map(|(n, l)| {
                let cells: Vec<&str> = if comma {
                    l.split(',').map(str::trim).collect()
                } else {
                    l.split_whitespace().collect()
                };
                (n, cells.iter().map(|c| c.parse::<f64>().unwrap()).collect())
            })
            .collect()
    }

    fn rows_of(t: &Table) -> Vec<(usize, Vec<f64>)> {
        (0..t.len())
            .map(|r| {
                let values = (0..t.columns.len())
                    .map(|c| t.numeric_at(c).unwrap()[r])
                    .collect();
                (t.line(r), values)
            })
            .collect()
    }

    /// A log of several blocks, with what real logs hold between their rows: CRLF endings,
    /// tabs, blank and comment lines, signs, exponents, a line longer than a block.
    fn awkward_log(comma: bool) -> String {
        let sep = if comma { " , " } else { "\t " };
        let mut text = String::new();
        for i in 0..40_000u32 {
            let x = f64::from(i) * 0.37 - 5000.0;
            let row = [
                format!("{:.3}", f64::from(i) * 0.01),
                format!("{x:+.6}"),
                format!("{:.7e}", x * 3378.0),
                format!("{}", i % 7),
            ];
            text += &row.join(sep);
            text += match i % 5 {
                0 => "\r\n",
                1 => "  \n",
                _ => "\n",
            };
            if i % 9_999 == 17 {
                text += "\n# a comment between rows\n\n";
            }
            if i == 25_000 {
                text += &format!("# {}\n", "x".repeat(3 * BLOCK));
            }
        }
        text
    }

    #[test]
    fn rows_read_straight_from_the_bytes_match_an_independent_reader() {
        for comma in [false, true] {
            let text = awkward_log(comma);
            assert!(text.len() > 4 * BLOCK);
            let format = if comma { Format::Csv } else { Format::Text };
            let header = if comma { "t,a,b,c" } else { "t a b c" };
            let t = Table::parse("log", &format!("{header}\n{text}"), format).unwrap();
            let mut want = reference_rows(&text, comma);
            for (line, _) in &mut want {
                *line += 1; // the header
            }
            let got = rows_of(&t);
            assert_eq!(got.len(), 40_000);
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g.0, w.0);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&g.1), bits(&w.1), "line {}", w.0);
            }
        }
    }

    #[test]
    fn a_bad_cell_blocks_into_a_log_is_named_by_its_line() {
        let mut text = awkward_log(false);
        let at = text.match_indices('\n').nth(30_000).unwrap().0 + 1;
        text.insert_str(at, "1 2 3x 4\n");
        let line = text[..at].matches('\n').count() + 1;
        let t = Table::parse("log.txt", &text, Format::Text).unwrap();
        let e = t.numeric_at(2).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("log.txt:{line}: column '3': '3x' is not a number")
        );
        // A row of the wrong width, and a NaN, far into the file.
        let wide = text.replacen("1 2 3x 4\n", "1 2 3 4 5\n", 1);
        let e = Table::parse("log.txt", &wide, Format::Text)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(&format!("log.txt:{line}: ")), "{e}");
        assert!(e.contains("5 cells, but the first row has 4"), "{e}");
        let nan = text.replacen("1 2 3x 4\n", "1 2 NaN 4\n", 1);
        let t = Table::parse("log.txt", &nan, Format::Text).unwrap();
        let e = t.numeric_at(2).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("log.txt:{line}: column '3': 'NaN' is not a finite number")
        );
    }

    #[test]
    fn a_label_column_keeps_its_text_after_rows_of_numbers() {
        let t = Table::parse("s.csv", "x,part\n1,2\n3,4\n5,top\n7,8\n", Format::Csv).unwrap();
        assert_eq!(t.numeric("x").unwrap(), vec![1.0, 3.0, 5.0, 7.0]);
        assert_eq!(t.text("part").unwrap(), vec!["2", "4", "top", "8"]);
    }
}
