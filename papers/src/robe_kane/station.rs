//! A spinning, slightly deformed space station in low Earth orbit, as a Robe–Kane satellite:
//! two 50 t modules whose mass centres are 100 m apart on a truss, spinning at 1 rpm about the
//! axis of greatest moment of inertia, which is along the orbit normal.
//!
//! [`simulate_station`] integrates any model of the satellite (a [`SpeedState`]) with the runtime's
//! integrator (`lagrange_runtime::integrate::trajectory`), with a progress bar;
//! [`station_csv`], [`plot_attitude`] and [`plot_deformation`] render the histories.
//!
//! The numbers (SI units):
//! - Each module is a solid cylinder of mass 50 000 kg, radius 4.2 m and length 10 m, with its
//!   axis along `a0` (`a1`), across the truss: `A = m r²/2 = 441 000 kg·m²` about the axis,
//!   `B = C = m(3r² + h²)/12 = 637 167 kg·m²` across it. The moments of the station
//!   ((2.47)) are then `I*1 = 2A + mL²/2`, `I*2 = 2B`, `I*3 = 2C + mL²/2`, so `I*3 > I*1 > I*2`:
//!   the spin about `c0` is about the major axis, stable with energy dissipation, and with `c0`
//!   along the orbit normal (ψ = 0) the gravity gradient keeps it so.
//! - The truss is a 2 m × 2 m square of four aluminium longerons (E = 70 GPa), 20 cm² each, 1 m
//!   from its axis: `EA = 4·20e-4·70e9 = 5.6e8 N`, `EI = 4·20e-4·1²·70e9 = 5.6e8 N·m²` about both
//!   transverse axes. Its diagonal bracing gives it an assumed torsional stiffness
//!   `GJ = 1e8 N·m²` (a braced truss is far softer in torsion than a closed tube).
//! - `S` is the stiffness of the truss as a uniform Euler–Bernoulli beam of length L = 100 m along
//!   `b0`, clamped in `R0` at `P0`, for the displacement and rotation `x = (p, θ)` of its end
//!   clamped in `R1` at `P1` (see [`connector_stiffness`]).
//! - The orbit is circular at 400 km altitude: `GM = 3.986004418e14 m³/s²`, `R = 6778.137 km`,
//!   `Ω = √(GM/R³)` (period ≈ 92.6 min).
//!
//! The structural modes (periods from about 0.4 s for the axial mode to about 12 s for the
//! lowest bending mode) are stiff against the orbital period, so the integration is at moderate
//! tolerances with the error control of the explicit 5(4) Dormand–Prince method.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use lagrange_runtime::integrate::{output_grid, trajectory, IntegrationStats, StepLimits, Tolerances};
use lagrange_runtime::nalgebra::SVector;
use lagrange_study::progress::{Progress, TimeProgress};
use lagrange_study::{colour, create_directory, write_file, write_panels, Curve, Panel};

use lagrange_runtime::traits::SpeedState;

use super::{invariants, Orbit, RobeKaneParameters, State};

/// The Earth's gravitational parameter, m³/s².
pub const GM_EARTH: f64 = 3.986004418e14;

/// The orbit radius at 400 km altitude, m.
pub const ORBIT_RADIUS: f64 = 6_778_137.0;

/// The nominal spin rate, 1 rpm, in rad/s.
pub const SPIN_RATE: f64 = std::f64::consts::TAU / 60.0;

/// The stiffnesses of a uniform beam.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// Axial stiffness `EA`, N.
    pub ea: f64,
    /// Bending stiffness `EI` about both transverse axes, N·m².
    pub ei: f64,
    /// Torsional stiffness `GJ`, N·m².
    pub gj: f64,
}

/// The stiffness matrix `S` of a uniform beam of `length` along `b0`, clamped at `P0` in `R0`,
/// for the end displacement and rotation `x = (p1, p2, p3, θ1, θ2, θ3)` at `P1`, so that the
/// beam's force and couple on `R1` are `−S x` (§4).
///
/// - Axial, `p2`: `EA/L`; torsion, `θ2`: `GJ/L`.
/// - Bending towards `c0`: the end slope `dp3/dy` is `+θ1` (a turn about `a0` takes `b0` towards
///   `c0`), so `(p3, θ1)` has the cantilever's end stiffness
///   `(EI/L³)[[12, −6L], [−6L, 4L²]]`.
/// - Bending towards `a0`: the end slope `dp1/dy` is `−θ3`, so `(p1, θ3)` has
///   `(EI/L³)[[12, 6L], [6L, 4L²]]`.
///
/// `S` is symmetric and positive definite.
pub fn connector_stiffness(beam: &Beam, length: f64) -> [[f64; 6]; 6] {
    let l = length;
    let bending = beam.ei / l.powi(3);
    let mut s = [[0.0; 6]; 6];
    s[1][1] = beam.ea / l;
    s[4][4] = beam.gj / l;
    s[2][2] = 12.0 * bending;
    s[2][3] = -6.0 * l * bending;
    s[3][2] = s[2][3];
    s[3][3] = 4.0 * l * l * bending;
    s[0][0] = 12.0 * bending;
    s[0][5] = 6.0 * l * bending;
    s[5][0] = s[0][5];
    s[5][5] = 4.0 * l * l * bending;
    s
}

/// The example: the station, its orbit and its initial state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// The parameters.
    pub parameters: RobeKaneParameters,
    /// The circular orbit.
    pub orbit: Orbit,
    /// The initial state.
    pub initial_state: [f64; 18],
}

impl Station {
    /// The station of the module documentation, spinning at 1 rpm about `c0` (inertially), with
    /// `c0` along the orbit normal, a 1 mrad/s transverse rate (a nutation of about 0.5°), and a
    /// small initial deformation: `p = (20, 5, 10) mm`, `θ = (0.1, 0.2, −0.1) mrad`, at rest
    /// relative to `R0`.
    pub fn example() -> Station {
        let (m, radius, height, l) = (50_000.0, 4.2, 10.0, 100.0);
        let axial = m * radius * radius / 2.0;
        let transverse = m * (3.0 * radius * radius + height * height) / 12.0;
        let beam = Beam { ea: 5.6e8, ei: 5.6e8, gj: 1e8 };
        let parameters = RobeKaneParameters {
            m,
            a: axial,
            b: transverse,
            c: transverse,
            l,
            gm: GM_EARTH,
            s: connector_stiffness(&beam, l),
        };
        let state = State {
            p: [0.02, 0.005, 0.01],
            omega: [1e-3, 0.0, SPIN_RATE],
            theta: [1e-4, 2e-4, -1e-4],
            ..State::default()
        };
        Station { parameters, orbit: Orbit::circular(GM_EARTH, ORBIT_RADIUS), initial_state: state.to_vector() }
    }

    /// The orbital period `2π/Ω`, s.
    pub fn orbital_period(&self) -> f64 {
        std::f64::consts::TAU / self.orbit.omega
    }
}

/// How long and how finely to integrate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationRun {
    /// The span, in orbits.
    pub orbits: f64,
    /// The interval between recorded states, s.
    pub output_step: f64,
    /// The error tolerances.
    pub tolerances: Tolerances,
}

impl StationRun {
    /// Three orbits, recorded every 2 s, at relative and absolute tolerances 1e-7 and 1e-9.
    ///
    /// The steps (about 0.02 s) are set by the axial mode (period 0.4 s): with the oracle this
    /// takes about 5 million evaluations and 1.6 s; 1e-8 and 1e-10 take 8 million and change
    /// the deformation histories by about 0.1 % after three orbits.
    pub const DEFAULT: StationRun =
        StationRun { orbits: 3.0, output_step: 2.0, tolerances: Tolerances { relative: 1e-7, absolute: 1e-9 } };
}

/// The recorded histories.
#[derive(Clone, Debug, PartialEq)]
pub struct StationHistory {
    /// Times, s.
    pub times: Vec<f64>,
    /// The states at `times`.
    pub states: Vec<[f64; 18]>,
    /// The Jacobi integral `h` at `times` (see [`invariants::jacobi_integral`]); the paper's
    /// gravity does not conserve it exactly (§5), a model derived from `V_G1` does.
    pub jacobi: Vec<f64>,
    /// The integrator's work.
    pub statistics: IntegrationStats,
}

/// Integrates `model` from the station's initial state for `run.orbits` orbits.
///
/// # Errors
///
/// When the model or the integrator fails.
pub fn simulate_station<M: SpeedState<18, 3>>(
    model: &M,
    station: &Station,
    run: &StationRun,
    progress: Progress,
) -> Result<StationHistory> {
    let (parameters, orbit) = (station.parameters, station.orbit);
    let inputs = orbit.inputs();
    let rhs =
        |time: f64, y: &SVector<f64, 18>| -> Result<SVector<f64, 18>> { Ok(model.speed_state_rhs(time, y, &inputs)?) };
    let t1 = run.orbits * station.orbital_period();
    let times = output_grid(0.0, t1, run.output_step)?;
    let mut bar = TimeProgress::new(progress, 0.0, t1);
    let trajectory = trajectory(
        rhs,
        SVector::from(station.initial_state),
        &times,
        &run.tolerances,
        &StepLimits::for_grid(times.len()),
        |t| bar.observe(t),
    );
    bar.finish();
    let trajectory = trajectory.context("integrating the station")?;
    let states: Vec<[f64; 18]> = trajectory.states.iter().map(|y| std::array::from_fn(|index| y[index])).collect();
    let jacobi = states.iter().map(|y| invariants::jacobi_integral(&parameters, &orbit, y)).collect();
    Ok(StationHistory { times: trajectory.times, states, jacobi, statistics: trajectory.statistics })
}

/// The column names of [`station_csv`].
pub const CSV_COLUMNS: [&str; 21] = [
    "t_s",
    "orbits",
    "p1_m",
    "p2_m",
    "p3_m",
    "p1_dot_m_s",
    "p2_dot_m_s",
    "p3_dot_m_s",
    "w1_rad_s",
    "w2_rad_s",
    "w3_rad_s",
    "th1_rad",
    "th2_rad",
    "th3_rad",
    "th1_dot_rad_s",
    "th2_dot_rad_s",
    "th3_dot_rad_s",
    "psi1_rad",
    "psi2_rad",
    "psi3_rad",
    "jacobi_J",
];

/// The histories as CSV: a header line of [`CSV_COLUMNS`], then one line per recorded time.
pub fn station_csv(station: &Station, history: &StationHistory) -> String {
    let mut csv = CSV_COLUMNS.join(",") + "\n";
    let period = station.orbital_period();
    for ((time, state), jacobi) in history.times.iter().zip(&history.states).zip(&history.jacobi) {
        let _ = write!(csv, "{time},{}", time / period);
        for value in state {
            let _ = write!(csv, ",{value}");
        }
        let _ = writeln!(csv, ",{jacobi}");
    }
    csv
}

/// The largest `|p|` (m) and `|θ|` (rad) of the history, the largest nutation angle (the angle
/// between `c0` and the orbit normal, rad), and the largest relative change of the Jacobi
/// integral.
pub fn station_extremes(history: &StationHistory) -> (f64, f64, f64, f64) {
    let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut extremes = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let h0 = history.jacobi.first().copied().unwrap_or(0.0);
    for (y, h) in history.states.iter().zip(&history.jacobi) {
        let state = State::from_vector(y);
        // n3·c0 = C_33 = cos ψ1 cos ψ2.
        let nutation = (state.psi[0].cos() * state.psi[1].cos()).clamp(-1.0, 1.0).acos();
        extremes.0 = extremes.0.max(norm(state.p));
        extremes.1 = extremes.1.max(norm(state.theta));
        extremes.2 = extremes.2.max(nutation);
        extremes.3 = extremes.3.max(((h - h0) / h0).abs());
    }
    extremes
}

/// The curves `value(t, y, j)` for j = 0, 1, 2, named `names[j]`, against orbits.
fn curves(
    station: &Station,
    history: &StationHistory,
    names: [&str; 3],
    value: impl Fn(f64, &[f64; 18], usize) -> f64,
) -> Vec<Curve> {
    let period = station.orbital_period();
    (0..3)
        .map(|j| {
            let points = history.times.iter().zip(&history.states);
            let points = points.map(|(&t, y)| (t / period, Some(value(t, y, j))));
            Curve::new(names[j], points, colour(j))
        })
        .collect()
}

/// A panel of `curves` against orbits.
fn panel(title: &str, y_label: &str, curves: Vec<Curve>) -> Panel {
    Panel::new(title, "time, orbits", y_label, curves)
}

/// The attitude: ψ1 and ψ2 (the tilt of the spin axis from the orbit normal), and ψ3 less the
/// nominal spin angle `(ω3(0) − Ω)t` relative to the orbital frame, in degrees.
///
/// # Errors
///
/// When the file cannot be written.
pub fn plot_attitude(station: &Station, history: &StationHistory, path: &Path) -> Result<()> {
    let degrees = 180.0 / std::f64::consts::PI;
    let relative_spin = station.initial_state[8] - station.orbit.omega;
    let psi3_0 = station.initial_state[17];
    let mut tilt = curves(station, history, ["ψ1", "ψ2", ""], |_, y, j| degrees * y[15 + j]);
    tilt.truncate(2);
    let mut phase = curves(station, history, ["ψ3 − ψ3(0) − (ω3(0) − Ω)t", "", ""], |t, y, _| {
        degrees * (y[17] - psi3_0 - relative_spin * t)
    });
    phase.truncate(1);
    let panels = [
        panel("attitude of R0 relative to the orbital frame (1-2-3)", "degrees", tilt),
        panel("spin phase less the nominal relative spin", "degrees", phase),
    ];
    write_panels(path, "Spinning station: attitude ψ(t)", 1, (1100, 420), &panels)
}

/// The deformation: `p` in millimetres and `θ` in milliradians.
///
/// # Errors
///
/// When the file cannot be written.
pub fn plot_deformation(station: &Station, history: &StationHistory, path: &Path) -> Result<()> {
    let p = curves(station, history, ["p1", "p2", "p3"], |_, y, j| 1e3 * y[j]);
    let theta = curves(station, history, ["θ1", "θ2", "θ3"], |_, y, j| 1e3 * y[9 + j]);
    let panels = [
        panel("displacement p of P1 (on a0, b0, c0)", "mm", p),
        panel("relative rotation θ of R1 (1-2-3)", "mrad", theta),
    ];
    let title = "Spinning station: deformation p(t), θ(t)";
    write_panels(path, title, 1, (1100, 420), &panels)
}

/// The file names the station example writes.
pub mod files {
    /// The histories.
    pub const CSV: &str = "robe_kane_station.csv";
    /// ψ(t).
    pub const ATTITUDE_PLOT: &str = "robe_kane_station_attitude.svg";
    /// p(t) and θ(t).
    pub const DEFORMATION_PLOT: &str = "robe_kane_station_deformation.svg";
}

/// Runs the example with the model `model_of` gives for its parameters and writes its files
/// into `out`; returns a text summary.
///
/// # Errors
///
/// When the model cannot be made, the integration fails or a file cannot be written.
pub fn run_station<M: SpeedState<18, 3>>(
    model_of: impl Fn(&RobeKaneParameters) -> Result<M>,
    run: &StationRun,
    out: &Path,
    progress: Progress,
) -> Result<String> {
    let station = Station::example();
    let model = model_of(&station.parameters)?;
    create_directory(out)?;
    let started = std::time::Instant::now();
    let history = simulate_station(&model, &station, run, progress)?;
    let elapsed = started.elapsed();
    write_file(&out.join(files::CSV), station_csv(&station, &history))?;
    let attitude_path = out.join(files::ATTITUDE_PLOT);
    plot_attitude(&station, &history, &attitude_path)
        .with_context(|| format!("cannot plot `{}`", attitude_path.display()))?;
    let deformation_path = out.join(files::DEFORMATION_PLOT);
    plot_deformation(&station, &history, &deformation_path)
        .with_context(|| format!("cannot plot `{}`", deformation_path.display()))?;

    let p = &station.parameters;
    let (max_p, max_theta, max_nutation, jacobi_change) = station_extremes(&history);
    let mut text = String::new();
    let _ = writeln!(text, "Spinning station (Robe–Kane elastic satellite)");
    let _ = writeln!(text, "  modules: m = {} kg, A = {:.0}, B = C = {:.0} kg·m², L = {} m", p.m, p.a, p.b, p.l);
    let _ = writeln!(
        text,
        "  I* = ({:.4e}, {:.4e}, {:.4e}) kg·m²",
        2.0 * p.a + p.m * p.l * p.l / 2.0,
        2.0 * p.b,
        2.0 * p.c + p.m * p.l * p.l / 2.0
    );
    let _ = writeln!(
        text,
        "  orbit: R = {} m, Ω = {:.6e} rad/s, period {:.1} s; spin ω3(0) = {:.6} rad/s",
        station.orbit.radius,
        station.orbit.omega,
        station.orbital_period(),
        station.initial_state[8]
    );
    let _ = writeln!(
        text,
        "  integrated {} orbits ({:.0} s) in {:.2} s: {} steps accepted, {} rejected, {} evaluations",
        run.orbits,
        history.times.last().copied().unwrap_or(0.0),
        elapsed.as_secs_f64(),
        history.statistics.accepted_steps,
        history.statistics.rejected_steps,
        history.statistics.rhs_evaluations
    );
    let _ = writeln!(
        text,
        "  max |p| = {:.4e} m, max |θ| = {:.4e} rad, max nutation = {:.4} deg, max |Δh/h| = {:.3e}",
        max_p,
        max_theta,
        max_nutation.to_degrees(),
        jacobi_change
    );
    let _ = writeln!(
        text,
        "wrote {}, {} and {} in {}",
        files::CSV,
        files::ATTITUDE_PLOT,
        files::DEFORMATION_PLOT,
        out.display()
    );
    Ok(text)
}
