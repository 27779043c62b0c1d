//! A raster over the ground: an ESRI ASCII grid (the format GIS tools export and `hemiprint
//! footprint` writes its level grids in), read for the optimiser's population and the
//! carpet's ground map.
//!
//! ```text
//! ncols 4
//! nrows 2
//! xllcorner -2600
//! yllcorner 300
//! cellsize 100
//! NODATA_value -9999
//! 0 12 30 0
//! 5 40 -9999 8
//! ```
//!
//! The header keys are case-insensitive; `xllcenter` / `yllcenter` may replace the corner
//! keys; `NODATA_value` is optional. Rows run from north to south. Coordinates are the
//! procedure's (x east, y north, metres).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Largest raster accepted, cells (a guard against a wrong file: a continent at 100 m).
pub const MAX_RASTER_CELLS: usize = 4_000_000;

/// A problem with a raster file.
#[derive(Debug, thiserror::Error)]
pub enum RasterError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A bad header line or cell.
    #[error("{}:{line}:{column}: {message}", file.display())]
    Value {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column (the field's position on its line).
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
}

/// A regular grid of values, `None` where the file holds NODATA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Raster {
    /// The file it was read from.
    pub file: PathBuf,
    /// Columns (west to east).
    pub ncols: usize,
    /// Rows (north to south).
    pub nrows: usize,
    /// x of the west edge, m.
    pub x_west_m: f64,
    /// y of the south edge, m.
    pub y_south_m: f64,
    /// Cell size, m.
    pub cell_m: f64,
    /// Values, row-major from the north-west corner.
    pub values: Vec<Option<f64>>,
}

impl Raster {
    /// Reads a raster; `check` refuses a cell value with what is wrong with it.
    pub fn from_file(
        file: &Path,
        check: &dyn Fn(f64) -> Result<(), String>,
    ) -> Result<Raster, RasterError> {
        let text = crate::io::read_text_capped(file, crate::io::MAX_TEXT_FILE_BYTES).map_err(
            |source| RasterError::Io {
                file: file.to_path_buf(),
                source,
            },
        )?;
        Raster::parse(&text, file, check)
    }

    /// Parses the text of a raster; `file` names it in errors; `check` refuses a cell value
    /// (NODATA cells are not checked).
    pub fn parse(
        text: &str,
        file: &Path,
        check: &dyn Fn(f64) -> Result<(), String>,
    ) -> Result<Raster, RasterError> {
        let err = |line: usize, column: usize, message: String| RasterError::Value {
            file: file.to_path_buf(),
            line,
            column,
            message,
        };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let mut header: Vec<(String, f64, usize)> = Vec::new();
        let mut first_data: Option<(usize, &str)> = None;
        for (number, line) in lines.by_ref() {
            let trimmed = line.trim();
            if trimmed.is_empty() {
                continue;
            }
            let mut fields = trimmed.split_whitespace();
            let key = fields.next().unwrap_or_default();
            if key.parse::<f64>().is_ok() || key.starts_with('-') {
                first_data = Some((number, line));
                break;
            }
            let value = fields
                .next()
                .ok_or_else(|| err(number, 1, format!("header key `{key}` has no value")))?;
            let parsed: f64 = value.parse().map_err(|_| {
                err(
                    number,
                    2,
                    format!("`{value}` is not a number (header key `{key}`)"),
                )
            })?;
            header.push((key.to_ascii_lowercase(), parsed, number));
        }
        let get = |name: &str| header.iter().find(|(k, _, _)| k == name);
        let count = |name: &str| -> Result<usize, RasterError> {
            let (_, v, line) =
                get(name).ok_or_else(|| err(1, 1, format!("the header has no `{name}`")))?;
            if v.fract() == 0.0 && *v >= 1.0 && *v <= MAX_RASTER_CELLS as f64 {
                Ok(*v as usize)
            } else {
                Err(err(
                    *line,
                    2,
                    format!("{v} is not a count of cells for `{name}`"),
                ))
            }
        };
        let ncols = count("ncols")?;
        let nrows = count("nrows")?;
        if ncols.saturating_mul(nrows) > MAX_RASTER_CELLS {
            return Err(err(
                1,
                1,
                format!("{ncols} x {nrows} cells exceed the limit of {MAX_RASTER_CELLS}"),
            ));
        }
        let (cell_m, cell_line) = get("cellsize")
            .map(|(_, v, line)| (*v, *line))
            .ok_or_else(|| err(1, 1, "the header has no `cellsize`".into()))?;
        if !(cell_m.is_finite() && cell_m > 0.0) {
            return Err(err(
                cell_line,
                2,
                format!("{cell_m} is not a cell size > 0 m"),
            ));
        }
        let edge = |corner: &str, center: &str| -> Result<f64, RasterError> {
            match (get(corner), get(center)) {
                (Some((_, v, _)), None) => Ok(*v),
                (None, Some((_, v, _))) => Ok(*v - 0.5 * cell_m),
                (Some(_), Some((_, _, line))) => Err(err(
                    *line,
                    1,
                    format!("both `{corner}` and `{center}` are given"),
                )),
                (None, None) => Err(err(1, 1, format!("the header has no `{corner}`"))),
            }
        };
        let x_west_m = edge("xllcorner", "xllcenter")?;
        let y_south_m = edge("yllcorner", "yllcenter")?;
        const KNOWN: [&str; 8] = [
            "ncols",
            "nrows",
            "xllcorner",
            "yllcorner",
            "xllcenter",
            "yllcenter",
            "cellsize",
            "nodata_value",
        ];
        for (k, v, line) in &header {
            if !KNOWN.contains(&k.as_str()) {
                return Err(err(*line, 1, format!("unknown header key `{k}`")));
            }
            if !v.is_finite() {
                return Err(err(*line, 2, format!("{v} is not a finite number")));
            }
        }
        let nodata = get("nodata_value").map(|(_, v, _)| *v);
        let mut values = Vec::with_capacity(ncols * nrows);
        for (number, line) in first_data.into_iter().chain(lines) {
            if line.trim().is_empty() {
                continue;
            }
            let row_start = values.len();
            for (i, field) in line.split_whitespace().enumerate() {
                let v: f64 = field
                    .parse()
                    .map_err(|_| err(number, i + 1, format!("`{field}` is not a number")))?;
                if values.len() - row_start == ncols {
                    return Err(err(
                        number,
                        i + 1,
                        format!("more than ncols = {ncols} values on this row"),
                    ));
                }
                if nodata == Some(v) {
                    values.push(None);
                    continue;
                }
                if !v.is_finite() {
                    return Err(err(number, i + 1, format!("{v} is not a finite number")));
                }
                check(v).map_err(|m| err(number, i + 1, format!("{v} is not {m}")))?;
                values.push(Some(v));
            }
            if values.len() - row_start != ncols {
                return Err(err(
                    number,
                    1,
                    format!(
                        "{} values on this row; ncols = {ncols}",
                        values.len() - row_start
                    ),
                ));
            }
            if values.len() > ncols * nrows {
                return Err(err(number, 1, format!("more than nrows = {nrows} rows")));
            }
        }
        if values.len() != ncols * nrows {
            return Err(err(
                text.lines().count(),
                1,
                format!("{} rows of cells; nrows = {nrows}", values.len() / ncols),
            ));
        }
        Ok(Raster {
            file: file.to_path_buf(),
            ncols,
            nrows,
            x_west_m,
            y_south_m,
            cell_m,
            values,
        })
    }

    /// Centre of the cell in row `row` (from the north) and column `col`, m.
    pub fn cell_centre_m(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.x_west_m + (col as f64 + 0.5) * self.cell_m,
            self.y_south_m + ((self.nrows - 1 - row) as f64 + 0.5) * self.cell_m,
        )
    }

    /// The value of the cell that holds `(x, y)` (a point on an edge belongs to the cell to
    /// its north-east); `None` outside the raster or on a NODATA cell.
    pub fn value_at(&self, x_m: f64, y_m: f64) -> Option<f64> {
        let col = ((x_m - self.x_west_m) / self.cell_m).floor();
        let from_south = ((y_m - self.y_south_m) / self.cell_m).floor();
        if !(col >= 0.0 && from_south >= 0.0) {
            return None;
        }
        let (col, from_south) = (col as usize, from_south as usize);
        if col >= self.ncols || from_south >= self.nrows {
            return None;
        }
        self.values[(self.nrows - 1 - from_south) * self.ncols + col]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "ncols 3\nnrows 2\nxllcorner -300\nyllcorner 100\ncellsize 100\nNODATA_value -9999\n1 0 2\n-9999 4 0\n";

    fn any(_: f64) -> Result<(), String> {
        Ok(())
    }

    #[test]
    fn cells_are_found_by_position_north_row_first() {
        let r = Raster::parse(TEXT, Path::new("g.asc"), &any).unwrap();
        // North row (y 200..300), first column (x -300..-200).
        assert_eq!(r.value_at(-250.0, 250.0), Some(1.0));
        assert_eq!(r.value_at(-50.0, 299.0), Some(2.0));
        assert_eq!(r.value_at(-150.0, 150.0), Some(4.0));
        assert_eq!(r.value_at(-250.0, 150.0), None, "NODATA");
        assert_eq!(r.value_at(-301.0, 150.0), None, "outside");
        assert_eq!(r.value_at(-250.0, 300.0), None, "the north edge is outside");
        assert_eq!(r.cell_centre_m(1, 1), (-150.0, 150.0));
    }

    #[test]
    fn centre_keys_shift_by_half_a_cell() {
        let t = TEXT.replace("xllcorner -300", "xllcenter -250");
        let r = Raster::parse(&t, Path::new("g.asc"), &any).unwrap();
        assert_eq!(r.x_west_m, -300.0);
    }

    #[test]
    fn bad_cells_are_named_by_line_and_column() {
        let positive = |v: f64| {
            if v > 0.0 {
                Ok(())
            } else {
                Err("positive".to_string())
            }
        };
        let e = Raster::parse(TEXT, Path::new("g.asc"), &positive).unwrap_err();
        assert!(
            e.to_string().starts_with("g.asc:7:2: 0 is not positive"),
            "{e}"
        );
        let t = TEXT.replace("1 0 2", "1 0");
        let e = Raster::parse(&t, Path::new("g.asc"), &any).unwrap_err();
        assert!(
            e.to_string()
                .contains("g.asc:7:1: 2 values on this row; ncols = 3"),
            "{e}"
        );
        let t = TEXT.replace("-9999 4 0\n", "");
        let e = Raster::parse(&t, Path::new("g.asc"), &any).unwrap_err();
        assert!(e.to_string().contains("1 rows of cells; nrows = 2"), "{e}");
        let t = TEXT.replace("cellsize 100", "cellsize 0");
        let e = Raster::parse(&t, Path::new("g.asc"), &any).unwrap_err();
        assert!(
            e.to_string().contains("g.asc:5:2: 0 is not a cell size"),
            "{e}"
        );
        let t = TEXT.replace("cellsize 100", "cellsize 100\nxllcentre 3");
        let e = Raster::parse(&t, Path::new("g.asc"), &any).unwrap_err();
        assert!(
            e.to_string().contains("unknown header key `xllcentre`"),
            "{e}"
        );
    }
}
