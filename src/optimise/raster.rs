//! A population raster: an ESRI ASCII grid of persons per cell (the format GIS tools export
//! and `hemiprint footprint` writes its level grids in, `footprint::esri_ascii_grid`).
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
//! keys; `NODATA_value` is optional. Rows run from north to south. A cell holds a number of
//! persons, finite and not negative; a NODATA cell holds nobody. Coordinates are the
//! procedure's (x east, y north, metres).

use std::path::{Path, PathBuf};

/// Largest raster accepted, cells (a guard against a wrong file: a continent at 100 m).
pub const MAX_RASTER_CELLS: usize = 4_000_000;

/// A problem with a population raster.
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
        /// 1-based column (the field's position on its line, counted in fields for cells).
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
}

/// Persons per cell on a regular grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationRaster {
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
    /// Persons, row-major from the north-west corner.
    pub persons: Vec<f64>,
}

/// One populated cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PopulatedCell {
    /// Centre x, m.
    pub x_m: f64,
    /// Centre y, m.
    pub y_m: f64,
    /// Persons.
    pub persons: f64,
}

impl PopulationRaster {
    /// Reads a raster (module documentation).
    pub fn from_file(file: &Path) -> Result<PopulationRaster, RasterError> {
        let text = crate::io::read_text_capped(file, crate::io::MAX_TEXT_FILE_BYTES).map_err(
            |source| RasterError::Io {
                file: file.to_path_buf(),
                source,
            },
        )?;
        PopulationRaster::from_str(&text, file)
    }

    /// Parses the text of a raster; `file` names it in errors.
    pub fn from_str(text: &str, file: &Path) -> Result<PopulationRaster, RasterError> {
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
        for (k, v, line) in &header {
            let known = [
                "ncols",
                "nrows",
                "xllcorner",
                "yllcorner",
                "xllcenter",
                "yllcenter",
                "cellsize",
                "nodata_value",
            ];
            if !known.contains(&k.as_str()) {
                return Err(err(*line, 1, format!("unknown header key `{k}`")));
            }
            if !v.is_finite() {
                return Err(err(*line, 2, format!("{v} is not a finite number")));
            }
        }
        let nodata = get("nodata_value").map(|(_, v, _)| *v);
        let mut persons = Vec::with_capacity(ncols * nrows);
        let rows = first_data.into_iter().chain(lines);
        for (number, line) in rows {
            if line.trim().is_empty() {
                continue;
            }
            let row_start = persons.len();
            for (i, field) in line.split_whitespace().enumerate() {
                let v: f64 = field.parse().map_err(|_| {
                    err(
                        number,
                        i + 1,
                        format!("`{field}` is not a number of persons"),
                    )
                })?;
                let v = if nodata == Some(v) { 0.0 } else { v };
                if !(v.is_finite() && v >= 0.0) {
                    return Err(err(
                        number,
                        i + 1,
                        format!("{v} is not a number of persons (finite, not negative)"),
                    ));
                }
                if persons.len() - row_start == ncols {
                    return Err(err(
                        number,
                        i + 1,
                        format!("more than ncols = {ncols} values on this row"),
                    ));
                }
                persons.push(v);
            }
            if persons.len() - row_start != ncols {
                return Err(err(
                    number,
                    1,
                    format!(
                        "{} values on this row; ncols = {ncols}",
                        persons.len() - row_start
                    ),
                ));
            }
            if persons.len() > ncols * nrows {
                return Err(err(number, 1, format!("more than nrows = {nrows} rows")));
            }
        }
        if persons.len() != ncols * nrows {
            return Err(err(
                text.lines().count(),
                1,
                format!("{} rows of cells; nrows = {nrows}", persons.len() / ncols),
            ));
        }
        Ok(PopulationRaster {
            file: file.to_path_buf(),
            ncols,
            nrows,
            x_west_m,
            y_south_m,
            cell_m,
            persons,
        })
    }

    /// The cells with persons in them, row-major from the north-west corner.
    pub fn populated_cells(&self) -> Vec<PopulatedCell> {
        let mut out = Vec::new();
        for row in 0..self.nrows {
            for col in 0..self.ncols {
                let persons = self.persons[row * self.ncols + col];
                if persons > 0.0 {
                    out.push(PopulatedCell {
                        x_m: self.x_west_m + (col as f64 + 0.5) * self.cell_m,
                        y_m: self.y_south_m + ((self.nrows - 1 - row) as f64 + 0.5) * self.cell_m,
                        persons,
                    });
                }
            }
        }
        out
    }

    /// Everyone in the raster.
    pub fn total_persons(&self) -> f64 {
        self.persons.iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "ncols 3\nnrows 2\nxllcorner -300\nyllcorner 100\ncellsize 100\nNODATA_value -9999\n1 0 2\n-9999 4 0\n";

    #[test]
    fn cells_sit_at_their_centres_north_row_first() {
        let r = PopulationRaster::from_str(TEXT, Path::new("p.asc")).unwrap();
        assert_eq!(r.total_persons(), 7.0);
        let cells = r.populated_cells();
        assert_eq!(cells.len(), 3);
        // North row (y 200..300), first column (x -300..-200).
        assert_eq!(
            (cells[0].x_m, cells[0].y_m, cells[0].persons),
            (-250.0, 250.0, 1.0)
        );
        assert_eq!((cells[1].x_m, cells[1].y_m), (-50.0, 250.0));
        assert_eq!(
            (cells[2].x_m, cells[2].y_m, cells[2].persons),
            (-150.0, 150.0, 4.0)
        );
    }

    #[test]
    fn centre_keys_shift_by_half_a_cell() {
        let t = TEXT.replace("xllcorner -300", "xllcenter -250");
        let r = PopulationRaster::from_str(&t, Path::new("p.asc")).unwrap();
        assert_eq!(r.x_west_m, -300.0);
    }

    #[test]
    fn bad_cells_are_named_by_line_and_column() {
        let t = TEXT.replace("-9999 4 0", "-9999 -4 0");
        let e = PopulationRaster::from_str(&t, Path::new("p.asc")).unwrap_err();
        assert!(e.to_string().starts_with("p.asc:8:2: -4 is not"), "{e}");
        let t = TEXT.replace("1 0 2", "1 0");
        let e = PopulationRaster::from_str(&t, Path::new("p.asc")).unwrap_err();
        assert!(
            e.to_string()
                .contains("p.asc:7:1: 2 values on this row; ncols = 3"),
            "{e}"
        );
        let t = TEXT.replace("-9999 4 0\n", "");
        let e = PopulationRaster::from_str(&t, Path::new("p.asc")).unwrap_err();
        assert!(e.to_string().contains("1 rows of cells; nrows = 2"), "{e}");
        let t = TEXT.replace("cellsize 100", "cellsize 0");
        let e = PopulationRaster::from_str(&t, Path::new("p.asc")).unwrap_err();
        assert!(
            e.to_string().contains("p.asc:5:2: 0 is not a cell size"),
            "{e}"
        );
    }
}
