//! The lateral (roll–yaw) motion of Etkin's articulated satellite, from the generated
//! three-dimensional model `EtkinSatellite3d` in a circular orbit: its linear equations
//! decouple into the pitch plane (body pitch and the two hinge angles, Eq. 2.43's system) and
//! roll–yaw, and the roll–yaw modes are reported over b/a.

use std::path::Path;

use crate::numerics::decoupled_blocks;
use anyhow::{Context, Result};
use lagrange_models::EtkinSatellite3d;
use lagrange_runtime::linear::state_space;
use lagrange_runtime::modal::{modal_analysis, Mode};
use lagrange_runtime::nalgebra::{SMatrix, SVector};
use lagrange_runtime::traits::Linearized;

use crate::etkin::table_i;
use lagrange_study::{colour, write_panels, Curve, Panel};

/// The coordinates of `EtkinSatellite3d`: yaw, pitch, roll, then the two hinge angles.
pub const LATERAL: [usize; 2] = [0, 2];
/// The pitch-plane coordinates: body pitch and the two hinge angles.
pub const PITCH_PLANE: [usize; 3] = [1, 3, 4];

/// The satellite of Etkin's Table I at `(b/a, r)`, in three dimensions.
///
/// # Errors
///
/// When the models' parameters differ by name (they do not).
pub fn satellite(b_over_a: f64, r: f64) -> Result<EtkinSatellite3d> {
    Ok(lagrange_runtime::model::with_parameters_of(&table_i(b_over_a, r))?)
}

/// The state matrix of the roll–yaw block at `(b/a, r)`, state (yaw, roll, their rates), time
/// in units of the orbit rate's inverse (n0 = 1 in Table I).
///
/// # Errors
///
/// When the lateral block is coupled to the pitch plane (it must not be, by symmetry) or its
/// mass block is singular.
pub fn lateral_state_matrix(b_over_a: f64, r: f64) -> Result<SMatrix<f64, 4, 4>> {
    let model = satellite(b_over_a, r)?;
    let (mass, damping, stiffness) = (model.linear_mass(), model.linear_damping(), model.linear_stiffness());
    let [mass, damping, stiffness] = decoupled_blocks([&mass, &damping, &stiffness], LATERAL, 1e-12)
        .with_context(|| format!("roll–yaw is coupled to the pitch plane at b/a = {b_over_a}, r = {r}"))?;
    let (state_matrix, _) = state_space::<2, 4, 0>(&mass, &damping, &stiffness, &SMatrix::zeros())?;
    Ok(state_matrix)
}

/// The roll–yaw modes at `(b/a, r)` (a neutral yaw, where the composite roll and pitch
/// inertias are equal, counts as zero-frequency real modes).
///
/// # Errors
///
/// As [`lateral_state_matrix`], and when the modal analysis fails.
pub fn lateral_modes(b_over_a: f64, r: f64) -> Result<Vec<Mode>> {
    Ok(modal_analysis(&lateral_state_matrix(b_over_a, r)?)?)
}

/// One row of `etkin_lateral.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateralRow {
    /// b/a.
    pub b_over_a: f64,
    /// The mode's index, by increasing frequency.
    pub mode: usize,
    /// Its natural frequency, in units of the orbit rate.
    pub frequency: f64,
    /// Its damping ratio.
    pub damping_ratio: f64,
}

/// The lateral modes over `ratios` of b/a at hinge damping `r`.
///
/// # Errors
///
/// As [`lateral_modes`].
pub fn sweep(ratios: &[f64], r: f64) -> Result<Vec<LateralRow>> {
    let mut rows = Vec::new();
    for &b_over_a in ratios {
        let mut modes = lateral_modes(b_over_a, r)?;
        modes.sort_by(|x, y| x.natural_frequency.total_cmp(&y.natural_frequency));
        rows.extend(modes.iter().enumerate().map(|(mode, found)| LateralRow {
            b_over_a,
            mode: mode + 1,
            frequency: found.natural_frequency,
            damping_ratio: found.damping_ratio,
        }));
    }
    Ok(rows)
}

/// `b_over_a,mode,frequency,damping_ratio` rows.
pub fn csv(rows: &[LateralRow]) -> String {
    let mut out = String::from("b_over_a,mode,frequency,damping_ratio\n");
    for row in rows {
        out.push_str(&format!("{},{},{:.12},{:.12}\n", row.b_over_a, row.mode, row.frequency, row.damping_ratio));
    }
    out
}

/// Writes `etkin_lateral.svg` and `etkin_lateral.png` into `out`: the roll–yaw frequencies
/// against b/a.
///
/// # Errors
///
/// When a file cannot be written.
pub fn plot(rows: &[LateralRow], out: &Path) -> Result<()> {
    let modes = rows.iter().map(|row| row.mode).max().unwrap_or(0);
    let curves = (1..=modes)
        .map(|mode| {
            let rows = rows.iter().filter(|row| row.mode == mode);
            let points = rows.map(|row| (row.b_over_a, Some(row.frequency)));
            Curve::new(format!("mode {mode}"), points, colour(mode - 1))
        })
        .collect();
    let panel = Panel::new("", "b/a", "ω / n", curves);
    let title = "Etkin's satellite: roll–yaw natural frequencies (units of the orbit rate)";
    write_panels(&out.join("etkin_lateral.svg"), title, 1, (800, 440), &[panel])
}

/// The roll–yaw quartic's natural frequencies of a rigid body with principal inertias
/// `(A, B, C)` (roll, pitch, yaw) in a circular orbit, in units of the orbit rate: the roots of
/// `s⁴ + (1 + 3k₁ + k₁k₃)s² + 4k₁k₃`, `k₁ = (B − C)/A`, `k₃ = (B − A)/C` (Hughes §9.3).
pub fn rigid_roll_yaw_frequencies(a: f64, b: f64, c: f64) -> SVector<f64, 2> {
    let (k1, k3) = ((b - c) / a, (b - a) / c);
    let (linear, constant) = (1.0 + 3.0 * k1 + k1 * k3, 4.0 * k1 * k3);
    let root = (linear * linear - 4.0 * constant).sqrt();
    SVector::from([((linear - root) / 2.0).sqrt(), ((linear + root) / 2.0).sqrt()])
}
