//! The IFToMM multibody benchmark library's problems (González, Dopico, Lugrís and Cuadrado,
//! "A benchmarking system for MBS simulation software", Multibody Syst. Dyn. 16, 2006), as
//! models of the workspace against references computed independently here.

use lagrange_models::{CartesianPendulum, NFourBar, SimplePendulum};
use lagrange_runtime::integrate::{Method, Simulation, SimulationRequest, Tolerances};
use lagrange_runtime::model::Model;

/// A simulation from `initial` over `[0, end]`, recorded every `output_step`, at the relative
/// tolerance 1e-10 the benchmarks are run at.
fn request(initial: Vec<f64>, inputs: Vec<f64>, end: f64, output_step: f64, method: Method) -> SimulationRequest {
    SimulationRequest {
        initial,
        inputs,
        start: 0.0,
        end,
        output_step,
        tolerances: Tolerances { relative: 1e-10, absolute: 1e-12 },
        method,
        input_table: None,
        stop_when: None,
        constraints: Default::default(),
    }
}

/// Jacobi's `sn` and `cn` of `u` at parameter `m = k²`, and the complete integral `K(m)`, by the
/// arithmetic–geometric mean (Abramowitz and Stegun 16.4 and 17.6): independent of the
/// integrator and of the model's derivation.
fn jacobi(u: f64, m: f64) -> (f64, f64, f64) {
    let (amplitude, quarter) = amplitude(u, m);
    (amplitude.sin(), amplitude.cos(), quarter)
}

/// Jacobi's amplitude `am(u | m)` (continuous in `u`, so that it counts the turns of a
/// pendulum going over the top) and `K(m)`, by the descending Landen transformation of the
/// arithmetic–geometric mean (Abramowitz and Stegun 16.4).
fn amplitude(u: f64, m: f64) -> (f64, f64) {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    let mut c = vec![m.sqrt()];
    let mut scales = vec![1.0];
    while c.last().is_some_and(|c| c.abs() > 1e-16) && c.len() < 40 {
        let (next_a, next_b) = (0.5 * (a + b), (a * b).sqrt());
        c.push(0.5 * (a - b));
        scales.push(next_a);
        (a, b) = (next_a, next_b);
    }
    let steps = c.len() - 1;
    let mut phi = 2f64.powi(steps as i32) * a * u;
    for n in (1..=steps).rev() {
        phi = 0.5 * (phi + (c[n] / scales[n] * phi.sin()).asin());
    }
    (phi, std::f64::consts::FRAC_PI_2 / a)
}

/// A01, the simple pendulum (1 kg on a massless 1 m link, g = 9.81, released at rest with the
/// link horizontal, `x = +1`), over the benchmark's 2000 s: the position of the mass against
/// the closed form `sin(θ/2) = k sn(K − ωt, k)` (k = sin(θ₀/2) = 1/√2, ω = √(g/l), θ from the
/// downward vertical), at the benchmark's 4000 output steps. The benchmark's "high precision"
/// tolerance is 1e-3; both formulations (the angle, and the natural coordinates with the rod as
/// a constraint, as the benchmark writes it) stay far inside it, and keep the energy.
#[test]
fn a01_the_simple_pendulum_over_2000_seconds() {
    let (l, g) = (1.0f64, 9.81f64);
    let (omega, m) = ((g / l).sqrt(), 0.5f64);
    let (_, _, quarter) = jacobi(0.0, m);
    let exact = |t: f64| {
        let (sn, _, _) = jacobi(quarter - omega * t, m);
        let s = m.sqrt() * sn; // sin(θ/2)
        (2.0 * l * s * (1.0 - s * s).sqrt(), -l * (1.0 - 2.0 * s * s))
    };
    // The closed form at the start: the link horizontal at x = +1.
    let (x0, y0) = exact(0.0);
    assert!((x0 - 1.0).abs() < 1e-12 && y0.abs() < 1e-12, "{x0} {y0}");
    let request = |initial, inputs| request(initial, inputs, 2000.0, 0.5, Method::Automatic);
    let angle = SimplePendulum { m: 1.0, l, g, c: 0.0 };
    let natural = CartesianPendulum { m: 1.0, l, g };
    let runs: [(&str, Simulation); 2] = [
        ("angle", angle.simulate(&request(vec![std::f64::consts::FRAC_PI_2, 0.0], vec![0.0]), &mut |_| {}).unwrap()),
        ("natural coordinates", natural.simulate(&request(vec![1.0, 0.0, 0.0, 0.0], Vec::new()), &mut |_| {}).unwrap()),
    ];
    for (name, run) in runs {
        assert_eq!(run.times.len(), 4001, "{name}");
        let mut largest: f64 = 0.0;
        for (t, state) in run.times.iter().zip(&run.states) {
            let (x, y) = exact(*t);
            let (at_x, at_y) =
                if name == "angle" { (l * state[0].sin(), -l * state[0].cos()) } else { (state[0], state[1]) };
            largest = largest.max((at_x - x).abs()).max((at_y - y).abs());
        }
        assert!(largest < 1e-5, "{name}: largest error {largest:e}");
        let total = run.total_energy();
        let drift = total.iter().map(|value| (value - total[0]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-6, "{name}: energy drift {drift:e}");
    }
}

/// The closed form of the N-four-bar's parallelogram motion (below): the cranks' angle and rate.
struct Parallelogram {
    m: f64,
    r: f64,
    quarter: f64,
}

impl Parallelogram {
    /// Started upright, every crank at `−1/l` (B0 at 1 m/s along +x).
    fn new(n: f64, l: f64, g: f64) -> Parallelogram {
        let a = g * ((n + 1.0) / 2.0 + n) / (l * ((n + 1.0) / 3.0 + n));
        let energy = 0.5 / (l * l) + a;
        let m = 2.0 * a / (energy + a);
        Parallelogram { m, r: ((energy + a) / 2.0).sqrt(), quarter: amplitude(0.0, m).1 }
    }

    /// `θ = 2 am(K − r t) − π/2`.
    fn angle(&self, t: f64) -> f64 {
        2.0 * amplitude(self.quarter - self.r * t, self.m).0 - std::f64::consts::FRAC_PI_2
    }

    /// `θ̇ = −2 r dn(K − r t)`.
    fn rate(&self, t: f64) -> f64 {
        let (sn, _, _) = jacobi(self.quarter - self.r * t, self.m);
        -2.0 * self.r * (1.0 - self.m * sn * sn).sqrt()
    }
}

/// A02, the N-four-bar mechanism (N = 4: nine 1 kg, 1 m links, written by positions and
/// orientations), started with the cranks upright and B0 (crank 0's free end) moving at +1 m/s.
/// On the parallelogram branch every crank is at one angle θ (from +x) and every coupler level,
/// so the mechanism is a pendulum of inertia `J = (N+1) m l²/3 + N m l²` under
/// `V = (N+1) m g l sin θ / 2 + N m g l sin θ`: with `φ = θ + π/2`, `φ̈ = −a sin φ`,
/// `a = g ((N+1)/2 + N) / (l ((N+1)/3 + N))`. Started at `φ = π`, `φ̇ = −1`, its energy
/// `ε = ½ φ̇² − a cos φ` exceeds `a`: it turns over, `φ/2 = am(K − r t | k²)` with
/// `k² = 2a/(ε + a)` and `r = √((ε + a)/2)` (Lawden, "Elliptic Functions and Applications",
/// 1989, §5.2).
///
/// Checked here by the multiplier form up to the first singular configuration (the cranks
/// horizontal, at t ≈ 0.74 s), where the eight loop equations fall to rank four. Through those
/// passes the multiplier form changes branch: any residual `K` of the loop equations turns the
/// crossing of the two branches (`Δθ (θ − Δθ/2) = 0` for a crank's angle relative to its
/// neighbour) into a hyperbola `Δθ (θ − Δθ/2) = K`, which an integrator that resolves it
/// follows onto the other branch (measured: crank 0 stops at the first pass). The test after
/// this one runs the benchmark's 20 s by the augmented Lagrangian.
#[test]
fn a02_the_n_four_bar_mechanism_up_to_its_first_singular_position() {
    let (mass, l, g) = (1.0f64, 1.0f64, 9.81f64);
    let closed_form = Parallelogram::new(4.0, l, g);
    let theta = |t: f64| closed_form.angle(t);
    assert!((theta(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // The first singular configuration, θ = 0, comes after the checked interval.
    assert!(theta(0.7) > 0.05, "{}", theta(0.7));
    let upright = std::f64::consts::FRAC_PI_2;
    let mut initial = vec![upright; 5];
    initial.extend([0.0; 4]);
    initial.extend([-1.0 / l; 5]);
    initial.extend([0.0; 4]);
    let request = request(initial, Vec::new(), 0.7, 0.01, Method::Explicit);
    let run = NFourBar { m: mass, l, g }.simulate(&request, &mut |_| {}).unwrap();
    assert_eq!(run.times.len(), 71);
    assert!(run.redundant_constraints.is_empty(), "{:?}", run.redundant_constraints);
    let (mut largest, mut parallel): (f64, f64) = (0.0, 0.0);
    for (t, state) in run.times.iter().zip(&run.states) {
        let exact = theta(*t);
        let b0 = (l * state[0].cos() - l * exact.cos()).abs().max((l * state[0].sin() - l * exact.sin()).abs());
        largest = largest.max(b0);
        // Every crank at crank 0's angle, every coupler level.
        parallel = state[1..5].iter().fold(parallel, |worst, angle| worst.max((angle - state[0]).abs()));
        parallel = state[5..9].iter().fold(parallel, |worst, angle| worst.max(angle.sin().abs()));
    }
    assert!(largest < 1e-8, "B0 off the closed form by {largest:e} m");
    assert!(parallel < 1e-8, "the linkage left the parallelogram by {parallel:e} rad");
    let total = run.total_energy();
    let drift = total.iter().map(|value| (value - total[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-8, "energy drift {drift:e}");
}

/// The redundant constraints of an overconstrained mechanism (the class of A04, Bricard's
/// mechanism): three cranks and one coupler, four loop equations of rank three, released from
/// rest with the cranks 45° below the horizontal. On its one motion every crank is at one angle θ
/// and the coupler level: a pendulum of inertia `J = m l² + mc l²` under
/// `V = (3 m / 2 + mc) g l sin θ`, so with `φ = θ + π/2` (from hanging), `φ̈ = −a sin φ`,
/// `a = g (3m/2 + mc) / (l (m + mc))`, and `sin(φ/2) = k sn(K − √a t | k²)` with
/// `k = sin(φ₀/2)` (as A01). The simulation names the repeating row, drops it from the
/// equations of motion (its multiplier zero), and follows the closed form; a linearisation,
/// which needs one dependent coordinate per constraint, is refused naming it.
#[test]
fn an_overconstrained_mechanism_moves_as_its_closed_form_says() {
    use lagrange_models::OverconstrainedParallelogram;
    use lagrange_runtime::constrained::{constrained_accelerations, partition};
    use lagrange_runtime::nalgebra::SVector;
    use lagrange_runtime::traits::{Constrained, Mechanical};
    use lagrange_runtime::Error;
    let (m, mc, l, g) = (1.0f64, 2.0f64, 1.0f64, 9.81f64);
    let a = g * (1.5 * m + mc) / (l * (m + mc));
    let start = -std::f64::consts::FRAC_PI_4;
    let k = ((start + std::f64::consts::FRAC_PI_2) / 2.0).sin();
    let (_, _, quarter) = jacobi(0.0, k * k);
    let theta = |t: f64| {
        let (sn, _, _) = jacobi(quarter - a.sqrt() * t, k * k);
        2.0 * (k * sn).asin() - std::f64::consts::FRAC_PI_2
    };
    assert!((theta(0.0) - start).abs() < 1e-12);
    let linkage = OverconstrainedParallelogram { m, mc, l, g };
    let request =
        request(vec![start, start, start, 0.0, 0.0, 0.0, 0.0, 0.0], Vec::new(), 10.0, 0.05, Method::Automatic);
    let run = linkage.simulate(&request, &mut |_| {}).unwrap();
    assert_eq!(run.redundant_constraints, ["end_y"]);
    let (mut largest, mut parallel): (f64, f64) = (0.0, 0.0);
    for (t, state) in run.times.iter().zip(&run.states) {
        largest = largest.max((state[0] - theta(*t)).abs());
        parallel = parallel.max((state[1] - state[0]).abs()).max((state[2] - state[0]).abs()).max(state[3].abs());
    }
    assert!(largest < 1e-7, "θ off the closed form by {largest:e} rad");
    assert!(parallel < 1e-8, "the linkage left the parallelogram by {parallel:e} rad");
    let total = run.total_energy();
    let drift = total.iter().map(|value| (value - total[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-8, "energy drift {drift:e}");
    // Mid-swing the multipliers solve M q̈ = f + Cᵀλ with C q̈ = γ, every one finite.
    let state = &run.states[7];
    let q = SVector::<f64, 4>::from_column_slice(&state[..4]);
    let q_dot = SVector::<f64, 4>::from_column_slice(&state[4..]);
    let (q_ddot, lambda) = constrained_accelerations(&linkage, 0.0, &q, &q_dot, &SVector::zeros()).unwrap();
    let (mass, forcing) = linkage.mass_matrix_and_forcing(0.0, &q, &q_dot, &SVector::zeros());
    let (rows, _) = linkage.constraint_rows(0.0, &q);
    let dynamics = mass * q_ddot - forcing - rows.transpose() * lambda;
    let kinematics = rows * q_ddot - linkage.constraint_acceleration(0.0, &q, &q_dot);
    assert!(dynamics.amax() < 1e-9 && kinematics.amax() < 1e-9, "{dynamics} {kinematics}");
    assert!(lambda.iter().all(|value| value.is_finite()));
    // The common angle's acceleration is the pendulum's.
    assert!((q_ddot[0] + a * (q[0] + std::f64::consts::FRAC_PI_2).sin()).abs() < 1e-8, "{q_ddot}");
    assert!(matches!(
        partition(&linkage, 0.0, &q),
        Err(Error::RedundantConstraint { constraint, .. }) if constraint == "end_y"
    ));
}

/// A02 over the benchmark's 20 s, through its twenty singular configurations (every half turn
/// the linkage lies flat and gains four degrees of freedom), by the augmented Lagrangian
/// (Bayo and Avello's, `ConstraintFormulation::AugmentedLagrangian`). The benchmark's reference
/// is point B0's position and velocity; the motion is the parallelogram's (every crank turning
/// together, the couplers level), so the reference here is the closed form of that pendulum
/// turning over (see the test above), `θ̇ = −2 r dn(K − r t)`. The benchmark allows 1e-3 m.
#[test]
fn a02_the_n_four_bar_mechanism_through_its_singular_positions() {
    use lagrange_runtime::integrate::ConstraintFormulation;
    let (mass, l, g) = (1.0f64, 1.0f64, 9.81f64);
    let closed_form = Parallelogram::new(4.0, l, g);
    let (theta, theta_dot) = (|t: f64| closed_form.angle(t), |t: f64| closed_form.rate(t));
    assert!((theta_dot(0.0) + 1.0 / l).abs() < 1e-12);
    // θ turns from π/2 past −19π: twenty flat passes.
    let passes = ((std::f64::consts::FRAC_PI_2 - theta(20.0)) / std::f64::consts::PI).floor();
    assert_eq!(passes, 20.0);
    let upright = std::f64::consts::FRAC_PI_2;
    let mut initial = vec![upright; 5];
    initial.extend([0.0; 4]);
    initial.extend([-1.0 / l; 5]);
    initial.extend([0.0; 4]);
    // The default penalty, and a decade either side: the result does not hang on it.
    for (penalty, method) in [
        (ConstraintFormulation::DEFAULT_PENALTY, Method::Explicit),
        (ConstraintFormulation::DEFAULT_PENALTY, Method::Automatic),
        (ConstraintFormulation::DEFAULT_PENALTY / 10.0, Method::Explicit),
        (ConstraintFormulation::DEFAULT_PENALTY * 10.0, Method::Explicit),
    ] {
        // 400 output steps, as the benchmark measures.
        let mut request = request(initial.clone(), Vec::new(), 20.0, 0.05, method);
        request.constraints = ConstraintFormulation::AugmentedLagrangian { penalty };
        let run = NFourBar { m: mass, l, g }.simulate(&request, &mut |_| {}).unwrap();
        assert_eq!(run.times.len(), 401);
        let (mut position, mut velocity): (f64, f64) = (0.0, 0.0);
        for (t, state) in run.times.iter().zip(&run.states) {
            let (exact, rate) = (theta(*t), theta_dot(*t));
            position = position
                .max((l * state[0].cos() - l * exact.cos()).abs())
                .max((l * state[0].sin() - l * exact.sin()).abs());
            velocity = velocity
                .max((l * state[9] * state[0].sin() - l * rate * exact.sin()).abs())
                .max((l * state[9] * state[0].cos() - l * rate * exact.cos()).abs());
        }
        let total = run.total_energy();
        let drift = total.iter().map(|value| (value - total[0]).abs()).fold(0.0, f64::max);
        println!(
            "penalty {penalty:e}, {method}: B0 {position:.2e} m, {velocity:.2e} m/s; energy {drift:.2e} J; {:?}",
            run.statistics
        );
        assert!(position < 1e-4, "penalty {penalty:e}, {method}: B0 off the closed form by {position:e} m");
        assert!(velocity < 1e-3, "penalty {penalty:e}, {method}: B0's velocity off by {velocity:e} m/s");
        assert!(drift < 1e-4, "penalty {penalty:e}, {method}: energy drift {drift:e} J");
    }
}

/// Bricard's mechanism (A04) as an independent check computes it: its own chain of rotations
/// in nalgebra, its one degree of freedom followed by closing the loop numerically (Gauss–Newton
/// on the five loop rows for the last four joints, at a given first joint angle θ), and its
/// motion from rest by the energy integral: with `T = ½ μ(θ) θ̇²`, the time to reach θ is
/// `∫₀^θ √(μ / 2(V₀ − V)) dθ`. μ comes from the bodies' velocities per unit θ̇, by central
/// differences of the closed configurations. Nothing here uses the derived equations.
struct BricardByEnergy {
    m: f64,
    l: f64,
    c: f64,
    g: f64,
}

/// The five rods' orientations and centres, and the loop's five residuals, at joint angles `q`.
struct BricardPose {
    orientations: [lagrange_runtime::nalgebra::Matrix3<f64>; 5],
    centres: [lagrange_runtime::nalgebra::Vector3<f64>; 5],
    p3: lagrange_runtime::nalgebra::Vector3<f64>,
    residual: [f64; 5],
}

impl BricardByEnergy {
    fn pose(&self, q: &[f64; 5]) -> BricardPose {
        use lagrange_runtime::nalgebra::{Matrix3, Rotation3, Vector3};
        let l = self.l;
        let axes = [Vector3::y_axis(), Vector3::z_axis(), Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
        // Each rod's direction on its own axes, from the joint that carries it.
        let rods = [
            Vector3::new(l, 0.0, 0.0),
            Vector3::new(0.0, -l, 0.0),
            Vector3::new(0.0, 0.0, l),
            Vector3::new(-l, 0.0, 0.0),
            Vector3::new(0.0, l, 0.0),
        ];
        let mut orientation = Matrix3::identity();
        let mut joint = Vector3::zeros();
        let mut orientations = [Matrix3::identity(); 5];
        let mut centres = [Vector3::zeros(); 5];
        let mut p3 = Vector3::zeros();
        for k in 0..5 {
            orientation *= Rotation3::from_axis_angle(&axes[k], q[k]).into_inner();
            orientations[k] = orientation;
            centres[k] = joint + orientation * rods[k] / 2.0;
            joint += orientation * rods[k];
            if k == 1 {
                p3 = joint;
            }
        }
        let axis = orientation.column(0);
        let residual = [joint.x, joint.y, joint.z - l, axis.y, axis.z];
        BricardPose { orientations, centres, p3, residual }
    }

    /// The last four joint angles closing the loop at first angle θ, from `guess`.
    fn close(&self, theta: f64, guess: [f64; 4]) -> [f64; 5] {
        use lagrange_runtime::nalgebra::{SMatrix, SVector};
        let mut q = [theta, guess[0], guess[1], guess[2], guess[3]];
        for _ in 0..50 {
            let residual = SVector::<f64, 5>::from(self.pose(&q).residual);
            let mut jacobian = SMatrix::<f64, 5, 4>::zeros();
            for j in 0..4 {
                let h = 1e-7;
                let (mut ahead, mut behind) = (q, q);
                ahead[j + 1] += h;
                behind[j + 1] -= h;
                let difference = (SVector::from(self.pose(&ahead).residual)
                    - SVector::from(self.pose(&behind).residual))
                    / (2.0 * h);
                jacobian.set_column(j, &difference);
            }
            // Least squares: the five rows have rank four on the mechanism's curve.
            let step = jacobian.svd(true, true).solve(&residual, 1e-12).unwrap();
            for j in 0..4 {
                q[j + 1] -= step[j];
            }
            if step.amax() < 1e-15 {
                break;
            }
        }
        q
    }

    fn potential(&self, pose: &BricardPose) -> f64 {
        pose.centres.iter().map(|centre| self.m * self.g * centre.y).sum()
    }

    /// `μ(θ) = 2T/θ̇²`, and the closed pose, at θ.
    fn inertia(&self, theta: f64, guess: [f64; 4]) -> (f64, [f64; 5]) {
        use lagrange_runtime::nalgebra::{Matrix3, Vector3};
        let h = 1e-5;
        let q = self.close(theta, guess);
        let rest = [q[1], q[2], q[3], q[4]];
        let (ahead, behind) = (self.pose(&self.close(theta + h, rest)), self.pose(&self.close(theta - h, rest)));
        let pose = self.pose(&q);
        let (along, across) = (self.m * 2.0 * self.c.powi(2) / 12.0, self.m * (self.l.powi(2) + self.c.powi(2)) / 12.0);
        let inertias = [
            Matrix3::from_diagonal(&Vector3::new(along, across, across)),
            Matrix3::from_diagonal(&Vector3::new(across, along, across)),
            Matrix3::from_diagonal(&Vector3::new(across, across, along)),
            Matrix3::from_diagonal(&Vector3::new(along, across, across)),
            Matrix3::from_diagonal(&Vector3::new(across, along, across)),
        ];
        let mut mu = 0.0;
        for k in 0..5 {
            let velocity = (ahead.centres[k] - behind.centres[k]) / (2.0 * h);
            let rate = (ahead.orientations[k] - behind.orientations[k]) / (2.0 * h);
            let spin = pose.orientations[k].transpose() * rate;
            let omega = Vector3::new(spin[(2, 1)], spin[(0, 2)], spin[(1, 0)]);
            mu += self.m * velocity.norm_squared() + omega.dot(&(inertias[k] * omega));
        }
        (mu, q)
    }

    /// The time from rest at θ = 0 to θ, by three-point Gauss–Legendre on 200 panels after
    /// `θ' = θ (1 − cos φ) / 2`, which makes the square-root singularities at the ends of a
    /// swing (where V = V₀) smooth.
    fn time_to(&self, theta: f64) -> f64 {
        let v0 = self.potential(&self.pose(&[0.0; 5]));
        let (nodes, weights) = ([-(0.6f64.sqrt()), 0.0, 0.6f64.sqrt()], [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0]);
        let panels = 200;
        let width = std::f64::consts::PI / panels as f64;
        let mut guess = [0.0; 4];
        let mut total = 0.0;
        for panel in 0..panels {
            for (node, weight) in nodes.iter().zip(weights) {
                let phi = width * (panel as f64 + 0.5 + node / 2.0);
                let at = theta * (1.0 - phi.cos()) / 2.0;
                let (mu, q) = self.inertia(at, guess);
                guess = [q[1], q[2], q[3], q[4]];
                let fall = v0 - self.potential(&self.pose(&q));
                total += weight * width / 2.0 * (mu / (2.0 * fall)).sqrt() * theta / 2.0 * phi.sin();
            }
        }
        total
    }
}

/// A04, Bricard's mechanism (five rods of 1 kg and 1 m, section 0.1 m, released at rest in the
/// benchmark's drawn configuration, gravity along −y), over the benchmark's 10 s. The library's
/// reference is P3's trajectory (the joint between rods 2 and 3); its tabulated data are not
/// in this sandbox, but its published plot (reproduced by the OpenSim benchmark suite of
/// Tagliapietra et al., 2015) shows P3 swinging from x = 1 to x = −1 and back every 5 s, down to
/// z = −1/2 and up to y ≈ −0.87 mid-swing. The check here is sharper and independent:
/// [`BricardByEnergy`] gives the times the first joint takes to turn a quarter (π/2) and a half
/// (π, where the mechanism comes to rest mirrored) of its swing, which the simulation must
/// match; P3's extremes are the configuration curve's, (−1, −1, 0) and (0, −√3/2, −1/2); the
/// loop's five rows repeat one (rank four), which the simulation names; the energy is kept.
#[test]
fn a04_bricards_mechanism_swings_as_its_energy_integral_says() {
    use lagrange_models::BricardMechanism;
    use lagrange_runtime::integrate::{ConstraintFormulation, StopCondition};
    use std::f64::consts::{FRAC_PI_2, PI};
    let (m, l, c, g) = (1.0, 1.0, 0.1, 9.81);
    let oracle = BricardByEnergy { m, l, c, g };
    // The mirrored rest configuration is on the curve, at the same height: the swing's end.
    let mirrored = oracle.close(PI, [0.1, 3.0, 0.1, 3.0]);
    assert!(
        mirrored.iter().zip([PI, 0.0, PI, 0.0, PI]).all(|(q, expected)| (q - expected).abs() < 1e-9),
        "{mirrored:?}"
    );
    let (quarter, half) = (oracle.time_to(FRAC_PI_2), oracle.time_to(PI));
    println!("energy integral: θ = π/2 at {quarter:.9} s, θ = π at {half:.9} s");
    // The published plot: x = −1 at about 2.5 s.
    assert!((half - 2.5).abs() < 0.05, "{half}");
    let mechanism = BricardMechanism { m, l, c, g };
    for formulation in [ConstraintFormulation::Multipliers, ConstraintFormulation::augmented_lagrangian()] {
        let mut request = request(vec![0.0; 10], Vec::new(), 10.0, 0.01, Method::Explicit);
        request.constraints = formulation;
        let run = mechanism.simulate(&request, &mut |_| {}).unwrap();
        assert_eq!(run.redundant_constraints.len(), 1, "{:?}", run.redundant_constraints);
        let total = run.total_energy();
        let drift = total.iter().map(|value| (value - total[0]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-6, "{formulation}: energy drift {drift:e} J");
        let p3 = |k: usize| {
            (
                run.outputs.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min),
                run.outputs.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max),
            )
        };
        let ((x_low, x_high), (_, y_high), (z_low, _)) = (p3(0), p3(1), p3(2));
        assert!((x_low + 1.0).abs() < 1e-4 && (x_high - 1.0).abs() < 1e-12, "{formulation}: x {x_low} … {x_high}");
        assert!(
            (y_high + 3f64.sqrt() / 2.0).abs() < 1e-6 && (z_low + 0.5).abs() < 1e-6,
            "{formulation}: y up to {y_high}, z down to {z_low}"
        );
        // The times the first joint reaches π/2 and comes to rest, by the integrator's events.
        for (target, expected, condition) in [
            (FRAC_PI_2, quarter, StopCondition::new("q1 = π/2", |_, state, _, _| state[0] - FRAC_PI_2)),
            (PI, half, StopCondition::new("q1' = 0", |_, state, _, _| state[5])),
        ] {
            let mut request = request.clone();
            request.stop_when = Some(condition);
            let stopped = mechanism.simulate(&request, &mut |_| {}).unwrap();
            let at = stopped.stopped_at.unwrap();
            let reached = stopped.states.last().unwrap()[0];
            println!("{formulation}: θ = {reached:.9} at {at:.9} s (energy integral: {expected:.9} s)");
            assert!((at - expected).abs() < 1e-7, "{formulation}: θ = {target} at {at} s, not {expected} s");
            assert!((reached - target).abs() < 1e-6, "{formulation}: θ = {reached} where {target} was expected");
            // P3 there, against the loop closed independently.
            let closed = oracle.pose(&oracle.close(target, [-0.5, target, -0.5, target])).p3;
            let recorded = stopped.outputs.last().unwrap();
            let off = (0..3).map(|k| (recorded[k] - closed[k]).abs()).fold(0.0, f64::max);
            assert!(off < 1e-6, "{formulation}: P3 {recorded:?} where the closed loop has {closed}");
        }
    }
}

/// A05, the stiff flyball governor, over the benchmark's 10 s from its drawn start (slider at
/// 0.5 m, rods 30° below the horizontal, couplers at rest length, shaft at 2π rad/s). The
/// library's reference is the slider's height s; its tabulated data are not in this sandbox,
/// its published plot shows s swinging between 0.50 and 0.745 m about once a second. The
/// reference here is an independent derivation: SymPy's `KanesMethod` from its own frames and
/// the couplers as forces along their lines (Newton's route: no energies, no dissipation
/// function), integrated by SciPy's Radau at a relative tolerance of 1e-12
/// (`bench/peers/multibody_a05.py --reference` prints these values). Two invariants are
/// checked besides: the angular momentum about the shaft (nothing turns it), written out here
/// by hand, and the energy, which only the dampers change, and only downwards.
#[test]
fn a05_the_stiff_flyball_governor_against_an_independent_derivation() {
    // s at t = 1, 2, …, 10 s, from SymPy + SciPy Radau (rtol 1e-12, atol 1e-14).
    let reference = [
        0.501420922380,
        0.505909294297,
        0.513246078340,
        0.523223371026,
        0.535563103722,
        0.549928665906,
        0.565938157719,
        0.583178336710,
        0.601218402047,
        0.619622917061,
    ];
    let governor = lagrange_models::FlyballGovernor::benchmark();
    let alpha = std::f64::consts::FRAC_PI_6;
    let initial = vec![0.0, 0.5, alpha, alpha, 2.0 * std::f64::consts::PI, 0.0, 0.0, 0.0];
    // The angular momentum about the vertical: φ̇ times the inertia about it of the shaft, the
    // slider, and each rod (across it cos²a, along it sin²a, plus its centre's offset) and ball.
    let spin = |state: &[f64]| {
        let g = &governor;
        let arm = |angle: f64| {
            g.rod_across * angle.cos().powi(2)
                + g.rod_along * angle.sin().powi(2)
                + g.mr * (g.a / 2.0 + g.l / 2.0 * angle.cos()).powi(2)
                + g.mb * (g.a / 2.0 + g.l * angle.cos()).powi(2)
        };
        state[4] * (g.shaft_inertia + g.slider_inertia + arm(state[2]) + arm(state[3]))
    };
    let mut explicit_rhs = 0;
    for method in [Method::Explicit, Method::Automatic, Method::Radau] {
        let mut request = request(initial.clone(), Vec::new(), 10.0, 0.01, method);
        request.tolerances = Tolerances { relative: 1e-8, absolute: 1e-10 };
        let run = governor.simulate(&request, &mut |_| {}).unwrap();
        let error =
            reference.iter().enumerate().map(|(k, s)| (run.states[100 * (k + 1)][1] - s).abs()).fold(0.0, f64::max);
        let (low, high) = run
            .states
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), state| (low.min(state[1]), high.max(state[1])));
        let turning = run.states.iter().map(|state| (spin(state) - spin(&run.states[0])).abs()).fold(0.0, f64::max);
        // The dampers only take energy: it never rises between recorded times (to the tolerance's
        // share of it), and they take it at the recorded power's rate, never negative.
        let power = run.output_names.iter().position(|name| *name == "damping_power").unwrap();
        let total = run.total_energy();
        let rise = total.windows(2).map(|pair| pair[1] - pair[0]).fold(0.0, f64::max);
        let lost = total[0] - total.last().unwrap();
        assert!(rise < 1e-7 * total[0].abs(), "{method}: the energy rose by {rise:e} J");
        assert!(run.outputs.iter().all(|outputs| outputs[power] >= 0.0), "{method}: a damper gave energy");
        println!(
            "{method}: s off the reference by {error:.2e} m, between {low:.4} and {high:.4} m; spin {turning:.2e}; \
             {lost:.4e} J dissipated; {:?}",
            run.statistics
        );
        // The published plot's range.
        assert!((low - 0.5).abs() < 0.005 && (high - 0.745).abs() < 0.005, "{method}: s between {low} and {high}");
        // To the tolerance's share of it (some 50 kg m²/s).
        let momentum = spin(&run.states[0]).abs();
        assert!(
            turning < 1e-7 * momentum,
            "{method}: the angular momentum about the shaft changed by {turning:e} of {momentum}"
        );
        match method {
            Method::Explicit => {
                explicit_rhs = run.statistics.rhs_evaluations;
                assert!(error < 1e-9, "{method}: s off the reference by {error:e} m");
            }
            _ => {
                // The stiff method, with the emitted Jacobian, at a fifth of the explicit one's
                // work or less (the automatic one runs explicitly until its steps are held at
                // their stability bound, 0.95 s here), and to the tolerance: measured 8e-10 m.
                assert!(run.statistics.rhs_evaluations * 5 < explicit_rhs, "{method}: {:?}", run.statistics);
                assert!(run.statistics.jacobian_evaluations > 0);
                assert!(error < 1e-8, "{method}: s off the reference by {error:e} m");
            }
        }
    }
}
