//! The distribution files of a shear run: polar histograms of branch vectors and grain
//! orientations (initial state and steady-state average), the rotation PDF at the end, and
//! the steady-state rotation profile with the shear-band width.

use std::io::Write;
use std::path::Path;

use crate::measure::{BandWidth, LayerRotation, PolarDistributions, PolarHistogram, RotationDistribution};

/// Write `polar_branch.csv` and `polar_orientation.csv`: `bin_start_deg,bin_end_deg,
/// initial_density,steady_density` (densities in 1/degree; steady = average over the
/// samples with strain ≥ steady_from).
pub fn write_polar(dir: &Path, initial: &PolarDistributions, last: &PolarDistributions) -> std::io::Result<()> {
    let write = |name: &str, init: &PolarHistogram, steady: Vec<f64>| -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(dir.join(name))?);
        writeln!(f, "bin_start_deg,bin_end_deg,initial_density,steady_density")?;
        let edges = init.edges_deg();
        let d0 = init.density();
        for k in 0..d0.len() {
            let s = steady.get(k).copied().unwrap_or(f64::NAN);
            writeln!(f, "{},{},{:e},{:e}", edges[k], edges[k + 1], d0[k], s)?;
        }
        f.flush()
    };
    write("polar_branch.csv", &initial.branch, last.branch_average.density())?;
    write("polar_orientation.csv", &initial.orientation, last.orientation_average.density())
}

/// Write `rotation_pdf.csv`: `bin_start_rad,bin_end_rad,density` (1/rad) of the accumulated
/// rotation since shear began, at the last sample.
pub fn write_rotation_pdf(dir: &Path, r: &RotationDistribution) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(dir.join("rotation_pdf.csv"))?);
    writeln!(f, "bin_start_rad,bin_end_rad,density")?;
    let d = r.pdf.density();
    for k in 0..d.len() {
        writeln!(f, "{:e},{:e},{:e}", r.pdf.edges[k], r.pdf.edges[k + 1], d[k])?;
    }
    f.flush()
}

/// Write `profile.csv`: `layer,y_rel,rotation_per_strain,signed_rotation_per_strain` (rad
/// per unit strain, mean of |Δθ|/Δγ and of Δθ/Δγ over the layer's grains and the completed
/// increments); returns the band width (fraction of h) of the |Δθ|/Δγ profile at 80 % of
/// its peak, when any increment was completed.
pub fn write_profile(dir: &Path, lr: &LayerRotation) -> std::io::Result<Option<BandWidth>> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(dir.join("profile.csv"))?);
    writeln!(f, "layer,y_rel,rotation_per_strain,signed_rotation_per_strain")?;
    let (y, abs, signed) = (lr.profile.y_rel(), lr.profile.mean_abs(), lr.profile.mean());
    for k in 0..abs.len() {
        writeln!(f, "{k},{:e},{:e},{:e}", y[k], abs[k], signed[k])?;
    }
    f.flush()?;
    Ok(if lr.profile.increments > 0 { lr.profile.band_width() } else { None })
}
