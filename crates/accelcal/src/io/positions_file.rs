//! Positions files (SPEC §9): one row per static position with the mean raw output
//! `ax, ay, az`, optionally its standard errors `sx, sy, sz` and the known orientation
//! `ux, uy, uz` (g).

use super::table::{Format, Table};
use super::write::write_new;
use crate::error::{Error, Result};
use crate::positions::{Position, Positions};
use std::fmt::Write;
use std::path::Path;

/// Positions from a table with the columns of a positions file.
pub fn positions_from_table(table: &Table) -> Result<Positions> {
    let n = table
        .vectors(["ax", "ay", "az"])?
        .ok_or_else(|| Error::File {
            file: table.file.clone(),
            message: "a positions file needs the columns ax, ay, az".into(),
        })?;
    if n.is_empty() {
        return Err(Error::File {
            file: table.file.clone(),
            message: "no positions (the file has a header but no rows)".into(),
        });
    }
    let se = table.vectors(["sx", "sy", "sz"])?;
    if let Some(se) = &se
        && let Some(j) = se.iter().position(|s| s.iter().any(|v| *v <= 0.0))
    {
        return Err(Error::Input {
            file: table.file.clone(),
            line: table.line(j),
            column: "sx/sy/sz".into(),
            message: "standard errors must be positive".into(),
        });
    }
    let known = table.vectors(["ux", "uy", "uz"])?;
    Ok(Positions {
        items: (0..n.len())
            .map(|j| Position {
                n: n[j],
                se: se.as_ref().map(|s| s[j]),
                known: known.as_ref().map(|k| k[j]),
            })
            .collect(),
    })
}

/// Reads a positions file (CSV with a header).
pub fn read_positions(path: &Path) -> Result<Positions> {
    positions_from_table(&Table::read(path, Format::Csv)?)
}

/// The CSV text of a positions file, with the standard errors and orientations when every
/// position has them. Numbers are written with 17 significant digits (round-trip exact).
pub fn positions_csv(positions: &Positions) -> String {
    let with_se = positions.standard_errors().is_some();
    let with_known = positions.known().is_some();
    let mut out = String::from("ax,ay,az");
    if with_se {
        out.push_str(",sx,sy,sz");
    }
    if with_known {
        out.push_str(",ux,uy,uz");
    }
    out.push('\n');
    for p in &positions.items {
        let mut cells: Vec<f64> = p.n.iter().copied().collect();
        if let (true, Some(s)) = (with_se, p.se) {
            cells.extend(s.iter());
        }
        if let (true, Some(k)) = (with_known, p.known) {
            cells.extend(k.iter());
        }
        let row: Vec<String> = cells.iter().map(|v| format!("{v:.17e}")).collect();
        let _ = writeln!(out, "{}", row.join(","));
    }
    out
}

/// Writes a positions file (refusing to overwrite unless `force`).
pub fn write_positions(path: &Path, positions: &Positions, force: bool) -> Result<()> {
    write_new(path, positions_csv(positions).as_bytes(), force)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn parse(text: &str) -> Result<Positions> {
        positions_from_table(&Table::parse("p.csv", text, Format::Csv)?)
    }

    #[test]
    fn round_trip_is_exact() {
        let p = Positions {
            items: vec![Position {
                n: Vector3::new(701.1234567890123, -1e-7, 3.0),
                se: Some(Vector3::new(0.007, 0.007, 0.007)),
                known: Some(Vector3::new(0.0, std::f64::consts::FRAC_1_SQRT_2, 0.5)),
            }],
        };
        assert_eq!(parse(&positions_csv(&p)).unwrap(), p);
    }

    #[test]
    fn incomplete_column_groups_and_missing_columns_are_errors() {
        let e = parse("ax,ay\n1,2\n").unwrap_err().to_string();
        assert!(e.contains("missing az"), "{e}");
        let e = parse("ax,ay,az,ux\n1,2,3,0\n").unwrap_err().to_string();
        assert!(e.contains("missing uy, uz"), "{e}");
        let e = parse("t,x\n1,2\n").unwrap_err().to_string();
        assert!(e.contains("needs the columns ax, ay, az"), "{e}");
        let e = parse("ax,ay,az\n").unwrap_err().to_string();
        assert!(e.contains("no positions"), "{e}");
    }

    #[test]
    fn non_positive_standard_errors_are_refused() {
        let e = parse("ax,ay,az,sx,sy,sz\n1,2,3,0.1,0,0.1\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.csv:2:"), "{e}");
    }
}
