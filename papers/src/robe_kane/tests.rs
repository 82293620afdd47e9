//! Tests of the Robe–Kane module. The oracle, [`Reference`], is checked against the test vectors
//! of `shared/reference/robe-kane-vectors.json` (copied byte for byte to
//! `tests/data/robe-kane-vectors.json`, so that the tests do not need `shared/`); the first
//! integrals against closed forms of `robe-kane-model.md` and against the identity
//! `h = E − Ω H·n3`; every expected number comes from the vectors file, a closed form or an
//! independent computation, never from the code's own output.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use lagrange_runtime::integrate::Tolerances;
use lagrange_runtime::nalgebra::{Matrix6, Vector3, Vector6};
use lagrange_runtime::traits::SpeedState;
use lagrange_study::progress::Progress;
use serde::Deserialize;

use super::invariants::{
    angular_momentum, elastic_energy, energy, gravity_potential, jacobi_integral, kinetic_energy, kinetic_parts,
    rotation_123,
};
use super::output::{derivatives, parse_cases, run, Case};
use super::station::{connector_stiffness, run_station, simulate_station, station_csv, Beam, Station, StationRun};
use super::*;
use crate::tests::assert_within;
use lagrange_models::{RobeKanePaperGravity, RobeKanePotentialGravity};

/// The vectors file, relative to this crate.
const VECTORS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/robe-kane-vectors.json");

/// The file's `normalized` entry.
#[derive(Debug, Deserialize)]
struct NormalizedVectors {
    omega_bar: f64,
    #[serde(rename = "p_over_L_pp")]
    p_over_l_pp: [f64; 3],
    omega_over_wbar_p: [f64; 3],
    theta_pp: [f64; 3],
    psi_p: [f64; 3],
}

/// The file's `intermediates`.
#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Intermediates {
    k: [f64; 3],
    F1C: [f64; 3],
    T1C: [f64; 3],
    F0C: [f64; 3],
    T0C: [f64; 3],
    F1G: [f64; 3],
    T0G: [f64; 3],
    T1G: [f64; 3],
}

/// One case of the vectors file, with its expected values.
#[derive(Debug, Deserialize)]
struct VectorCase {
    name: String,
    params: RobeKaneParameters,
    orbit: Orbit,
    state_vector: [f64; 18],
    expected: BTreeMap<String, [f64; 18]>,
    scales: [f64; 18],
    normalized: NormalizedVectors,
    intermediates: Intermediates,
}

#[derive(Debug, Deserialize)]
struct VectorsFile {
    cases: Vec<VectorCase>,
}

fn vectors() -> &'static [VectorCase] {
    static FILE: OnceLock<VectorsFile> = OnceLock::new();
    &FILE
        .get_or_init(|| {
            let text = std::fs::read_to_string(VECTORS).expect("tests/data/robe-kane-vectors.json");
            serde_json::from_str(&text).expect("the vectors file parses")
        })
        .cases
}

fn case(name: &str) -> &'static VectorCase {
    vectors().iter().find(|case| case.name == name).unwrap_or_else(|| panic!("no case `{name}`"))
}

/// The largest `|actual − expected| / scale` over the components.
fn scaled_difference(actual: &[f64; 18], expected: &[f64; 18], scales: &[f64; 18]) -> f64 {
    (0..18).map(|i| (actual[i] - expected[i]).abs() / scales[i]).fold(0.0, f64::max)
}

fn assert_vector_close(actual: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    let scale = expected.iter().fold(1e-300_f64, |largest, value| largest.max(value.abs()));
    for (index, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= tolerance * scale,
            "{what}[{index}]: expected {e}, got {a} (relative difference {:e})",
            (a - e).abs() / scale
        );
    }
}

#[test]
fn the_vectors_file_has_both_cases() {
    let names: Vec<&str> = vectors().iter().map(|case| case.name.as_str()).collect();
    assert_eq!(names, ["torque_free_diagS", "circular_orbit_fullS"]);
}

#[test]
fn the_copied_vectors_match_the_shared_original_when_present() {
    let original = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/reference/robe-kane-vectors.json");
    if let Ok(original) = std::fs::read(original) {
        assert_eq!(std::fs::read(VECTORS).unwrap(), original, "tests/data/robe-kane-vectors.json is stale");
    }
}

/// The oracle and the generated models run through the same `SpeedState`, so they must agree on
/// its layout: the state `(p, ṗ, ω, θ, θ̇, ψ)` of §1, named as `models/src/robe_kane.rs` does.
#[test]
fn the_oracle_has_the_generated_models_state_layout() {
    let layout = ReferenceModel::speed_state_names();
    assert_eq!(layout.len(), STATE_LENGTH);
    assert_eq!(layout, RobeKanePaperGravity::speed_state_names());
    assert_eq!(layout, RobeKanePotentialGravity::speed_state_names());
    assert_eq!(layout, lagrange_models::RobeKaneExact::speed_state_names());
}

#[test]
fn reference_reproduces_linear_2_87_2_98() {
    for case in vectors() {
        let actual = Reference::PAPER.derivative(&case.params, &case.orbit, &case.state_vector).unwrap();
        let difference = scaled_difference(&actual, &case.expected["linear_2_87_2_98"], &case.scales);
        assert!(difference <= 1e-10, "{}: scaled difference {difference:e}", case.name);
    }
}

#[test]
fn reference_with_the_kinematic_term_reproduces_its_vectors() {
    for case in vectors() {
        let actual = Reference::WITH_KINEMATIC_TERM.derivative(&case.params, &case.orbit, &case.state_vector).unwrap();
        let expected = &case.expected["linear_2_87_2_98_plus_kinematic_term"];
        let difference = scaled_difference(&actual, expected, &case.scales);
        assert!(difference <= 1e-10, "{}: scaled difference {difference:e}", case.name);
        // §8: the kinematic term's variant equals the linearized energy route with the paper's gravity.
        let energy_route = &case.expected["energy_paper_gravity_linearized"];
        let difference = scaled_difference(&actual, energy_route, &case.scales);
        assert!(difference <= 1e-10, "{}: vs the energy route, scaled difference {difference:e}", case.name);
    }
}

#[test]
fn the_kinematic_term_matters_only_with_gravity() {
    // §6.4: with gravity, θ̈ differs at first order (8e-7 scaled in this case, `differences`);
    // the other groups are untouched.
    let case = case("circular_orbit_fullS");
    let paper = Reference::PAPER.derivative(&case.params, &case.orbit, &case.state_vector).unwrap();
    let corrected = Reference::WITH_KINEMATIC_TERM.derivative(&case.params, &case.orbit, &case.state_vector).unwrap();
    let difference = scaled_difference(&paper, &corrected, &case.scales);
    assert!(difference > 1e-7, "the kinematic term is missing: {difference:e}");
    for index in (0..12).chain(15..18) {
        assert_eq!(paper[index], corrected[index], "component {index}");
    }
}

#[test]
fn reference_reproduces_the_intermediates() {
    for case in vectors() {
        let state = State::from_vector(&case.state_vector);
        let loads = Reference::loads(&case.params, &case.orbit, &state);
        let expected = &case.intermediates;
        let what = |name: &str| format!("{}: {name}", case.name);
        assert_vector_close(&loads.k, &expected.k, 1e-13, &what("k"));
        assert_vector_close(loads.f1c.as_slice(), &expected.F1C, 1e-13, &what("F1C"));
        assert_vector_close(loads.t1c.as_slice(), &expected.T1C, 1e-13, &what("T1C"));
        assert_vector_close(loads.f0c.as_slice(), &expected.F0C, 1e-13, &what("F0C"));
        assert_vector_close(loads.t0c.as_slice(), &expected.T0C, 1e-13, &what("T0C"));
        if case.params.gm != 0.0 {
            assert_vector_close(loads.f1g.as_slice(), &expected.F1G, 1e-13, &what("F1G"));
            assert_vector_close(loads.t0g.as_slice(), &expected.T0G, 1e-13, &what("T0G"));
            assert_vector_close(loads.t1g.as_slice(), &expected.T1G, 1e-13, &what("T1G"));
        } else {
            assert!(expected.F1G.iter().chain(&expected.T0G).chain(&expected.T1G).all(|value| *value == 0.0));
            assert_eq!(loads.f1g + loads.t0g + loads.t1g, Vector3::zeros());
        }
    }
}

#[test]
fn reference_reproduces_the_normalized_equations() {
    for case in vectors() {
        let expected = &case.normalized;
        let actual =
            Reference::PAPER.normalized(&case.params, &case.orbit, &case.state_vector, expected.omega_bar).unwrap();
        let what = |name: &str| format!("{}: {name}", case.name);
        assert_vector_close(&actual.p_over_l_pp, &expected.p_over_l_pp, 1e-12, &what("p''/L"));
        assert_vector_close(&actual.omega_over_wbar_p, &expected.omega_over_wbar_p, 1e-12, &what("ω'/ω̄"));
        assert_vector_close(&actual.theta_pp, &expected.theta_pp, 1e-12, &what("θ''"));
        assert_vector_close(&actual.psi_p, &expected.psi_p, 1e-12, &what("ψ'"));
    }
}

#[test]
fn the_dimensional_result_does_not_depend_on_omega_bar() {
    // §6.2: p̈ = L ω̄² P'', ω̇ = ω̄² W', θ̈ = ω̄² θ'', ψ̇ = ω̄ ψ' for every ω̄.
    for case in vectors() {
        let dimensional = Reference::PAPER.derivative(&case.params, &case.orbit, &case.state_vector).unwrap();
        for omega_bar in [0.37, 2.9] {
            let n = Reference::PAPER.normalized(&case.params, &case.orbit, &case.state_vector, omega_bar).unwrap();
            let w2 = omega_bar * omega_bar;
            let mut rebuilt = case.state_vector;
            for j in 0..3 {
                rebuilt[3 + j] = case.params.l * w2 * n.p_over_l_pp[j];
                rebuilt[6 + j] = w2 * n.omega_over_wbar_p[j];
                rebuilt[12 + j] = w2 * n.theta_pp[j];
                rebuilt[15 + j] = omega_bar * n.psi_p[j];
            }
            rebuilt[..3].copy_from_slice(&case.state_vector[3..6]);
            rebuilt[9..12].copy_from_slice(&case.state_vector[12..15]);
            let difference = scaled_difference(&rebuilt, &dimensional, &case.scales);
            assert!(difference <= 1e-13, "{} at ω̄ = {omega_bar}: {difference:e}", case.name);
        }
    }
}

#[test]
fn reference_fails_at_the_attitude_singularity() {
    let case = case("torque_free_diagS");
    let mut state = case.state_vector;
    state[16] = std::f64::consts::FRAC_PI_2;
    // cos(π/2) is 6e-17, not 0: the result is then not finite or huge, and either way the
    // equations must not return a silent infinity.
    match Reference::PAPER.derivative(&case.params, &case.orbit, &state) {
        Ok(derivative) => assert!(derivative.iter().all(|value| value.is_finite())),
        Err(error) => {
            assert!(error.to_string().contains("singular") || error.to_string().contains("finite"))
        }
    }
    state[16] = f64::NAN;
    assert!(Reference::PAPER.derivative(&case.params, &case.orbit, &state).is_err());
}

// First integrals.

/// Simple parameters with distinct moments and a full symmetric S.
fn simple_parameters(gm: f64) -> RobeKaneParameters {
    let mut s = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            s[i][j] = if i == j {
                10.0 + i as f64
            } else {
                0.3 * ((i + 2 * j) as f64).sin() + 0.3 * ((j + 2 * i) as f64).sin()
            };
        }
    }
    RobeKaneParameters { m: 2.0, a: 0.3, b: 0.5, c: 0.7, l: 1.5, gm, s }
}

#[test]
fn a_rigid_spin_about_a_principal_axis_has_the_associated_rigid_body_energy_and_momentum() {
    let parameters = simple_parameters(0.0);
    let RobeKaneParameters { m, a, b, c, l, .. } = parameters;
    // (2.47): I* = diag(2A + mL²/2, 2B, 2C + mL²/2).
    let associated = [2.0 * a + m * l * l / 2.0, 2.0 * b, 2.0 * c + m * l * l / 2.0];
    let psi = [0.4, -0.7, 2.1];
    let spin = 1.7;
    for axis in 0..3 {
        let mut omega = [0.0; 3];
        omega[axis] = spin;
        let state = State { omega, psi, ..State::default() };
        let y = state.to_vector();
        let orbit = Orbit { radius: 10.0, omega: 0.3, radius_rate: 0.0 };
        assert_within(kinetic_energy(&parameters, &y), 0.5 * associated[axis] * spin * spin, 1e-13, "T");
        assert_within(energy(&parameters, &orbit, &y), 0.5 * associated[axis] * spin * spin, 1e-13, "E");
        let momentum = angular_momentum(&parameters, &y);
        let mut on_a0 = Vector3::zeros();
        on_a0[axis] = associated[axis] * spin;
        // n_i·a0_j = C(ψ)_ij (the runtime's `rotation_123`, checked there against the matrix
        // written out).
        let expected = rotation_123(psi) * on_a0;
        assert!(
            (momentum - expected).norm() <= 1e-13 * expected.norm(),
            "H about axis {axis}: {momentum} vs {expected}"
        );
    }
}

#[test]
fn the_second_body_spinning_alone_adds_its_own_momentum() {
    // R0 at rest, x = 0, R1 spinning about b1 at rate r: θ̇2 = r, E = ½Br², H = C(ψ)(0, Br, 0).
    let parameters = simple_parameters(0.0);
    let rate = 0.9;
    let state = State { theta_dot: [0.0, rate, 0.0], ..State::default() };
    let y = state.to_vector();
    assert_within(kinetic_energy(&parameters, &y), 0.5 * parameters.b * rate * rate, 1e-15, "T");
    let momentum = angular_momentum(&parameters, &y);
    assert!((momentum - Vector3::new(0.0, parameters.b * rate, 0.0)).norm() < 1e-15);
    // A relative translation: ṗ = v along a0 with everything else at rest, T = m v²/4 and the
    // orbital moment (m/2)ρ×ρ̇ = (m/2)(L b0)×(v a0) = −(m/2)Lv c0.
    let v = 0.2;
    let state = State { p_dot: [v, 0.0, 0.0], ..State::default() };
    let y = state.to_vector();
    assert_within(kinetic_energy(&parameters, &y), parameters.m * v * v / 4.0, 1e-15, "T of a translation");
    let momentum = angular_momentum(&parameters, &y);
    assert!((momentum - Vector3::new(0.0, 0.0, -parameters.m * parameters.l * v / 2.0)).norm() < 1e-15);
}

#[test]
fn the_elastic_energy_is_half_x_s_x() {
    let parameters = simple_parameters(0.0);
    for i in 0..6 {
        let mut x = [0.0; 6];
        x[i] = 1.0;
        let state = State { p: [x[0], x[1], x[2]], theta: [x[3], x[4], x[5]], ..State::default() };
        assert_within(elastic_energy(&parameters, &state.to_vector()), 0.5 * parameters.s[i][i], 1e-15, "V_e");
    }
}

#[test]
fn the_gravity_potential_of_the_undeformed_station_is_maccullaghs() {
    // §5: at x = 0, V_G1 equals the MacCullagh potential (3GM/2R³) n1·I*·n1 of the associated
    // rigid body, up to a constant.
    let parameters = simple_parameters(50.0);
    let orbit = Orbit { radius: 8.0, omega: 0.3, radius_rate: 0.0 };
    let RobeKaneParameters { m, a, b, c, l, gm, .. } = parameters;
    let associated = [2.0 * a + m * l * l / 2.0, 2.0 * b, 2.0 * c + m * l * l / 2.0];
    let maccullagh = |psi: [f64; 3]| {
        let (c2, s2, c3, s3) = (psi[1].cos(), psi[1].sin(), psi[2].cos(), psi[2].sin());
        let u = [c2 * c3, -c2 * s3, s2];
        1.5 * gm / orbit.radius.powi(3) * (0..3).map(|j| associated[j] * u[j] * u[j]).sum::<f64>()
    };
    let potential = |psi: [f64; 3]| {
        let state = State { psi, ..State::default() };
        gravity_potential(&parameters, &orbit, &state.to_vector())
    };
    let reference_attitude = [0.1, 0.2, 0.3];
    let offset = potential(reference_attitude) - maccullagh(reference_attitude);
    for psi in [[0.0, 0.0, 0.0], [0.5, -0.3, 1.2], [-1.0, 0.9, -2.0]] {
        assert_within(
            potential(psi) - maccullagh(psi),
            offset,
            1e-13 * maccullagh(psi).abs().max(1.0),
            "V_G1 − MacCullagh",
        );
    }
}

#[test]
fn the_jacobi_integral_at_the_orbit_aligned_relative_equilibrium() {
    // ψ = 0, x = ẋ = 0, ω = Ω n3 = (0, 0, Ω), Ω² = GM/R³ = g: T2 = 0,
    // T0 = ½Ω²(2C + mL²/2), V_G1 = g m L²/4 + 3gA (n1 = a0 ⊥ ρ = L b0), so h = g(3A − C).
    let parameters = simple_parameters(50.0);
    let orbit = Orbit::circular(parameters.gm, 8.0);
    let g = parameters.gm / 8.0_f64.powi(3);
    let state = State { omega: [0.0, 0.0, orbit.omega], ..State::default() };
    let y = state.to_vector();
    let parts = kinetic_parts(&parameters, &orbit, &y);
    assert_within(parts.t2, 0.0, 1e-15, "T2");
    assert_within(parts.t1, 0.0, 1e-15, "T1");
    let expected = g * (3.0 * parameters.a - parameters.c);
    assert_within(jacobi_integral(&parameters, &orbit, &y), expected, 1e-14, "h");
}

#[test]
fn the_jacobi_integral_is_the_energy_less_omega_times_the_normal_momentum() {
    // For T quadratic in v = (ω, ṗ, θ̇): Ω ∂T/∂Ω = T1 + 2T0, and ∂T/∂ω·n3 = H·n3, so
    // h = T2 − T0 + V = E − Ω H·n3 with H on O. This ties the split to the momentum.
    for case in vectors() {
        let orbit = Orbit { radius: case.orbit.radius, omega: case.orbit.omega, radius_rate: 0.0 };
        let mut y = case.state_vector;
        for scale in [1.0, 300.0] {
            for index in [0, 1, 2, 3, 4, 5, 9, 10, 11, 12, 13, 14] {
                y[index] = case.state_vector[index] * scale;
            }
            let energy = energy(&case.params, &orbit, &y);
            let momentum = angular_momentum(&case.params, &y);
            let jacobi = jacobi_integral(&case.params, &orbit, &y);
            assert_within(jacobi, energy - orbit.omega * momentum[2], 1e-13 * energy.abs(), &case.name);
            let parts = kinetic_parts(&case.params, &orbit, &y);
            // T1 is linear in Ω and T0 quadratic: doubling Ω doubles T1 and quadruples T0.
            let doubled = kinetic_parts(&case.params, &Orbit { omega: 2.0 * orbit.omega, ..orbit }, &y);
            let mut shifted = y;
            // Keep the relative rates: ω = ω_rel + Ω n3, so add another Ω n3.
            let n3 = rotation_123(State::from_vector(&y).psi).row(2).transpose();
            for j in 0..3 {
                shifted[6 + j] += orbit.omega * n3[j];
            }
            let doubled_with_same_relative =
                kinetic_parts(&case.params, &Orbit { omega: 2.0 * orbit.omega, ..orbit }, &shifted);
            assert_within(doubled_with_same_relative.t2, parts.t2, 1e-13 * parts.t2.abs().max(1.0), "T2 at 2Ω");
            assert_within(doubled_with_same_relative.t1, 2.0 * parts.t1, 1e-12 * parts.t1.abs().max(1.0), "T1 at 2Ω");
            assert_within(doubled_with_same_relative.t0, 4.0 * parts.t0, 1e-13 * parts.t0.abs().max(1.0), "T0 at 2Ω");
            assert_within(doubled.t0, 4.0 * parts.t0, 1e-13 * parts.t0.abs().max(1.0), "T0 at 2Ω, same ω");
        }
    }
}

/// The rate of `invariant` along the flow `rate` of the oracle at `y`, by central differences.
fn rate_along(y: &[f64; 18], flow: &[f64; 18], invariant: impl Fn(&[f64; 18]) -> f64) -> f64 {
    let h = 1e-5;
    let shifted = |sign: f64| std::array::from_fn::<f64, 18, _>(|i| y[i] + sign * h * flow[i]);
    (invariant(&shifted(1.0)) - invariant(&shifted(-1.0))) / (2.0 * h)
}

#[test]
fn the_papers_torque_free_equations_change_energy_and_momentum_at_second_order() {
    // §6.4: torque-free, the paper's equations are the exact ones to first order in x, so the
    // exact E and H change along them at rates O(|x|²): zero at x = ẋ = 0, and 100× per decade
    // of |x|. With Ω ≠ 0, H on O turns: dH/dt = −Ω n3 × H for the exact equations.
    let case = case("torque_free_diagS");
    let (parameters, orbit) = (&case.params, &case.orbit);
    let rates = |scale: f64| {
        let mut y = case.state_vector;
        for index in [0, 1, 2, 3, 4, 5, 9, 10, 11, 12, 13, 14] {
            y[index] *= scale;
        }
        let flow = Reference::PAPER.derivative(parameters, orbit, &y).unwrap();
        let energy_rate = rate_along(&y, &flow, |y| energy(parameters, orbit, y));
        let momentum = angular_momentum(parameters, &y);
        let turning = orbit.omega * Vector3::new(0.0, 0.0, 1.0).cross(&momentum);
        let momentum_rate: Vector3<f64> =
            Vector3::from_fn(|i, _| rate_along(&y, &flow, |y| angular_momentum(parameters, y)[i])) + turning;
        (energy_rate, momentum_rate.norm(), energy(parameters, orbit, &y), momentum.norm())
    };
    let (rigid_energy_rate, rigid_momentum_rate, energy_size, momentum_size) = rates(0.0);
    let omega_size = Vector3::from_fn(|i, _| case.state_vector[6 + i]).norm();
    assert!(rigid_energy_rate.abs() < 1e-9 * energy_size * omega_size, "dE/dt at x = 0: {rigid_energy_rate:e}");
    assert!(rigid_momentum_rate < 1e-9 * momentum_size * omega_size, "dH/dt at x = 0: {rigid_momentum_rate:e}");
    let (energy_large, momentum_large, _, _) = rates(10.0);
    let (energy_small, momentum_small, _, _) = rates(1.0);
    let energy_ratio = energy_large.abs() / energy_small.abs();
    let momentum_ratio = momentum_large / momentum_small;
    assert!((50.0..200.0).contains(&energy_ratio), "dE/dt ratio per decade of |x|: {energy_ratio}");
    assert!((50.0..200.0).contains(&momentum_ratio), "dH/dt ratio per decade of |x|: {momentum_ratio}");
}

// The report binary's logic.

#[test]
fn the_report_prints_one_derivative_per_case() {
    for gravity in Gravity::ALL {
        let text = run(["--gravity", gravity.name(), "--cases", VECTORS].map(String::from)).unwrap();
        assert!(!text.contains('\n'), "one line");
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        let object = value.as_object().unwrap();
        assert_eq!(object.keys().collect::<Vec<_>>(), ["cases"]);
        let cases = object["cases"].as_array().unwrap();
        assert_eq!(cases.len(), vectors().len());
        for (printed, case) in cases.iter().zip(vectors()) {
            let printed = printed.as_object().unwrap();
            let mut keys: Vec<&String> = printed.keys().collect();
            keys.sort();
            assert_eq!(keys, ["derivative", "name"]);
            assert_eq!(printed["name"], case.name.as_str());
            let numbers: Vec<f64> =
                printed["derivative"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let (orbit, state) = (&case.orbit, &case.state_vector);
            let expected = match gravity {
                Gravity::Paper => {
                    case.params.model::<RobeKanePaperGravity>().and_then(|model| derivative(&model, orbit, state))
                }
                Gravity::Potential => {
                    case.params.model::<RobeKanePotentialGravity>().and_then(|model| derivative(&model, orbit, state))
                }
            }
            .unwrap();
            // serde_json's default float parser may be one ulp off the shortest printed form.
            for (printed, expected) in numbers.iter().zip(&expected) {
                assert!(
                    (printed - expected).abs() <= 4.0 * f64::EPSILON * expected.abs(),
                    "{}: the printed numbers round-trip: {printed} vs {expected}",
                    case.name
                );
            }
        }
    }
    // The field order is name, then derivative.
    let text = run(["--gravity", "paper", "--cases", VECTORS].map(String::from)).unwrap();
    assert!(text.starts_with(r#"{"cases":[{"name":"torque_free_diagS","derivative":["#), "{text}");
}

#[test]
fn the_report_reads_a_minimal_cases_file() {
    let case = case("circular_orbit_fullS");
    let text = serde_json::json!({
        "cases": [{
            "name": "minimal",
            "params": {"m": case.params.m, "A": case.params.a, "B": case.params.b, "C": case.params.c,
                       "L": case.params.l, "GM": case.params.gm, "S": case.params.s, "extra": 1},
            "orbit": {"R": case.orbit.radius, "Omega": case.orbit.omega},
            "state_vector": case.state_vector,
        }]
    })
    .to_string();
    let cases: Vec<Case> = parse_cases(&text).unwrap();
    assert_eq!(cases[0].orbit.radius_rate, 0.0);
    let result = derivatives(|parameters| Ok(Reference::PAPER.model(*parameters)), &cases).unwrap();
    let difference = scaled_difference(&result.cases[0].derivative, &case.expected["linear_2_87_2_98"], &case.scales);
    assert!(difference <= 1e-10);
}

#[test]
fn the_report_rejects_bad_input() {
    let cases = ["--cases".to_owned(), VECTORS.to_owned()];
    let missing_gravity = run(cases.clone());
    assert!(missing_gravity.unwrap_err().to_string().contains("--gravity"));
    let bad_gravity = run(["--gravity", "exact", "--cases", VECTORS].map(String::from));
    assert!(bad_gravity.is_err());
    assert!(run(["--gravity", "paper"].map(String::from)).is_err());
    assert!(run(["--gravity", "paper", "--cases", "/nonexistent/cases.json"].map(String::from)).is_err());
    assert!(parse_cases(r#"{"cases": [{"name": "short", "state_vector": [1, 2]}]}"#).is_err());
    assert!(run(["--gravity", "paper", "--cases", VECTORS, "--out", "x"].map(String::from)).is_err());
}

// The station example.

#[test]
fn the_connector_stiffness_is_a_cantilevers() {
    let beam = Beam { ea: 3.0e8, ei: 5.0e8, gj: 1.0e8 };
    let length = 80.0;
    let s = connector_stiffness(&beam, length);
    let matrix = Matrix6::from_fn(|i, j| s[i][j]);
    assert_eq!(matrix, matrix.transpose());
    let cholesky = matrix.cholesky().expect("S is positive definite");
    // Closed forms of a cantilever under an end force F (free end rotation):
    // deflection FL³/(3EI), end slope FL²/(2EI); under an end couple M: deflection ML²/(2EI),
    // slope ML/EI; axial FL/EA; torsion ML/GJ. The load is the force on R1, −(−S x) = S x.
    let (force, couple, ei) = (1.0e3, 2.0e4, beam.ei);
    let load = |index: usize, value: f64| Vector6::from_fn(|i, _| if i == index { value } else { 0.0 });
    // (what, the load, the component of x and its sign, the closed form, the tolerance); the
    // slope dp1/dy is −θ3 and dp3/dy is θ1.
    #[rustfmt::skip]
    let rows = [
        ("p1 under F1", load(0, force), 0, 1.0, force * length.powi(3) / (3.0 * ei), 1e-12),
        ("slope under F1", load(0, force), 5, -1.0, force * length.powi(2) / (2.0 * ei), 1e-12),
        ("p3 under F3", load(2, force), 2, 1.0, force * length.powi(3) / (3.0 * ei), 1e-12),
        ("slope under F3", load(2, force), 3, 1.0, force * length.powi(2) / (2.0 * ei), 1e-12),
        ("θ1 under T1", load(3, couple), 3, 1.0, couple * length / ei, 1e-12),
        ("p3 under T1", load(3, couple), 2, 1.0, couple * length.powi(2) / (2.0 * ei), 1e-12),
        ("p2 under F2", load(1, force), 1, 1.0, force * length / beam.ea, 1e-15),
        ("θ2 under T2", load(4, couple), 4, 1.0, couple * length / beam.gj, 1e-15),
    ];
    for (what, load, component, sign, expected, tolerance) in rows {
        assert_within(sign * cholesky.solve(&load)[component], expected, tolerance, what);
    }
}

#[test]
fn the_station_spins_about_its_major_axis_in_a_400_km_orbit() {
    let station = Station::example();
    let RobeKaneParameters { m, a, b, c, l, .. } = station.parameters;
    let associated = [2.0 * a + m * l * l / 2.0, 2.0 * b, 2.0 * c + m * l * l / 2.0];
    assert!(associated[2] > associated[0] && associated[0] > associated[1]);
    // The spin is about c0, which is along the orbit normal at ψ = 0.
    assert_eq!(&station.initial_state[15..18], &[0.0; 3]);
    assert!(station.initial_state[8].abs() > 50.0 * station.initial_state[6].abs());
    // 400 km: a period of 92.6 minutes.
    assert_within(station.orbital_period() / 60.0, 92.56, 0.01, "orbital period, minutes");
}

#[test]
fn the_station_integrates_a_short_span() {
    let station = Station::example();
    let run = StationRun { orbits: 0.01, output_step: 2.0, tolerances: Tolerances { relative: 1e-8, absolute: 1e-10 } };
    let model = Reference::PAPER.model(station.parameters);
    let history = simulate_station(&model, &station, &run, Progress::Hidden).unwrap();
    let span = 0.01 * station.orbital_period();
    assert_within(*history.times.last().unwrap(), span, 1e-9 * span, "end time");
    assert_eq!(history.times.len(), (span / 2.0).ceil() as usize + 1);
    assert!(history.states.iter().flatten().chain(&history.jacobi).all(|value| value.is_finite()));
    // Small deformation stays small: the initial |p| is 2.3 cm, the centrifugal stretch about
    // (m/2)ω²L/(EA/L) = 5 mm.
    for state in &history.states {
        let named = State::from_vector(state);
        assert!(named.p.iter().all(|p| p.abs() < 0.1), "{named:?}");
        assert!(named.theta.iter().all(|theta| theta.abs() < 1e-2), "{named:?}");
        assert!(named.psi[0].abs() < 0.05 && named.psi[1].abs() < 0.05, "{named:?}");
    }
    let csv = station_csv(&station, &history);
    assert_eq!(csv.lines().count(), history.times.len() + 1);
    assert!(csv.lines().all(|line| line.split(',').count() == super::station::CSV_COLUMNS.len()));
}

#[test]
fn the_station_report_writes_its_files() {
    let out = std::env::temp_dir().join(format!("robe-kane-station-test-{}", std::process::id()));
    let run =
        StationRun { orbits: 0.002, output_step: 1.0, tolerances: Tolerances { relative: 1e-8, absolute: 1e-10 } };
    let summary =
        run_station(|parameters| Ok(Reference::PAPER.model(*parameters)), &run, &out, Progress::Hidden).unwrap();
    assert!(summary.contains("max |p|"), "{summary}");
    for name in
        [super::station::files::CSV, super::station::files::ATTITUDE_PLOT, super::station::files::DEFORMATION_PLOT]
    {
        let text = std::fs::read_to_string(out.join(name)).unwrap();
        assert!(!text.is_empty(), "{name}");
        if name.ends_with(".svg") {
            assert!(text.contains("<svg"), "{name}");
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}
