//! The constrained systems' report: the rolling disc's critical spin rate and eigenvalues of
//! upright rolling, the four-bar linkage's equilibrium and small-oscillation frequency, and the
//! Cartesian pendulum's frequency, from the generated code and the runtime's constrained
//! analysis only.

use anyhow::{bail, Context, Result};
use lagrange_models::{CartesianPendulum, FourBar, RollingDisc};
use lagrange_runtime::constrained::{
    assemble, constrained_equilibrium, linearize_constrained, partition, ConstrainedLinearization,
};
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::{Constrained, Mechanical};
use serde::Serialize;
use std::collections::BTreeMap;

/// The report's numbers.
#[derive(Debug, Serialize)]
pub struct ConstrainedReport {
    /// A thin uniform disc rolling upright.
    pub rolling_disc: RollingDiscReport,
    /// The four-bar linkage.
    pub four_bar: FourBarReport,
    /// The pendulum in Cartesian coordinates.
    pub cartesian_pendulum: PendulumReport,
}

/// The rolling disc's upright rolling.
#[derive(Debug, Serialize)]
pub struct RollingDiscReport {
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Gravitational acceleration, m/s².
    pub gravity: f64,
    /// The spin rate above which upright rolling is stable, rad/s.
    pub critical_spin_rate: f64,
    /// By spin rate (rad/s, as text), the `[re, im]` pairs of the non-zero eigenvalues.
    pub eigenvalues: BTreeMap<String, Vec<[f64; 2]>>,
}

/// The four-bar linkage's lowest equilibrium.
#[derive(Debug, Serialize)]
pub struct FourBarReport {
    /// The crank angle of the equilibrium of least potential energy, rad, in [0, 2π).
    pub equilibrium_crank_angle: f64,
    /// The coupler's and rocker's angles there, rad.
    pub equilibrium_coupler_angle: f64,
    /// The rocker's angle, rad.
    pub equilibrium_rocker_angle: f64,
    /// The small-oscillation frequency about it, rad/s.
    pub frequency: f64,
}

/// The Cartesian pendulum.
#[derive(Debug, Serialize)]
pub struct PendulumReport {
    /// The small-oscillation frequency, rad/s.
    pub frequency: f64,
}

/// The report's rolling disc: radius 0.5 m, mass 2 kg, g = 9.81 m/s², at spin rate `spin`.
pub fn rolling_disc(spin: f64) -> RollingDisc {
    RollingDisc { m: 2.0, r: 0.5, g: 9.81, spin }
}

/// The report's four-bar: pivots at the origin and (1 m, 0), crank 0.4 m, coupler 1.2 m, rocker
/// 0.8 m, uniform rods of 1 kg, g = 9.81 m/s².
pub fn four_bar() -> FourBar {
    FourBar { l1: 0.4, l2: 1.2, l3: 0.8, d: 1.0, m1: 1.0, m2: 1.0, m3: 1.0, g: 9.81 }
}

/// The linearisation of a model about its declared operating point.
fn about_operating_point<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    model: &S,
) -> Result<ConstrainedLinearization> {
    let (q, q_dot, u) = model.constrained_operating_point().context("the model declares no operating point")?;
    Ok(linearize_constrained(model, 0.0, &q, &q_dot, &u, None)?)
}

/// The spin rate where upright rolling becomes stable. The lean mode's pair of eigenvalues
/// passes through zero there (from real to imaginary), next to the structural zero eigenvalues,
/// where eigenvalues are resolved only to about `ε^{1/3}`; the coefficients of the
/// characteristic polynomial are not, so the boundary is bisected on the sign of its lowest
/// coefficient that is not structurally zero (the product of the other eigenvalues), between a
/// spin where the disc is unstable and one where it is stable.
pub fn critical_spin_rate() -> Result<f64> {
    let (unstable, stable) = (0.5, 20.0);
    let at = |spin: f64| about_operating_point(&rolling_disc(spin));
    let unstable_at =
        |spin: f64| -> Result<bool> { Ok(at(spin)?.nonzero_eigenvalues()?.iter().any(|value| value.re > 1e-9)) };
    if !unstable_at(unstable)? || unstable_at(stable)? {
        bail!("upright rolling is not unstable at {unstable} rad/s and stable at {stable} rad/s");
    }
    let generic = at(stable)?;
    let (essential, _) = generic.essential_state_matrix();
    let zeros = essential.nrows() - generic.nonzero_eigenvalues()?.len();
    let lowest = |spin: f64| -> Result<f64> {
        let (essential, _) = at(spin)?.essential_state_matrix();
        let coefficients = lagrange_runtime::polynomial::characteristic_polynomial_of_dynamic(&essential)?;
        Ok(coefficients[coefficients.len() - 1 - zeros])
    };
    let root = lagrange_runtime::floquet::bisect(
        |spin| lowest(spin).map_err(|error| lagrange_runtime::Error::InvalidArgument(format!("{error:#}"))),
        unstable,
        stable,
        1e-13 * stable,
    )
    .context(
        "the characteristic polynomial's lowest coefficient must change sign between the unstable and the stable spin",
    )?;
    Ok(root)
}

/// The four-bar's equilibrium of least potential energy, with the joint between coupler and
/// rocker above the x axis: the crank swept through a full turn (each configuration assembled
/// from the last, which stays on that branch), the lowest point refined as an equilibrium.
pub fn lowest_four_bar_equilibrium(bar: &FourBar) -> Result<SVector<f64, 3>> {
    // Crank up, rocker up and leaning back: the joint above the axis.
    let mut q = SVector::from([std::f64::consts::FRAC_PI_2, 0.3, 1.4]);
    let split = partition(bar, 0.0, &q)?;
    q = assemble(bar, 0.0, &q, &split)?;
    if bar.l3 * q[2].sin() <= 0.0 {
        bail!("the starting configuration assembled below the x axis");
    }
    let (mut lowest, mut best) = (f64::INFINITY, q);
    let steps = 3600;
    for step in 0..steps {
        q[0] = std::f64::consts::FRAC_PI_2 + step as f64 * std::f64::consts::TAU / steps as f64;
        q = assemble(bar, 0.0, &q, &split)?;
        let energy = bar.potential_energy(0.0, &q, &SVector::zeros());
        if energy < lowest {
            (lowest, best) = (energy, q);
        }
    }
    let (mut equilibrium, _) = constrained_equilibrium(bar, 0.0, &best, &SVector::zeros())?;
    for angle in equilibrium.iter_mut() {
        *angle = angle.rem_euclid(std::f64::consts::TAU);
    }
    Ok(equilibrium)
}

/// The whole report.
pub fn report() -> Result<ConstrainedReport> {
    let mut eigenvalues = BTreeMap::new();
    for spin in [2.0, 5.0, 10.0] {
        let values = about_operating_point(&rolling_disc(spin))?.nonzero_eigenvalues()?;
        eigenvalues.insert(format!("{spin}"), values.iter().map(|value| [value.re, value.im]).collect());
    }
    let disc = rolling_disc(0.0);
    let bar = four_bar();
    let equilibrium = lowest_four_bar_equilibrium(&bar)?;
    let linear = linearize_constrained(&bar, 0.0, &equilibrium, &SVector::zeros(), &SVector::zeros(), None)?;
    let modes = linear.modes()?;
    let [mode] = modes.as_slice() else { bail!("the four-bar has {} modes, not one", modes.len()) };
    let pendulum = about_operating_point(&CartesianPendulum { m: 1.0, l: 1.0, g: 9.81 })?.modes()?;
    let [swing] = pendulum.as_slice() else { bail!("the Cartesian pendulum has {} modes, not one", pendulum.len()) };
    Ok(ConstrainedReport {
        rolling_disc: RollingDiscReport {
            radius: disc.r,
            mass: disc.m,
            gravity: disc.g,
            critical_spin_rate: critical_spin_rate()?,
            eigenvalues,
        },
        four_bar: FourBarReport {
            equilibrium_crank_angle: equilibrium[0],
            equilibrium_coupler_angle: equilibrium[1],
            equilibrium_rocker_angle: equilibrium[2],
            frequency: mode.natural_frequency,
        },
        cartesian_pendulum: PendulumReport { frequency: swing.natural_frequency },
    })
}
