//! The lateral (roll–yaw) motion of Etkin's articulated satellite, from the generated
//! three-dimensional model `EtkinSatellite3d` in a circular orbit: its linear equations
//! decouple into the pitch plane (body pitch and the two hinge angles, Eq. 2.43's system) and
//! roll–yaw, and the roll–yaw modes are reported over b/a.

use std::path::Path;

use anyhow::{bail, Result};
use lagrange_models::EtkinSatellite3d;
use lagrange_runtime::nalgebra::{SMatrix, SVector};
use lagrange_runtime::{modal_analysis, state_space, Linearized, Mode};
use plotters::prelude::*;

use crate::etkin::table_i;
use lagrange_study::{plot_error, write_svg_and_png, Figure};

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
    Ok(lagrange_runtime::with_parameters_of(&table_i(b_over_a, r))?)
}

/// The block of a 5 × 5 matrix over `indices`.
pub fn block<const N: usize>(
    matrix: &SMatrix<f64, 5, 5>,
    indices: [usize; N],
) -> SMatrix<f64, N, N> {
    SMatrix::from_fn(|row, column| matrix[(indices[row], indices[column])])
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
    let (mass, damping, stiffness) = (
        model.linear_mass(),
        model.linear_damping(),
        model.linear_stiffness(),
    );
    for matrix in [&mass, &damping, &stiffness] {
        let coupling = LATERAL
            .iter()
            .flat_map(|&i| PITCH_PLANE.iter().map(move |&j| (i, j)))
            .map(|(i, j)| matrix[(i, j)].abs().max(matrix[(j, i)].abs()))
            .fold(0.0, f64::max);
        if coupling > 1e-12 * matrix.amax() {
            bail!("roll–yaw is coupled to the pitch plane at b/a = {b_over_a}, r = {r} (entry {coupling:e})");
        }
    }
    Ok(state_space::<2, 4, 0>(
        &block(&mass, LATERAL),
        &block(&damping, LATERAL),
        &block(&stiffness, LATERAL),
        &SMatrix::zeros(),
    )?
    .0)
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
        out.push_str(&format!(
            "{},{},{:.12},{:.12}\n",
            row.b_over_a, row.mode, row.frequency, row.damping_ratio
        ));
    }
    out
}

/// The roll–yaw frequencies against b/a.
struct LateralFigure<'a>(&'a [LateralRow]);

impl Figure for LateralFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
        text: bool,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let rows = self.0;
        root.fill(&WHITE).map_err(plot_error)?;
        let last = rows.iter().map(|row| row.b_over_a).fold(0.0, f64::max);
        let first = rows
            .iter()
            .map(|row| row.b_over_a)
            .fold(f64::INFINITY, f64::min);
        let top = rows.iter().map(|row| row.frequency).fold(0.0, f64::max) * 1.1;
        let mut builder = ChartBuilder::on(&root);
        builder.margin(20);
        if text {
            builder
                .caption(
                    "Etkin's satellite: roll–yaw natural frequencies (units of the orbit rate)",
                    ("sans-serif", 18),
                )
                .x_label_area_size(40)
                .y_label_area_size(50);
        }
        let mut chart = builder
            .build_cartesian_2d(first..last, 0.0..top.max(1e-9))
            .map_err(plot_error)?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("b/a").y_desc("ω / n");
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(plot_error)?;
        let modes = rows.iter().map(|row| row.mode).max().unwrap_or(0);
        for (mode, colour) in (1..=modes).zip([BLUE, RED, GREEN, BLACK].iter().cycle()) {
            let points = rows
                .iter()
                .filter(|row| row.mode == mode)
                .map(|row| (row.b_over_a, row.frequency));
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(plot_error)?;
        }
        root.present().map_err(plot_error)?;
        Ok(())
    }
}

/// Writes `etkin_lateral.svg` and `etkin_lateral.png` (no text: the bitmap backend needs a font
/// the workspace does not ship) into `out`.
///
/// # Errors
///
/// When a file cannot be written.
pub fn plot(rows: &[LateralRow], out: &Path) -> Result<()> {
    write_svg_and_png(&LateralFigure(rows), out, "etkin_lateral", (800, 480))
}

/// The roll–yaw quartic's natural frequencies of a rigid body with principal inertias
/// `(A, B, C)` (roll, pitch, yaw) in a circular orbit, in units of the orbit rate: the roots of
/// `s⁴ + (1 + 3k₁ + k₁k₃)s² + 4k₁k₃`, `k₁ = (B − C)/A`, `k₃ = (B − A)/C` (Hughes §9.3).
pub fn rigid_roll_yaw_frequencies(a: f64, b: f64, c: f64) -> SVector<f64, 2> {
    let (k1, k3) = ((b - c) / a, (b - a) / c);
    let (linear, constant) = (1.0 + 3.0 * k1 + k1 * k3, 4.0 * k1 * k3);
    let root = (linear * linear - 4.0 * constant).sqrt();
    SVector::from([
        ((linear - root) / 2.0).sqrt(),
        ((linear + root) / 2.0).sqrt(),
    ])
}
