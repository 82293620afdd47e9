//! Robe and Kane's elastic satellite (`models/src/robe_kane.rs`), derived
//! from T and V (and the paper's gravity force system as a power), against
//! `shared/reference/robe-kane-model.md` and its test vectors (copied to
//! `tests/data/robe-kane-vectors.json`): the gravity measure numbers (2.63)–(2.65), the
//! associated rigid body (2.50)–(2.51), and the state derivative in the paper's layout.

use lagrange_codegen::symbolically_equal;
use lagrange_models::{RobeKaneExact, RobeKanePaperGravity, RobeKanePotentialGravity};
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::Mechanical;
use lagrange_syntax::space::{self, Axis, Vector, XYZ};
use lagrange_syntax::{Expr, ModelBuilder};

fn vectors() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robe-kane-vectors.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value.as_array().unwrap().iter().map(|entry| entry.as_f64().unwrap()).collect()
}

/// The generated models' parameters from a case's `params`, in declaration order: m, a, b, c,
/// l, gm, then S's upper triangle row by row.
fn parameters(case: &serde_json::Value) -> Vec<f64> {
    let params = &case["params"];
    let mut values: Vec<f64> =
        ["m", "A", "B", "C", "L", "GM"].iter().map(|key| params[key].as_f64().unwrap()).collect();
    let stiffness: Vec<Vec<f64>> = params["S"].as_array().unwrap().iter().map(numbers).collect();
    for i in 0..6 {
        for j in i..6 {
            values.push(stiffness[i][j]);
        }
    }
    values
}

macro_rules! from_parameters {
    ($ty:ident, $values:expr) => {{
        let v = $values;
        $ty {
            m: v[0],
            a: v[1],
            b: v[2],
            c: v[3],
            l: v[4],
            gm: v[5],
            s11: v[6],
            s12: v[7],
            s13: v[8],
            s14: v[9],
            s15: v[10],
            s16: v[11],
            s22: v[12],
            s23: v[13],
            s24: v[14],
            s25: v[15],
            s26: v[16],
            s33: v[17],
            s34: v[18],
            s35: v[19],
            s36: v[20],
            s44: v[21],
            s45: v[22],
            s46: v[23],
            s55: v[24],
            s56: v[25],
            s66: v[26],
        }
    }};
}

fn orbit(case: &serde_json::Value) -> SVector<f64, 3> {
    let orbit = &case["orbit"];
    SVector::from([orbit["Omega"].as_f64().unwrap(), orbit["R"].as_f64().unwrap(), orbit["Rdot"].as_f64().unwrap()])
}

/// Checks `derivative` against the case's `expected[key]`, entry by entry, relative to the
/// case's `scales` (L ω² for p̈, ω² for ω̇ and θ̈, |ω| for ψ̇, 1 for the rates).
fn assert_matches(case: &serde_json::Value, key: &str, derivative: &SVector<f64, 18>, tolerance: f64) {
    let expected = numbers(&case["expected"][key]);
    let scales = numbers(&case["scales"]);
    for i in 0..18 {
        let error = (derivative[i] - expected[i]).abs() / scales[i];
        assert!(
            error <= tolerance,
            "{} {key}: entry {i} is {}, expected {} (scaled error {error:e})",
            case["name"],
            derivative[i],
            expected[i]
        );
    }
}

fn state(case: &serde_json::Value) -> SVector<f64, 18> {
    SVector::from_column_slice(&numbers(&case["state_vector"]))
}

#[test]
fn the_state_layout_is_the_papers() {
    let layout = numbers_or_names(&vectors()["state_layout"]);
    let ours: Vec<String> =
        RobeKanePaperGravity::SPEED_STATE.iter().map(|name| name.replace(".dot()", "_dot")).collect();
    assert_eq!(ours, layout);
}

fn numbers_or_names(value: &serde_json::Value) -> Vec<String> {
    value.as_array().unwrap().iter().map(|entry| entry.as_str().unwrap().to_string()).collect()
}

#[test]
fn paper_gravity_model_equals_the_paper_plus_the_kinematic_term() {
    for case in vectors()["cases"].as_array().unwrap() {
        let model = from_parameters!(RobeKanePaperGravity, parameters(case));
        let derivative = model.speed_state_rhs(0.0, &state(case), &orbit(case)).unwrap();
        // The energy route with the paper's force system equals the paper's (2.87)–(2.98) plus
        // the first-order θ̈ term −E1(θ)θ̈ the paper's (2.8) drops (reference §6.4); with GM = 0
        // that term vanishes and the paper's equations are matched as printed (corrected).
        assert_matches(case, "energy_paper_gravity_linearized", &derivative, 1e-10);
        assert_matches(case, "linear_2_87_2_98_plus_kinematic_term", &derivative, 1e-10);
        if case["params"]["GM"].as_f64().unwrap() == 0.0 {
            assert_matches(case, "linear_2_87_2_98", &derivative, 1e-10);
        }
    }
}

#[test]
fn potential_gravity_model_equals_the_consistent_potential_linearised() {
    for case in vectors()["cases"].as_array().unwrap() {
        let model = from_parameters!(RobeKanePotentialGravity, parameters(case));
        let derivative = model.speed_state_rhs(0.0, &state(case), &orbit(case)).unwrap();
        assert_matches(case, "energy_potential_VG1_linearized", &derivative, 1e-10);
    }
}

#[test]
fn exact_model_equals_the_consistent_potential_exact_in_the_deformation() {
    for case in vectors()["cases"].as_array().unwrap() {
        let model = from_parameters!(RobeKaneExact, parameters(case));
        let derivative = model.speed_state_rhs(0.0, &state(case), &orbit(case)).unwrap();
        assert_matches(case, "energy_potential_VG1_exact_in_x", &derivative, 1e-10);
    }
}

/// The symbols of the paper's gravity expressions, declared on a throwaway builder.
struct Symbols {
    psi: [Expr; 3],
    theta: [Expr; 3],
    m: Expr,
    inertia: [Expr; 3],
    l: Expr,
    gm: Expr,
    radius: Expr,
}

fn symbols() -> Symbols {
    let mut builder = ModelBuilder::new("Gravity", "");
    let psi = ["psi1", "psi2", "psi3"].map(|name| builder.coordinate(name, "").value());
    let theta = ["th1", "th2", "th3"].map(|name| builder.coordinate(name, "").value());
    let m = builder.parameter("m", "");
    let inertia = ["a", "b", "c"].map(|name| builder.parameter(name, ""));
    let l = builder.parameter("l", "");
    let gm = builder.parameter("gm", "");
    let radius = builder.parameter("radius", "");
    Symbols { psi, theta, m, inertia, l, gm, radius }
}

fn equal_vectors(left: &Vector, right: &Vector) -> bool {
    (0..3).all(|i| symbolically_equal(&left[i], &right[i]).unwrap())
}

#[test]
fn gravity_measure_numbers_equal_the_papers_2_63_to_2_65() {
    let s = symbols();
    let (c, sn) = (s.psi.clone().map(Expr::cos), s.psi.clone().map(Expr::sin));
    let inertia = space::diagonal(s.inertia.clone());
    let orientation = space::body_fixed(XYZ, &s.psi);
    let vertical = orientation[0].clone();
    // u = n1 on a0 = (c2c3, −c2s3, s2) and β = u·b0 (reference §5).
    let paper_u = [c[1].clone() * c[2].clone(), -(c[1].clone() * sn[2].clone()), sn[1].clone()];
    assert!(equal_vectors(&vertical, &paper_u));
    let beta = paper_u[1].clone();
    let g = s.gm.clone() / s.radius.clone().powi(3);
    let lambda = s.l.clone() / s.radius.clone();
    let e2 = space::unit(Axis::Y);
    let half = space::half();
    let offset = space::scale(&(half.clone() * s.l.clone()), &e2);

    // F1^G = (g m L/2)(3βu − e2) on a0 (2.63).
    let (_, tidal1) = space::central_gravity_force(&s.gm, &s.radius, &vertical, &offset, &s.m);
    let paper_force = space::scale(
        &(g.clone() * s.m.clone() * s.l.clone() * half.clone()),
        &space::sub(&space::scale(&(Expr::from(3) * beta.clone()), &paper_u), &e2),
    );
    assert!(equal_vectors(&tidal1, &paper_force));

    // T0^G = 3g[(1 + (5/2)λβ) u×Iu − (λ/2)(u×I e2 + e2×Iu)] on a0 (2.64).
    let torque0 =
        space::central_gravity_torque(&s.gm, &s.radius, &vertical, &space::scale(&Expr::from(-1), &offset), &inertia);
    let iu = space::apply(&inertia, &paper_u);
    let paper_torque0 = space::scale(
        &(Expr::from(3) * g.clone()),
        &space::sub(
            &space::scale(
                &(Expr::one() + Expr::from(5) / Expr::from(2) * lambda.clone() * beta.clone()),
                &space::cross(&paper_u, &iu),
            ),
            &space::scale(
                &(half.clone() * lambda.clone()),
                &space::add(&space::cross(&paper_u, &space::apply(&inertia, &e2)), &space::cross(&e2, &iu)),
            ),
        ),
    );
    assert!(equal_vectors(&torque0, &paper_torque0));

    // T1^G = 3g[(1 − (5/2)λβ) u1×Iu1 + (λ/2)(u1×I b + b×I u1)] on a1 with u1 = C(θ)ᵀu and
    // b = C(θ)ᵀe2 (2.65): the paper's β stays u·b0 = u1·b.
    let relative = space::body_fixed(XYZ, &s.theta);
    let u1 = space::apply_transpose(&relative, &paper_u);
    let b = space::apply_transpose(&relative, &e2);
    let torque1 =
        space::central_gravity_torque(&s.gm, &s.radius, &u1, &space::apply_transpose(&relative, &offset), &inertia);
    let iu1 = space::apply(&inertia, &u1);
    let paper_torque1 = space::scale(
        &(Expr::from(3) * g),
        &space::add(
            &space::scale(
                &(Expr::one() - Expr::from(5) / Expr::from(2) * lambda.clone() * beta),
                &space::cross(&u1, &iu1),
            ),
            &space::scale(
                &(half * lambda),
                &space::add(&space::cross(&u1, &space::apply(&inertia, &b)), &space::cross(&b, &iu1)),
            ),
        ),
    );
    assert!(equal_vectors(&torque1, &paper_torque1));
    // The paper linearises (2.65) in θ; u1 and b are exact here, which agrees to first order.
    insta::assert_snapshot!("robe_kane_gravity_measure_numbers", measure_numbers_text(&tidal1, &torque0, &torque1));
}

/// The measure numbers as text, in a model with the same names as [`symbols`].
fn measure_numbers_text(force: &Vector, torque0: &Vector, torque1: &Vector) -> String {
    let mut builder = ModelBuilder::new("Gravity", "");
    for name in ["psi1", "psi2", "psi3", "th1", "th2", "th3"] {
        builder.coordinate(name, "");
    }
    for name in ["m", "a", "b", "c", "l", "gm", "radius"] {
        builder.parameter(name, "");
    }
    let model = {
        builder.kinetic(Expr::zero());
        builder.build().unwrap()
    };
    let mut text = String::from(
        "Gravity measure numbers, first order in L/R (robe-kane-model.md §5; the paper's (2.63)-(2.65)).\n",
    );
    // T1^G as the paper prints it: linearised in θ (coordinates 3, 4, 5 here).
    let torque1_linear: Vec<Expr> =
        torque1.iter().map(|entry| lagrange_codegen::first_order_in(&model, entry, &[3, 4, 5]).unwrap()).collect();
    for (name, vector) in [
        ("F1^G (a0)", force.as_slice()),
        ("T0^G (a0)", torque0.as_slice()),
        ("T1^G (a1), first order in theta", torque1_linear.as_slice()),
    ] {
        for (axis, entry) in vector.iter().enumerate() {
            text.push_str(&format!(
                "{name}[{}] = {}\n",
                axis + 1,
                lagrange_codegen::canonical_text(&model, entry).unwrap()
            ));
        }
    }
    text
}

#[test]
fn associated_rigid_body_force_and_moment() {
    // At zero deformation the two bodies' gravity forces sum to −2GMm n1/R² (2.50) and their
    // moments about P* to 3g n1 × I* n1, I* = diag(2A + mL²/2, 2B, 2C + mL²/2) (2.51).
    let s = symbols();
    let inertia = space::diagonal(s.inertia.clone());
    let vertical = space::body_fixed(XYZ, &s.psi)[0].clone();
    let offset1 = space::scale(&(space::half() * s.l.clone()), &space::unit(Axis::Y));
    let offset0 = space::scale(&Expr::from(-1), &offset1);
    let (mean0, tidal0) = space::central_gravity_force(&s.gm, &s.radius, &vertical, &offset0, &s.m);
    let (mean1, tidal1) = space::central_gravity_force(&s.gm, &s.radius, &vertical, &offset1, &s.m);
    let total = space::add(&space::add(&mean0, &tidal0), &space::add(&mean1, &tidal1));
    let expected = space::scale(&-(Expr::from(2) * s.gm.clone() * s.m.clone() / s.radius.clone().powi(2)), &vertical);
    assert!(equal_vectors(&total, &expected));
    let torque0 = space::central_gravity_torque(&s.gm, &s.radius, &vertical, &offset0, &inertia);
    let torque1 = space::central_gravity_torque(&s.gm, &s.radius, &vertical, &offset1, &inertia);
    let moment = space::add(
        &space::add(&torque0, &torque1),
        &space::add(
            &space::cross(&offset0, &space::add(&mean0, &tidal0)),
            &space::cross(&offset1, &space::add(&mean1, &tidal1)),
        ),
    );
    let quarter_ml2 = s.m.clone() * s.l.clone().powi(2) / Expr::from(2);
    let associated = space::diagonal([
        Expr::from(2) * s.inertia[0].clone() + quarter_ml2.clone(),
        Expr::from(2) * s.inertia[1].clone(),
        Expr::from(2) * s.inertia[2].clone() + quarter_ml2,
    ]);
    let g = s.gm.clone() / s.radius.clone().powi(3);
    let expected_moment =
        space::scale(&(Expr::from(3) * g), &space::cross(&vertical, &space::apply(&associated, &vertical)));
    assert!(equal_vectors(&moment, &expected_moment));
}

/// The exact model's q and q̇ (coordinate order p, θ, ψ) at state `y`, ψ̇ from the speeds.
fn coordinates_and_rates(
    model: &RobeKaneExact,
    y: &SVector<f64, 18>,
    u: &SVector<f64, 3>,
) -> (SVector<f64, 9>, SVector<f64, 9>) {
    let y_dot = model.speed_state_rhs(0.0, y, u).unwrap();
    let q = SVector::from([y[0], y[1], y[2], y[9], y[10], y[11], y[15], y[16], y[17]]);
    let q_dot = SVector::from([y[3], y[4], y[5], y[12], y[13], y[14], y_dot[15], y_dot[16], y_dot[17]]);
    (q, q_dot)
}

/// The inertial angular momentum about P* on the orbital frame's axes (inertial when Ω = 0):
/// `C(ψ)[Iω + C(θ) I ω₁ + (m/2) ρ × ρ̇]`, the bodies' spins plus the two mass centres at ±ρ/2
/// moving at ±ρ̇/2, written out by hand (not generated).
fn angular_momentum(model: &RobeKaneExact, y: &SVector<f64, 18>) -> SVector<f64, 3> {
    use lagrange_runtime::nalgebra::{Matrix3, Vector3};
    let rotation = |axis: usize, angle: f64| -> Matrix3<f64> {
        let (c, s) = (angle.cos(), angle.sin());
        match axis {
            0 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            1 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        }
    };
    let sequence = |angles: [f64; 3]| rotation(0, angles[0]) * rotation(1, angles[1]) * rotation(2, angles[2]);
    let inertia = Matrix3::from_diagonal(&Vector3::new(model.a, model.b, model.c));
    let omega = Vector3::new(y[6], y[7], y[8]);
    let theta = [y[9], y[10], y[11]];
    let theta_dot = Vector3::new(y[12], y[13], y[14]);
    let relative = sequence(theta);
    // Relative angular velocity of 1-2-3 angles on the body axes (reference §2).
    let (c2, s2, c3, s3) = (theta[1].cos(), theta[1].sin(), theta[2].cos(), theta[2].sin());
    let relative_rate = Vector3::new(
        c2 * c3 * theta_dot[0] + s3 * theta_dot[1],
        -c2 * s3 * theta_dot[0] + c3 * theta_dot[1],
        s2 * theta_dot[0] + theta_dot[2],
    );
    let omega1 = relative.transpose() * omega + relative_rate;
    let rho = Vector3::new(y[0], model.l + y[1], y[2]);
    let rho_rate = Vector3::new(y[3], y[4], y[5]) + omega.cross(&rho);
    let body = inertia * omega + relative * (inertia * omega1) + 0.5 * model.m * rho.cross(&rho_rate);
    sequence([y[15], y[16], y[17]]) * body
}

/// Integrates the exact model with the runtime's integrator (`integrate::trajectory`) and
/// returns the states at the output times.
fn trajectory(model: &RobeKaneExact, u: SVector<f64, 3>, y0: SVector<f64, 18>, duration: f64) -> Vec<SVector<f64, 18>> {
    let tolerances = lagrange_runtime::integrate::Tolerances { relative: 1e-12, absolute: 1e-14 };
    let times = lagrange_runtime::integrate::output_grid(0.0, duration, duration / 20.0).unwrap();
    let run = lagrange_runtime::integrate::trajectory(
        |t, y| model.speed_state_rhs(t, y, &u),
        y0,
        &times,
        &tolerances,
        &lagrange_runtime::integrate::StepLimits::for_grid(times.len()),
        |_| {},
    )
    .unwrap();
    run.states
}

#[test]
fn torque_free_exact_model_conserves_energy_and_angular_momentum() {
    let cases = vectors();
    let case = &cases["cases"][0];
    let model = from_parameters!(RobeKaneExact, parameters(case));
    assert_eq!(model.gm, 0.0);
    // The orbital frame at rest (Ω = 0) is inertial when GM = 0.
    let u = SVector::from([0.0, 1.0, 0.0]);
    let mut y0 = state(case);
    // A visible deformation, far outside the linear range of the other two models.
    for entry in [0, 1, 2, 9, 10, 11] {
        y0[entry] *= 30.0;
    }
    let energy = |y: &SVector<f64, 18>| {
        let (q, q_dot) = coordinates_and_rates(&model, y, &u);
        model.kinetic_energy(0.0, &q, &q_dot, &u) + model.potential_energy(0.0, &q, &u)
    };
    let (initial_energy, initial_momentum) = (energy(&y0), angular_momentum(&model, &y0));
    // About five spin periods (|ω| ≈ 2.4 rad/s) and many structural periods.
    let states = trajectory(&model, u, y0, 12.0);
    for y in &states {
        assert!(
            ((energy(y) - initial_energy) / initial_energy).abs() <= 1e-10,
            "energy drift {}",
            (energy(y) - initial_energy) / initial_energy
        );
        let drift = (angular_momentum(&model, y) - initial_momentum).norm() / initial_momentum.norm();
        assert!(drift <= 1e-10, "angular momentum drift {drift:e}");
    }
    // The deformation really moved (the check is not on a rigid spin).
    assert!(
        (states.last().unwrap().fixed_rows::<3>(0) - y0.fixed_rows::<3>(0)).norm()
            > 1e-3 * y0.fixed_rows::<3>(0).norm()
    );
}

#[test]
fn exact_model_on_a_circular_orbit_conserves_the_jacobi_integral() {
    let cases = vectors();
    let case = &cases["cases"][1];
    let model = from_parameters!(RobeKaneExact, parameters(case));
    let orbit = orbit(case);
    // The case's orbit is circular: Ω² R³ = GM.
    assert!((orbit[0].powi(2) * orbit[1].powi(3) / model.gm - 1.0).abs() < 1e-12);
    let jacobi = |y: &SVector<f64, 18>| {
        let (q, q_dot) = coordinates_and_rates(&model, y, &orbit);
        // T = T2 + T1 + T0 by degree in the rates: T(q̇) + T(−q̇) = 2(T2 + T0).
        let t0 = model.kinetic_energy(0.0, &q, &SVector::zeros(), &orbit);
        let t2 =
            0.5 * (model.kinetic_energy(0.0, &q, &q_dot, &orbit) + model.kinetic_energy(0.0, &q, &-q_dot, &orbit)) - t0;
        t2 - t0 + model.potential_energy(0.0, &q, &orbit)
    };
    let y0 = state(case);
    let initial = jacobi(&y0);
    let (q0, q_dot0) = coordinates_and_rates(&model, &y0, &orbit);
    let scale: f64 = initial.abs().max(model.kinetic_energy(0.0, &q0, &q_dot0, &orbit));
    for y in trajectory(&model, orbit, y0, 3.0 * std::f64::consts::TAU / orbit[0]) {
        assert!(((jacobi(&y) - initial) / scale).abs() <= 1e-10, "Jacobi drift {}", (jacobi(&y) - initial) / scale);
    }
}

/// The generated generalized forces of the paper's gravity do the power of the case's
/// force system relative to the orbital frame's own turning: with P = F1^G · ρ̇ + T0^G · ω +
/// T1^G · ω₁ (F1^G, T0^G, T1^G the reference's `intermediates`, independent numbers; ρ̇, ω, ω₁
/// from the state by hand), `Q · q̇ = P − P|q̇=0`, the part at q̇ = 0 being that of the frame
/// rate Ω n3 alone. The reference's T1^G is linearised in θ, ours exact: O(|θ|²) relative.
#[test]
fn paper_gravity_generalized_forces_do_the_force_systems_power() {
    use lagrange_runtime::nalgebra::{Matrix3, Vector3};
    let cases = vectors();
    let case = &cases["cases"][1];
    let model = from_parameters!(RobeKanePaperGravity, parameters(case));
    let (y, u) = (state(case), orbit(case));
    let y_dot = model.speed_state_rhs(0.0, &y, &u).unwrap();
    let q = SVector::from([y[0], y[1], y[2], y[9], y[10], y[11], y[15], y[16], y[17]]);
    let q_dot = SVector::from([y[3], y[4], y[5], y[12], y[13], y[14], y_dot[15], y_dot[16], y_dot[17]]);
    let power = model.generalized_forces(0.0, &q, &q_dot, &u).dot(&q_dot);
    let vector = |key: &str| Vector3::from_column_slice(&numbers(&case["intermediates"][key]));
    let omega = Vector3::new(y[6], y[7], y[8]);
    let rho = Vector3::new(y[0], model.l + y[1], y[2]);
    let rho_rate = Vector3::new(y[3], y[4], y[5]) + omega.cross(&rho);
    let (t1, t2, t3) = (y[9], y[10], y[11]);
    let rotation = |axis: usize, angle: f64| -> Matrix3<f64> {
        let (c, s) = (angle.cos(), angle.sin());
        match axis {
            0 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            1 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        }
    };
    let relative = rotation(0, t1) * rotation(1, t2) * rotation(2, t3);
    let theta_dot = Vector3::new(y[12], y[13], y[14]);
    let relative_rate = Vector3::new(
        t2.cos() * t3.cos() * theta_dot[0] + t3.sin() * theta_dot[1],
        -t2.cos() * t3.sin() * theta_dot[0] + t3.cos() * theta_dot[1],
        t2.sin() * theta_dot[0] + theta_dot[2],
    );
    let omega1 = relative.transpose() * omega + relative_rate;
    let force_system_power = |omega: Vector3<f64>, rho_rate: Vector3<f64>, omega1: Vector3<f64>| {
        vector("F1G").dot(&rho_rate) + vector("T0G").dot(&omega) + vector("T1G").dot(&omega1)
    };
    let orbital = rotation(0, y[15]) * rotation(1, y[16]) * rotation(2, y[17]);
    let frame_rate = u[0] * orbital.row(2).transpose();
    let expected = force_system_power(omega, rho_rate, omega1)
        - force_system_power(frame_rate, frame_rate.cross(&rho), relative.transpose() * frame_rate);
    assert!(expected.abs() > 1e-3, "a non-trivial check: {expected}");
    assert!((power - expected).abs() <= 1e-5 * expected.abs(), "Q·q̇ = {power}, force system's power = {expected}");
}
