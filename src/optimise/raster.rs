//! A population raster: persons per cell on an ESRI ASCII grid ([`crate::domain::Raster`]);
//! a cell holds a number of persons, finite and not negative; a NODATA cell holds nobody.

use crate::domain::{Raster, RasterError};
use std::path::Path;

/// Persons per cell on a regular grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PopulationRaster {
    /// The grid (`None`: NODATA, nobody).
    pub grid: Raster,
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

fn persons(v: f64) -> Result<(), String> {
    if v >= 0.0 {
        Ok(())
    } else {
        Err("a number of persons (not negative)".into())
    }
}

impl PopulationRaster {
    /// Reads a raster of persons.
    pub fn from_file(file: &Path) -> Result<PopulationRaster, RasterError> {
        Ok(PopulationRaster {
            grid: Raster::from_file(file, &persons)?,
        })
    }

    /// Parses the text of a raster of persons; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<PopulationRaster, RasterError> {
        Ok(PopulationRaster {
            grid: Raster::parse(text, file, &persons)?,
        })
    }

    /// The cells with persons in them, row-major from the north-west corner.
    pub fn populated_cells(&self) -> Vec<PopulatedCell> {
        let g = &self.grid;
        let mut out = Vec::new();
        for row in 0..g.nrows {
            for col in 0..g.ncols {
                if let Some(persons) = g.values[row * g.ncols + col].filter(|p| *p > 0.0) {
                    let (x_m, y_m) = g.cell_centre_m(row, col);
                    out.push(PopulatedCell { x_m, y_m, persons });
                }
            }
        }
        out
    }

    /// Everyone in the raster.
    pub fn total_persons(&self) -> f64 {
        self.grid.values.iter().flatten().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn populated_cells_sit_at_their_centres_and_refuse_negative_persons() {
        let text = "ncols 3\nnrows 2\nxllcorner -300\nyllcorner 100\ncellsize 100\nNODATA_value -9999\n1 0 2\n-9999 4 0\n";
        let r = PopulationRaster::parse(text, Path::new("p.asc")).unwrap();
        assert_eq!(r.total_persons(), 7.0);
        let cells = r.populated_cells();
        assert_eq!(cells.len(), 3);
        assert_eq!(
            (cells[0].x_m, cells[0].y_m, cells[0].persons),
            (-250.0, 250.0, 1.0)
        );
        assert_eq!(
            (cells[2].x_m, cells[2].y_m, cells[2].persons),
            (-150.0, 150.0, 4.0)
        );
        let e =
            PopulationRaster::parse(&text.replace("-9999 4 0", "-9999 -4 0"), Path::new("p.asc"))
                .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("p.asc:8:2: -4 is not a number of persons"),
            "{e}"
        );
    }
}
