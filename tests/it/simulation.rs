//! `Model::simulate` of generated models against a second derivation of the same system, and
//! against what mechanics says of energy and constraints.

use lagrange_models::{CartesianPendulum, DoublePendulum, FourBar, SimplePendulum};
use lagrange_reports::constrained::{four_bar, lowest_four_bar_equilibrium};
use lagrange_runtime::integrate::{Simulation, SimulationRequest, Tolerances};
use lagrange_runtime::model::Model;

fn request(initial: Vec<f64>, inputs: Vec<f64>, end: f64) -> SimulationRequest {
    SimulationRequest {
        initial,
        inputs,
        start: 0.0,
        end,
        output_step: 0.05,
        tolerances: Tolerances { relative: 1e-11, absolute: 1e-13 },
    }
}

fn simulated<M: Model>(model: &M, request: &SimulationRequest) -> Simulation {
    model.simulate(request, &mut |_| {}).unwrap()
}

/// The largest `|T + V − (T + V)(t₀)|` of a run.
fn energy_change(simulation: &Simulation) -> f64 {
    let total = simulation.total_energy();
    total.iter().map(|value| (value - total[0]).abs()).fold(0.0, f64::max)
}

/// The bob of `CartesianPendulum` (x, y and the rod as a constraint) moves as the angle of
/// `SimplePendulum` says: `x = l sin θ`, `y = −l cos θ`, `ẋ = l cos θ θ̇`, `ẏ = l sin θ θ̇`, at
/// every recorded time of a swing of 0.5 rad over ten seconds (two derivations, one with a
/// multiplier and one without).
#[test]
fn the_cartesian_pendulum_moves_as_the_angle_pendulum_says() {
    let (m, l, g) = (1.5, 0.8, 9.81);
    let angle = SimplePendulum { m, l, g, c: 0.0 };
    let swing = simulated(&angle, &request(vec![0.5, 0.0], vec![0.0], 10.0));
    let cartesian = CartesianPendulum { m, l, g };
    let start = vec![l * 0.5f64.sin(), -l * 0.5f64.cos(), 0.0, 0.0];
    let bob = simulated(&cartesian, &request(start, Vec::new(), 10.0));
    assert_eq!(CartesianPendulum::state_names(), ["x", "y", "x.dot()", "y.dot()"]);
    assert_eq!(swing.times, bob.times);
    assert_eq!(swing.times.len(), 201);
    for (angle, bob) in swing.states.iter().zip(&bob.states) {
        let (theta, rate) = (angle[0], angle[1]);
        let expected = [l * theta.sin(), -l * theta.cos(), l * theta.cos() * rate, l * theta.sin() * rate];
        for (value, wanted) in bob.iter().zip(expected) {
            assert!((value - wanted).abs() < 1e-8, "{bob:?} against {expected:?}");
        }
    }
    // The drift one output interval's integration leaves before the projection: within a
    // hundred times the relative tolerance (1e-11) of a unit-sized state.
    let (position, velocity) = bob.constraint_drift.unwrap();
    assert!(position < 1e-9 && velocity < 1e-9, "{position} {velocity}");
    assert!(energy_change(&bob) < 1e-9 && energy_change(&swing) < 1e-9);
}

/// A conservative model keeps T + V through a large, irregular motion (the double pendulum
/// from both rods horizontal), and a damped one loses it monotonically (`d(T + V)/dt = −2D`).
#[test]
fn energy_is_kept_without_damping_and_lost_with_it() {
    let pendulum = DoublePendulum { m1: 1.0, m2: 0.7, l1: 1.0, l2: 0.6, g: 9.81 };
    let start = std::f64::consts::FRAC_PI_2;
    let motion = simulated(&pendulum, &request(vec![start, start, 0.0, 0.0], Vec::new(), 20.0));
    // Both rods horizontal is T + V = 0; the scale is the largest drop of V, both hanging.
    let scale = ((pendulum.m1 + pendulum.m2) * pendulum.l1 + pendulum.m2 * pendulum.l2) * pendulum.g;
    assert!(energy_change(&motion) < 1e-9 * scale, "{}", energy_change(&motion));
    let damped = SimplePendulum { m: 1.0, l: 1.0, g: 9.81, c: 0.3 };
    let decay = simulated(&damped, &request(vec![2.0, 0.0], vec![0.0], 10.0));
    let total = decay.total_energy();
    assert!(total.windows(2).all(|pair| pair[1] <= pair[0] + 1e-12));
    assert!(total[total.len() - 1] < total[0] - 1.0, "{total:?}");
}

/// The four-bar from an inconsistent state (the crank turned 0.3 rad from equilibrium, the other
/// links left where they were) starts from its assembled configuration, with the crank's angle
/// kept, and stays on its loop with its energy.
#[test]
fn the_four_bar_starts_assembled_and_stays_on_its_loop() {
    let bar: FourBar = four_bar();
    let equilibrium = lowest_four_bar_equilibrium(&bar).unwrap();
    let mut initial: Vec<f64> = equilibrium.iter().copied().collect();
    initial[0] += 0.3;
    initial.extend([0.0; 3]);
    let motion = simulated(&bar, &request(initial.clone(), Vec::new(), 5.0));
    let first = &motion.states[0];
    assert_eq!(first[0], initial[0], "the crank, an independent coordinate, is kept");
    assert!((first[1] - initial[1]).abs() > 1e-3, "the coupler is moved onto the loop");
    let loop_x = bar.l1 * first[0].cos() + bar.l2 * first[1].cos() - bar.d - bar.l3 * first[2].cos();
    let loop_y = bar.l1 * first[0].sin() + bar.l2 * first[1].sin() - bar.l3 * first[2].sin();
    assert!(loop_x.abs() < 1e-12 && loop_y.abs() < 1e-12, "{loop_x} {loop_y}");
    let (position, velocity) = motion.constraint_drift.unwrap();
    assert!(position < 1e-9 && velocity < 1e-9, "{position} {velocity}");
    let initial_energy = motion.total_energy()[0];
    assert!(energy_change(&motion) < 1e-8 * initial_energy.abs().max(1.0));
    // It swings: released 0.3 rad from equilibrium, the crank passes to the other side of it.
    let crank: Vec<f64> = motion.states.iter().map(|state| state[0]).collect();
    assert!(crank.iter().any(|&angle| angle < equilibrium[0]));
}

/// From its declared operating point a steady motion stays steady: the conical pendulum keeps
/// its cone angle and precession, and Bainum's station its equilibrium cable length (a solved
/// unknown) and spin, every coordinate `q₀ + q̇₀ t` and every rate `q̇₀`.
#[test]
fn a_steady_motion_simulated_from_its_operating_point_stays_steady() {
    fn stays_steady<M: Model>(model: &M, end: f64) {
        let (state, inputs) = model.operating_state().unwrap();
        let motion = simulated(model, &request(state.clone(), inputs, end));
        let n = state.len() / 2;
        for (recorded, &t) in motion.states.iter().zip(&motion.times) {
            for i in 0..n {
                let (q, rate) = (state[i] + state[n + i] * t, state[n + i]);
                let scale = 1.0 + q.abs() + rate.abs();
                assert!((recorded[i] - q).abs() < 1e-8 * scale, "{}: {recorded:?} at {t}", M::model_name());
                assert!((recorded[n + i] - rate).abs() < 1e-8 * scale, "{}: {recorded:?}", M::model_name());
            }
        }
    }
    let cone = lagrange_models::ConicalPendulum { m: 1.0, l: 1.0, g: 9.81, theta0: 0.4 };
    assert!(cone.operating_state().unwrap().0[3] > 0.0, "it precesses");
    stays_steady(&cone, 5.0);
    let station = lagrange_reports::Case::Nonsymmetric.nominal();
    assert!(station.operating_state().unwrap().0.iter().any(|&value| value > 200.0), "l = l_eq");
    stays_steady(&station, 30.0);
}
