//! The `inspect --plots` job: the database's key coverage and one hemisphere's directivity
//! coverage as figures.

use crate::acoustics::levels::{a_weighted_level_db, energy_sum_db};
use crate::database::Database;
use crate::report::ReportError;
use crate::report::database::{
    DirectionPoint, directivity_coverage_figure, key_coverage_figure, support_map_figure,
};
use crate::validation::SupportMap;
use std::path::{Path, PathBuf};

/// Why the inspect figures cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum InspectPlotError {
    /// The folder cannot be created.
    #[error("{path}: {source}")]
    Folder {
        /// Folder.
        path: PathBuf,
        /// OS error.
        source: std::io::Error,
    },
    /// A figure failed.
    #[error(transparent)]
    Figure(#[from] ReportError),
    /// No such hemisphere.
    #[error("--hemisphere {index}: the database has {count} hemispheres")]
    NoHemisphere {
        /// Asked.
        index: usize,
        /// Available.
        count: usize,
    },
}

/// Writes `key_coverage.png` and `hemisphere_N.png` into `dir` (each through a temporary
/// file and a rename); `hemisphere` defaults to the hemisphere with most samples.
pub fn write_plots(
    db: &Database,
    dir: &Path,
    hemisphere: Option<usize>,
) -> Result<Vec<PathBuf>, InspectPlotError> {
    if let crate::database::DatabaseKind::Doc32(set) = &db.kind {
        return write_doc32_plots(db, set, dir, hemisphere);
    }
    let index = hemisphere_to_draw(hemisphere, db.hemispheres.len(), |i| {
        db.hemispheres[i].samples.len()
    })?;
    make_folder(dir)?;
    let keys: Vec<[f64; 3]> = db.hemispheres.iter().map(|h| h.keys).collect();
    let key_file = dir.join("key_coverage.png");
    draw_atomically(&key_file, |tmp| {
        key_coverage_figure(
            tmp,
            &format!("{}: emission keys", db.meta.campaign_name),
            &keys,
        )
    })?;
    let mut files = vec![key_file];
    if let Some(h) = db.hemispheres.get(index) {
        let points: Vec<DirectionPoint> = h
            .samples
            .iter()
            .map(|s| {
                let levels: Vec<f64> = s.levels_db.iter().map(|&l| l as f64).collect();
                DirectionPoint {
                    theta3_deg: s.theta3_deg as f64,
                    phi3_deg: s.phi3_deg as f64,
                    oaspl_db: energy_sum_db(&levels),
                }
            })
            .collect();
        let file = dir.join(format!("hemisphere_{index}.png"));
        let flight = &db.flights[h.flight as usize].id;
        let title = format!(
            "hemisphere {index}: {flight} t = {:.1} s, alpha {:.1} deg, C_T {:.5}, mu {:.3}",
            h.t_s, h.keys[0], h.keys[1], h.keys[2]
        );
        draw_atomically(&file, |tmp| {
            directivity_coverage_figure(tmp, &title, &points)
        })?;
        files.push(file);
    }
    Ok(files)
}

/// The figures of a Doc 32 database: `doc32_conditions.png` and `hemisphere_{i}.png` (the
/// one given, else the one with the most measured bins).
fn write_doc32_plots(
    db: &Database,
    set: &crate::database::Doc32Set,
    dir: &Path,
    hemisphere: Option<usize>,
) -> Result<Vec<PathBuf>, InspectPlotError> {
    let n = db.bands.len().max(1);
    let index = hemisphere_to_draw(hemisphere, set.hemispheres.len(), |i| {
        set.hemispheres[i].measured_bins(n)
    })?;
    make_folder(dir)?;
    let conditions: Vec<(String, f64, f64)> = set
        .hemispheres
        .iter()
        .map(|h| (h.name.clone(), h.airspeed_m_s, h.path_angle_deg))
        .collect();
    let file = dir.join("doc32_conditions.png");
    draw_atomically(&file, |tmp| {
        crate::report::database::doc32_conditions_figure(
            tmp,
            &format!("{}: flight conditions", db.meta.campaign_name),
            &conditions,
        )
    })?;
    let mut files = vec![file];
    if let Some(h) = set.hemispheres.get(index) {
        let la: Vec<f64> = h
            .levels_db
            .chunks(n)
            .map(|bin| {
                let levels: Vec<f64> = bin.iter().map(|&l| f64::from(l)).collect();
                a_weighted_level_db(&levels, &db.bands)
            })
            .collect();
        let file = dir.join(format!("hemisphere_{index}.png"));
        let title = format!(
            "Doc 32 hemisphere {index}: {} (V {} m/s, gamma {} deg) at {} m",
            h.name, h.airspeed_m_s, h.path_angle_deg, h.reference_distance_m
        );
        draw_atomically(&file, |tmp| {
            crate::report::database::doc32_hemisphere_figure(
                tmp,
                &title,
                &h.azimuth_deg,
                &h.polar_deg,
                &la,
            )
        })?;
        files.push(file);
    }
    Ok(files)
}

/// The hemisphere to draw: `asked` if the database holds one of that index, else the one
/// of largest `size` (the first of equals). Checked before the folder is made, so that a
/// refused run leaves nothing.
fn hemisphere_to_draw(
    asked: Option<usize>,
    count: usize,
    size: impl Fn(usize) -> usize,
) -> Result<usize, InspectPlotError> {
    match asked {
        Some(index) if index >= count => Err(InspectPlotError::NoHemisphere { index, count }),
        Some(index) => Ok(index),
        None => Ok((0..count)
            .max_by_key(|&i| (size(i), usize::MAX - i))
            .unwrap_or(0)),
    }
}

/// Makes the output folder (and its parents).
fn make_folder(dir: &Path) -> Result<(), InspectPlotError> {
    std::fs::create_dir_all(dir).map_err(|source| InspectPlotError::Folder {
        path: dir.to_path_buf(),
        source,
    })
}

/// Writes `support.png` (the support map in flight-condition space) into `dir`.
pub fn write_support_plot(
    map: &SupportMap,
    campaign: &str,
    dir: &Path,
) -> Result<PathBuf, InspectPlotError> {
    make_folder(dir)?;
    let file = dir.join("support.png");
    draw_atomically(&file, |tmp| {
        support_map_figure(
            tmp,
            &format!("{campaign}: support (leave-one-flyover-out at the emission)"),
            map,
        )
    })?;
    Ok(file)
}

fn draw_atomically(
    file: &Path,
    draw: impl FnOnce(&Path) -> Result<(), ReportError>,
) -> Result<(), InspectPlotError> {
    let tmp = crate::io::temporary_sibling(file);
    if let Err(e) = draw(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e.into());
    }
    std::fs::rename(&tmp, file).map_err(|source| InspectPlotError::Folder {
        path: file.to_path_buf(),
        source,
    })
}
