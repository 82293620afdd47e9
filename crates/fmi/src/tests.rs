//! The FMU's C API called as an importer calls it, in process, on the workspace's models, against
//! closed forms. (FMPy drives the built FMUs in `cargo-lagrange`'s tests.)
#![allow(unsafe_code)]

use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

use lagrange_models::{CartesianPendulum, SpringMassDamper};

use crate::description::{model_description, Documentation, Export};
use crate::instance::{Instance, Interface, Mode};
use crate::start::Assignments;
use crate::variables::{reference_of, variables, Role};

const SPRING: Export = Export {
    assignments: Assignments {
        parameters: &[("m", 2.0), ("k", 8.0), ("c", 0.0)],
        initial: &[("x", 1.0)],
        inputs: &[],
        tolerance: 1e-12,
        stop_time: Some(3.0),
    },
    documentation: Documentation {
        model: "A mass on a spring & a damper.\n\nMore words.",
        names: &[("m", "Mass, kg."), ("force", "The <driving> force.")],
    },
    token: "spring-token",
};

const PENDULUM: Export = Export {
    assignments: Assignments {
        parameters: &[("m", 1.5), ("l", 2.0), ("g", 9.81)],
        initial: &[("x", 1.2), ("y", -1.6), ("x.dot()", 0.8), ("y.dot", 0.6)],
        inputs: &[],
        tolerance: 1e-12,
        stop_time: None,
    },
    documentation: Documentation { model: "", names: &[] },
    token: "pendulum-token",
};

crate::export!(SpringMassDamper, SPRING);

/// Messages logged through the callback.
static LOGGED: Mutex<Vec<(i32, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn remember(
    _environment: *mut c_void,
    status: i32,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes a NUL-terminated message.
    let message = unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned();
    LOGGED.lock().unwrap().push((status, message));
}

/// Equal to rounding (the accelerations are solved through a factorisation of M).
fn close(values: &[f64], expected: &[f64]) -> bool {
    values.len() == expected.len()
        && values.iter().zip(expected).all(|(a, b)| (a - b).abs() <= 1e-14 * b.abs().max(1.0))
}

#[test]
fn the_model_description_lists_every_variable_with_its_start_and_structure() {
    let xml = model_description::<SpringMassDamper>(&SPRING, "SpringMassDamper").unwrap();
    assert!(xml.contains(r#"modelName="SpringMassDamper" description="A mass on a spring &amp; a damper.""#), "{xml}");
    assert!(xml.contains(r#"instantiationToken="spring-token""#));
    assert!(xml.contains(r#"<ModelExchange modelIdentifier="SpringMassDamper""#));
    assert!(xml.contains(r#"<CoSimulation modelIdentifier="SpringMassDamper""#));
    assert!(xml.contains(r#"<DefaultExperiment startTime="0.0" stopTime="3.0" tolerance="1e-12"/>"#), "{xml}");
    assert!(xml.contains(r#"name="m" valueReference="1" causality="parameter" variability="tunable" start="2.0" description="Mass, kg.""#), "{xml}");
    assert!(xml.contains(r#"name="force" valueReference="4" causality="input" variability="continuous" start="0.0" description="The &lt;driving&gt; force.""#), "{xml}");
    assert!(
        xml.contains(
            r#"name="x" valueReference="5" causality="output" variability="continuous" initial="exact" start="1.0""#
        ),
        "{xml}"
    );
    assert!(xml.contains(r#"name="der(x.dot())" valueReference="8" causality="local" variability="continuous" initial="calculated" derivative="6""#), "{xml}");
    assert!(xml.contains(r#"name="spring_force""#) && xml.contains(r#"name="input_power""#));
    assert!(xml.contains(r#"<ContinuousStateDerivative valueReference="7"/>"#));
    assert!(xml.contains(r#"<InitialUnknown valueReference="9"/>"#));
    // Every parameter needs a start value.
    let mut missing = SPRING;
    missing.assignments.parameters = &[("m", 2.0)];
    let error = model_description::<SpringMassDamper>(&missing, "SpringMassDamper").unwrap_err();
    assert!(error.contains("missing: k, c"), "{error}");
    let mut unknown = SPRING;
    unknown.assignments.initial = &[("z", 1.0)];
    let error = model_description::<SpringMassDamper>(&unknown, "SpringMassDamper").unwrap_err();
    assert!(error.contains("no coordinate `z`"), "{error}");
}

#[test]
fn model_exchange_gives_the_right_hand_side_and_its_exact_jacobians() {
    let names = variables::<SpringMassDamper>(None).unwrap();
    let (x, v) = (reference_of(&names, Role::State(0)).unwrap(), reference_of(&names, Role::State(1)).unwrap());
    let (dx, dv) =
        (reference_of(&names, Role::Derivative(0)).unwrap(), reference_of(&names, Role::Derivative(1)).unwrap());
    let force = reference_of(&names, Role::Input(0)).unwrap();
    let c = reference_of(&names, Role::Parameter(2)).unwrap();
    let mut instance = Instance::<SpringMassDamper>::new(&SPRING, Interface::ModelExchange, "spring-token").unwrap();
    instance.set(&[c, force], &[0.5, 3.0]).unwrap();
    instance.enter_initialization(None, 0.0).unwrap();
    instance.exit_initialization().unwrap();
    instance.enter_continuous_time_mode().unwrap();
    instance.set_continuous_states(&[0.25, -1.0]).unwrap();
    // m ẍ = F − k x − c ẋ: (3 − 8·0.25 + 0.5) / 2.
    let mut derivative = [0.0; 2];
    instance.continuous_state_derivatives(&mut derivative).unwrap();
    assert!(close(&derivative, &[-1.0, 0.75]), "{derivative:?}");
    let mut values = [0.0; 2];
    instance.get(&[dx, dv], &mut values).unwrap();
    assert!(close(&values, &derivative), "{values:?}");
    // ∂ẋ/∂x = [[0, 1], [−k/m, −c/m]], ∂ẋ/∂u = [0, 1/m]: J·(1, 2, 4) over (x, ẋ, F).
    let mut sensitivity = [0.0; 2];
    instance.directional_derivative(&[dx, dv], &[x, v, force], &[1.0, 2.0, 4.0], &mut sensitivity).unwrap();
    assert!(close(&sensitivity, &[2.0, -4.0 - 0.5 + 2.0]), "{sensitivity:?}");
    // Jᵀ·(1, 3): (−12, 1 − 0.75, 1.5).
    let mut adjoint = [0.0; 3];
    instance.adjoint_derivative(&[dx, dv], &[x, v, force], &[1.0, 3.0], &mut adjoint).unwrap();
    assert!(close(&adjoint, &[-12.0, 1.0 - 0.75, 1.5]), "{adjoint:?}");
    // The energies and outputs: T = m v²/2, V = k x²/2, the spring force −k x.
    let kinetic = reference_of(&names, Role::KineticEnergy).unwrap();
    let potential = reference_of(&names, Role::PotentialEnergy).unwrap();
    let spring = reference_of(&names, Role::Output(0)).unwrap();
    let mut observed = [0.0; 3];
    instance.get(&[kinetic, potential, spring], &mut observed).unwrap();
    assert!(close(&observed, &[1.0, 0.25, -2.0]), "{observed:?}");
    // Outputs have no derivatives here, and calculated variables cannot be set.
    assert!(instance
        .directional_derivative(&[kinetic], &[x], &[1.0], &mut [0.0])
        .unwrap_err()
        .message
        .contains("not provided"));
    assert!(instance.set(&[dx], &[1.0]).unwrap_err().message.contains("calculated"));
    assert!(instance.set(&[x], &[1.0]).unwrap_err().message.contains("fmi3SetContinuousStates"));
    // A snapshot restores the point exactly, through bytes too.
    let snapshot = instance.snapshot();
    instance.set_continuous_states(&[9.0, 9.0]).unwrap();
    let bytes = snapshot.to_bytes();
    instance.restore(&crate::instance::Snapshot::from_bytes::<SpringMassDamper>(&bytes).unwrap()).unwrap();
    instance.continuous_state_derivatives(&mut derivative).unwrap();
    assert!(close(&derivative, &[-1.0, 0.75]), "{derivative:?}");
    assert!(crate::instance::Snapshot::from_bytes::<SpringMassDamper>(&bytes[1..]).is_err());
}

#[test]
fn co_simulation_steps_follow_the_closed_form() {
    // m ẍ + k x = 0 from x = 1 at rest: x = cos 2t.
    let mut instance = Instance::<SpringMassDamper>::new(&SPRING, Interface::CoSimulation, "spring-token").unwrap();
    assert!(instance.do_step(0.0, 0.1).is_err(), "no step before initialisation");
    instance.enter_initialization(Some(1e-12), 0.0).unwrap();
    instance.exit_initialization().unwrap();
    assert_eq!(instance.mode(), Mode::Step);
    let names = variables::<SpringMassDamper>(None).unwrap();
    let x = reference_of(&names, Role::State(0)).unwrap();
    let mut t = 0.0;
    for _ in 0..30 {
        t = instance.do_step(t, 0.1).unwrap();
        let mut value = [0.0];
        instance.get(&[x], &mut value).unwrap();
        assert!((value[0] - (2.0 * t).cos()).abs() < 1e-9, "x({t}) = {}", value[0]);
    }
    assert!((t - 3.0).abs() < 1e-12);
    assert!(instance.do_step(1.0, 0.1).unwrap_err().message.contains("the FMU is at t = "));
}

/// The rod pendulum's Model Exchange state is its independent coordinate and speed (x and ẋ
/// at this start: the partition makes y dependent where |∂Φ/∂y| = 2|y| is the larger), y and ẏ
/// solved from the rod; the description says so.
#[test]
fn a_constrained_model_exchanges_its_independent_coordinates_and_speeds() {
    let xml = model_description::<CartesianPendulum>(&PENDULUM, "CartesianPendulum").unwrap();
    assert!(
        xml.contains(
            r#"name="x" valueReference="4" causality="output" variability="continuous" initial="exact" start="1.2""#
        ),
        "{xml}"
    );
    assert!(xml.contains(r#"name="y" valueReference="5" causality="output" variability="continuous" initial="calculated" description="generalized coordinate y, solved from the constraints""#), "{xml}");
    assert!(
        xml.contains(r#"name="der(x)""#) && xml.contains(r#"name="der(x.dot())""#) && !xml.contains(r#"name="der(y)""#),
        "{xml}"
    );
    assert!(xml.contains(r#"providesDirectionalDerivatives="false""#));
    let mut instance =
        Instance::<CartesianPendulum>::new(&PENDULUM, Interface::ModelExchange, "pendulum-token").unwrap();
    assert_eq!(instance.state_count(), 2);
    instance.enter_initialization(None, 0.0).unwrap();
    instance.exit_initialization().unwrap();
    instance.enter_continuous_time_mode().unwrap();
    // x = 1, ẋ = 0.5 on the rod of length 2, hanging: y = −√3, ẏ = −x ẋ / y.
    instance.set_continuous_states(&[1.0, 0.5]).unwrap();
    let names = variables::<CartesianPendulum>(Some(&[0, 2])).unwrap();
    let state: Vec<u32> = (0..4).map(|index| reference_of(&names, Role::State(index)).unwrap()).collect();
    let mut full = [0.0; 4];
    instance.get(&state, &mut full).unwrap();
    let y = -(3.0f64).sqrt();
    assert!(close(&full, &[1.0, y, 0.5, -0.5 / y]), "{full:?}");
    // The derivative of (x, ẋ): (ẋ, ẍ) with ẍ = 2 λ x / m, λ = −m (v² − g y) / (2 l²).
    let mut derivative = [0.0; 2];
    instance.continuous_state_derivatives(&mut derivative).unwrap();
    let (m, l, g) = (1.5, 2.0, 9.81);
    let speed_squared = 0.25 + (0.5 / y).powi(2);
    let lambda = -m * (speed_squared - g * y) / (2.0 * l * l);
    assert!(close(&derivative, &[0.5, 2.0 * lambda * 1.0 / m]), "{derivative:?}");
    let mut read = [0.0; 2];
    instance.continuous_states(&mut read).unwrap();
    assert_eq!(read, [1.0, 0.5]);
    assert!(instance.set_continuous_states(&[1.0, 0.5, 0.0, 0.0]).is_err());
    // A configuration the rod cannot reach is a discard: the importer may retry with a smaller step.
    instance.set_continuous_states(&[3.0, 0.0]).unwrap();
    let failure = instance.continuous_state_derivatives(&mut derivative).unwrap_err();
    assert!(failure.discard, "{failure:?}");
}

#[test]
fn a_constrained_model_shows_its_multipliers() {
    let names = variables::<CartesianPendulum>(Some(&[0, 2])).unwrap();
    assert_eq!(names.last().unwrap().name, "lambda.rod");
    let mut instance =
        Instance::<CartesianPendulum>::new(&PENDULUM, Interface::CoSimulation, "pendulum-token").unwrap();
    instance.enter_initialization(None, 0.0).unwrap();
    instance.exit_initialization().unwrap();
    let mut t = 0.0;
    let references: Vec<u32> = (0..4).map(|index| reference_of(&names, Role::State(index)).unwrap()).collect();
    let lambda = reference_of(&names, Role::Multiplier(0)).unwrap();
    for _ in 0..5 {
        t = instance.do_step(t, 0.2).unwrap();
        let mut state = [0.0; 4];
        instance.get(&references, &mut state).unwrap();
        let mut value = [0.0];
        instance.get(&[lambda], &mut value).unwrap();
        // λ = −m (v² − g y) / (2 l²) (tests/it/simulation.rs: Newton along the rod).
        let (m, l, g) = (1.5, 2.0, 9.81);
        let expected = -m * (state[2] * state[2] + state[3] * state[3] - g * state[1]) / (2.0 * l * l);
        assert!((value[0] - expected).abs() < 1e-8, "λ = {} against {expected}", value[0]);
        assert!((state[0].hypot(state[1]) - l).abs() < 1e-9, "on the rod: {state:?}");
    }
}

#[test]
fn the_c_api_reports_failures_through_the_log_and_never_panics() {
    use __lagrange_fmi_exports as api;
    // SAFETY: the calls follow the FMI 3.0 C API with valid pointers (and a null instance).
    unsafe {
        assert_eq!(CStr::from_ptr(api::fmi3GetVersion()).to_str().unwrap(), "3.0");
        let wrong = api::fmi3InstantiateModelExchange(
            c"spring".as_ptr(),
            c"another-token".as_ptr(),
            std::ptr::null(),
            false,
            false,
            std::ptr::null_mut(),
            Some(remember),
        );
        assert!(wrong.is_null());
        assert!(LOGGED
            .lock()
            .unwrap()
            .iter()
            .any(|(status, message)| *status == crate::ffi::ERROR && message.contains("different builds")));
        let instance = api::fmi3InstantiateModelExchange(
            c"spring".as_ptr(),
            c"spring-token".as_ptr(),
            std::ptr::null(),
            false,
            false,
            std::ptr::null_mut(),
            Some(remember),
        );
        assert!(!instance.is_null());
        let mut count = 0usize;
        assert_eq!(api::fmi3GetNumberOfContinuousStates(instance, &mut count), crate::ffi::OK);
        assert_eq!(count, 2);
        // A value reference that does not exist, and a null array with a count.
        let mut value = 0.0;
        assert_eq!(api::fmi3GetFloat64(instance, [999u32].as_ptr(), 1, &mut value, 1), crate::ffi::ERROR);
        assert_eq!(api::fmi3GetFloat64(instance, std::ptr::null(), 1, &mut value, 1), crate::ffi::ERROR);
        assert_eq!(api::fmi3GetInt32(instance, std::ptr::null(), 0, std::ptr::null_mut(), 0), crate::ffi::OK);
        assert_eq!(api::fmi3GetInt32(instance, [1u32].as_ptr(), 1, std::ptr::null_mut(), 1), crate::ffi::ERROR);
        assert_eq!(
            api::fmi3DoStep(
                instance,
                0.0,
                0.1,
                false,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut()
            ),
            crate::ffi::ERROR
        );
        let logged = LOGGED.lock().unwrap();
        assert!(
            logged
                .iter()
                .any(|(_, message)| message.contains("spring: fmi3GetFloat64: no variable has value reference 999")),
            "{logged:?}"
        );
        assert!(logged.iter().any(|(_, message)| message.contains("Co-Simulation call")), "{logged:?}");
        drop(logged);
        assert_eq!(api::fmi3Terminate(std::ptr::null_mut()), crate::ffi::ERROR);
        api::fmi3FreeInstance(instance);
    }
}
