//! The C side of the FMI 3.0 API (the types of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`):
//! raw pointers checked and turned into slices, every call run under `catch_unwind` so that no
//! panic crosses into the importer, and every failure logged through the importer's callback
//! with an `fmi3Error`, `fmi3Discard` or `fmi3Fatal` status. [`crate::export!`] defines the
//! exported symbols over these functions.
#![allow(unsafe_code)]
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use lagrange_runtime::evaluate::Evaluate;

use crate::description::Export;
use crate::instance::{Failure, Instance, Interface, Outcome, Snapshot};

/// `fmi3Status`.
pub type Status = i32;
/// `fmi3OK`.
pub const OK: Status = 0;
/// `fmi3Discard`.
pub const DISCARD: Status = 2;
/// `fmi3Error`.
pub const ERROR: Status = 3;
/// `fmi3Fatal`.
pub const FATAL: Status = 4;

/// `fmi3LogMessageCallback`.
pub type LogMessage = Option<
    unsafe extern "C" fn(environment: *mut c_void, status: Status, category: *const c_char, message: *const c_char),
>;

/// An instance as the importer holds it: the model's instance and how to log.
pub struct Handle<M: Evaluate> {
    instance: Instance<M>,
    name: String,
    environment: *mut c_void,
    log: LogMessage,
    logging: bool,
}

impl<M: Evaluate> Handle<M> {
    fn log(&self, status: Status, category: &str, message: &str) {
        if let Some(log) = self.log {
            log_with(log, self.environment, status, category, &format!("{}: {message}", self.name));
        }
    }
}

fn log_with(
    log: unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char),
    environment: *mut c_void,
    status: Status,
    category: &str,
    message: &str,
) {
    let category = CString::new(category.replace('\0', " ")).unwrap_or_default();
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the importer gave this callback for this environment; the strings live across the call.
    unsafe { log(environment, status, category.as_ptr(), message.as_ptr()) }
}

/// `fmi3GetVersion`.
pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// A C string as Rust text (`None` for a null pointer).
unsafe fn text<'a>(pointer: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    // SAFETY: the importer passes null or a NUL-terminated string that outlives the call.
    (!pointer.is_null()).then(|| unsafe { CStr::from_ptr(pointer) }.to_string_lossy())
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateCoSimulation`: a new instance, or null
/// with the reason logged.
pub unsafe fn instantiate<M: Evaluate>(
    export: &Export,
    interface: Interface,
    name: *const c_char,
    token: *const c_char,
    logging: bool,
    environment: *mut c_void,
    log: LogMessage,
) -> *mut c_void {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as `text`.
        let name = unsafe { text(name) }.map(|name| name.into_owned()).unwrap_or_else(|| M::model_name().to_owned());
        // SAFETY: as `text`.
        let token = unsafe { text(token) }.map(|token| token.into_owned()).unwrap_or_default();
        match Instance::<M>::new(export, interface, &token) {
            Ok(instance) => {
                Ok(Box::into_raw(Box::new(Handle { instance, name, environment, log, logging })) as *mut c_void)
            }
            Err(failure) => Err(format!("{name}: {}", failure.message)),
        }
    }));
    let message = match made {
        Ok(Ok(pointer)) => return pointer,
        Ok(Err(message)) => message,
        Err(_) => format!("{}: instantiation panicked", M::model_name()),
    };
    if let Some(log) = log {
        log_with(log, environment, ERROR, "logStatusError", &message);
    }
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
pub unsafe fn free<M: Evaluate>(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: a non-null instance is one `instantiate` made, freed once by the importer.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(instance as *mut Handle<M>) })));
    }
}

/// Runs `call` on the instance, logging and reporting its failure or panic.
pub unsafe fn with<M: Evaluate>(
    instance: *mut c_void,
    function: &str,
    call: impl FnOnce(&mut Handle<M>) -> Outcome<()>,
) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null instance is one `instantiate` made and not yet freed; FMI calls on one
    // instance are not concurrent.
    let handle = unsafe { &mut *(instance as *mut Handle<M>) };
    match catch_unwind(AssertUnwindSafe(|| call(&mut *handle))) {
        Ok(Ok(())) => OK,
        Ok(Err(Failure { discard, message })) => {
            let status = if discard { DISCARD } else { ERROR };
            handle.log(
                status,
                if discard { "logStatusDiscard" } else { "logStatusError" },
                &format!("{function}: {message}"),
            );
            status
        }
        Err(_) => {
            handle.log(FATAL, "logStatusFatal", &format!("{function} panicked"));
            FATAL
        }
    }
}

/// A slice of `length` values at `pointer`, checked for null.
unsafe fn slice<'a, T>(pointer: *const T, length: usize, what: &str) -> Outcome<&'a [T]> {
    if length == 0 {
        return Ok(&[]);
    }
    if pointer.is_null() {
        return Err(Failure::error(format!("{what} is a null pointer")));
    }
    // SAFETY: the importer passes `length` valid values at a non-null pointer.
    Ok(unsafe { std::slice::from_raw_parts(pointer, length) })
}

/// A mutable slice of `length` values at `pointer`, checked for null.
unsafe fn slice_mut<'a, T>(pointer: *mut T, length: usize, what: &str) -> Outcome<&'a mut [T]> {
    if length == 0 {
        return Ok(&mut []);
    }
    if pointer.is_null() {
        return Err(Failure::error(format!("{what} is a null pointer")));
    }
    // SAFETY: the importer passes room for `length` values at a non-null pointer.
    Ok(unsafe { std::slice::from_raw_parts_mut(pointer, length) })
}

/// Writes `value` through `pointer` if it is not null.
unsafe fn put<T>(pointer: *mut T, value: T) {
    if !pointer.is_null() {
        // SAFETY: the importer passes null or a valid pointer to an output argument.
        unsafe { pointer.write(value) }
    }
}

/// `fmi3SetDebugLogging`.
pub unsafe fn set_debug_logging<M: Evaluate>(instance: *mut c_void, on: bool) -> Status {
    unsafe {
        with::<M>(instance, "fmi3SetDebugLogging", |handle| {
            handle.logging = on;
            Ok(())
        })
    }
}

/// `fmi3EnterInitializationMode`.
pub unsafe fn enter_initialization_mode<M: Evaluate>(
    instance: *mut c_void,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
) -> Status {
    unsafe {
        with::<M>(instance, "fmi3EnterInitializationMode", |handle| {
            handle.instance.enter_initialization(tolerance_defined.then_some(tolerance), start_time)
        })
    }
}

/// A call that takes no arguments beyond the instance.
pub unsafe fn plain<M: Evaluate>(
    instance: *mut c_void,
    function: &str,
    call: impl FnOnce(&mut Instance<M>) -> Outcome<()>,
) -> Status {
    unsafe { with::<M>(instance, function, |handle| call(&mut handle.instance)) }
}

/// `fmi3GetFloat64`.
pub unsafe fn get_float64<M: Evaluate>(
    instance: *mut c_void,
    references: *const u32,
    count: usize,
    values: *mut f64,
    value_count: usize,
) -> Status {
    unsafe {
        with::<M>(instance, "fmi3GetFloat64", |handle| {
            let references = slice(references, count, "valueReferences")?;
            let values = slice_mut(values, value_count, "values")?;
            handle.instance.get(references, values)
        })
    }
}

/// `fmi3SetFloat64`.
pub unsafe fn set_float64<M: Evaluate>(
    instance: *mut c_void,
    references: *const u32,
    count: usize,
    values: *const f64,
    value_count: usize,
) -> Status {
    unsafe {
        with::<M>(instance, "fmi3SetFloat64", |handle| {
            let references = slice(references, count, "valueReferences")?;
            let values = slice(values, value_count, "values")?;
            handle.instance.set(references, values)
        })
    }
}

/// A typed get or set of a type the FMU has no variables of: fine for no value references,
/// an error naming the type otherwise.
pub unsafe fn no_variables_of_type<M: Evaluate>(instance: *mut c_void, function: &str, count: usize) -> Status {
    unsafe {
        with::<M>(instance, function, |_| {
            if count == 0 {
                Ok(())
            } else {
                Err(Failure::error("the FMU has Float64 variables only"))
            }
        })
    }
}

/// A call of a feature the FMU does not have (clocks, scheduled execution, configuration mode).
pub unsafe fn unsupported<M: Evaluate>(instance: *mut c_void, function: &str) -> Status {
    unsafe {
        with::<M>(instance, function, |_| {
            Err(Failure::error("not supported: the FMU has no clocks, configuration mode or scheduled execution"))
        })
    }
}

/// `fmi3GetNumberOfVariableDependencies`: 0 dependencies declared (all knowns may matter).
pub unsafe fn number_of_variable_dependencies<M: Evaluate>(instance: *mut c_void, count: *mut usize) -> Status {
    unsafe {
        with::<M>(instance, "fmi3GetNumberOfVariableDependencies", |_| {
            put(count, 0);
            Ok(())
        })
    }
}

/// `fmi3UpdateDiscreteStates`: the model has no discrete states or time events.
pub unsafe fn update_discrete_states<M: Evaluate>(
    instance: *mut c_void,
    discrete_states_need_update: *mut bool,
    terminate_simulation: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_time_defined: *mut bool,
    next_event_time: *mut f64,
) -> Status {
    unsafe {
        with::<M>(instance, "fmi3UpdateDiscreteStates", |_| {
            put(discrete_states_need_update, false);
            put(terminate_simulation, false);
            put(nominals_changed, false);
            put(values_changed, false);
            put(next_event_time_defined, false);
            put(next_event_time, 0.0);
            Ok(())
        })
    }
}

/// `fmi3CompletedIntegratorStep`: no event and no termination.
pub unsafe fn completed_integrator_step<M: Evaluate>(
    instance: *mut c_void,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> Status {
    unsafe {
        with::<M>(instance, "fmi3CompletedIntegratorStep", |_| {
            put(enter_event_mode, false);
            put(terminate_simulation, false);
            Ok(())
        })
    }
}

/// `fmi3SetTime`.
pub unsafe fn set_time<M: Evaluate>(instance: *mut c_void, time: f64) -> Status {
    unsafe { plain::<M>(instance, "fmi3SetTime", |instance| instance.set_time(time)) }
}

/// `fmi3SetContinuousStates`.
pub unsafe fn set_continuous_states<M: Evaluate>(instance: *mut c_void, states: *const f64, count: usize) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3SetContinuousStates", |instance| {
            instance.set_continuous_states(slice(states, count, "continuousStates")?)
        })
    }
}

/// `fmi3GetContinuousStates`.
pub unsafe fn get_continuous_states<M: Evaluate>(instance: *mut c_void, states: *mut f64, count: usize) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3GetContinuousStates", |instance| {
            instance.continuous_states(slice_mut(states, count, "continuousStates")?)
        })
    }
}

/// `fmi3GetContinuousStateDerivatives`.
pub unsafe fn get_continuous_state_derivatives<M: Evaluate>(
    instance: *mut c_void,
    derivatives: *mut f64,
    count: usize,
) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3GetContinuousStateDerivatives", |instance| {
            instance.continuous_state_derivatives(slice_mut(derivatives, count, "derivatives")?)
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`: 1 for each.
pub unsafe fn get_nominals<M: Evaluate>(instance: *mut c_void, nominals: *mut f64, count: usize) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3GetNominalsOfContinuousStates", |instance| {
            if count != instance.state_count() {
                return Err(Failure::error(format!(
                    "{count} nominals asked for; the model has {} states",
                    instance.state_count()
                )));
            }
            slice_mut(nominals, count, "nominals")?.fill(1.0);
            Ok(())
        })
    }
}

/// `fmi3GetEventIndicators`: the model declares none.
pub unsafe fn get_event_indicators<M: Evaluate>(instance: *mut c_void, count: usize) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3GetEventIndicators", |_| {
            if count == 0 {
                Ok(())
            } else {
                Err(Failure::error(format!("{count} event indicators asked for; the model has none")))
            }
        })
    }
}

/// `fmi3GetNumberOfContinuousStates` and `fmi3GetNumberOfEventIndicators`.
pub unsafe fn get_count<M: Evaluate>(instance: *mut c_void, function: &str, states: bool, count: *mut usize) -> Status {
    unsafe {
        plain::<M>(instance, function, |instance| {
            put(count, if states { instance.state_count() } else { 0 });
            Ok(())
        })
    }
}

/// `fmi3DoStep`.
pub unsafe fn do_step<M: Evaluate>(
    instance: *mut c_void,
    current: f64,
    step: f64,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3DoStep", |instance| {
            put(event_handling_needed, false);
            put(terminate_simulation, false);
            put(early_return, false);
            let reached = instance.do_step(current, step);
            put(last_successful_time, reached.as_ref().copied().unwrap_or(current));
            reached.map(|_| ())
        })
    }
}

/// `fmi3GetDirectionalDerivative` (`adjoint = false`) and `fmi3GetAdjointDerivative`.
pub unsafe fn derivative<M: Evaluate>(
    instance: *mut c_void,
    adjoint: bool,
    unknowns: *const u32,
    unknown_count: usize,
    knowns: *const u32,
    known_count: usize,
    seed: *const f64,
    seed_count: usize,
    sensitivity: *mut f64,
    sensitivity_count: usize,
) -> Status {
    let function = if adjoint { "fmi3GetAdjointDerivative" } else { "fmi3GetDirectionalDerivative" };
    unsafe {
        plain::<M>(instance, function, |instance| {
            let unknowns = slice(unknowns, unknown_count, "unknowns")?;
            let knowns = slice(knowns, known_count, "knowns")?;
            let seed = slice(seed, seed_count, "seed")?;
            let sensitivity = slice_mut(sensitivity, sensitivity_count, "sensitivity")?;
            if adjoint {
                instance.adjoint_derivative(unknowns, knowns, seed, sensitivity)
            } else {
                instance.directional_derivative(unknowns, knowns, seed, sensitivity)
            }
        })
    }
}

/// `fmi3GetFMUState`: a new snapshot, or the one given overwritten.
pub unsafe fn get_fmu_state<M: Evaluate>(instance: *mut c_void, state: *mut *mut c_void) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3GetFMUState", |instance| {
            if state.is_null() {
                return Err(Failure::error("FMUState is a null pointer"));
            }
            let snapshot = instance.snapshot();
            let existing = state.read();
            if existing.is_null() {
                state.write(Box::into_raw(Box::new(snapshot)) as *mut c_void);
            } else {
                // SAFETY: a non-null FMU state is one this function made.
                *(existing as *mut Snapshot) = snapshot;
            }
            Ok(())
        })
    }
}

/// `fmi3SetFMUState`.
pub unsafe fn set_fmu_state<M: Evaluate>(instance: *mut c_void, state: *mut c_void) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3SetFMUState", |instance| {
            if state.is_null() {
                return Err(Failure::error("FMUState is a null pointer"));
            }
            // SAFETY: a non-null FMU state is one `get_fmu_state` or `deserialize` made.
            instance.restore(&*(state as *const Snapshot))
        })
    }
}

/// `fmi3FreeFMUState`.
pub unsafe fn free_fmu_state<M: Evaluate>(instance: *mut c_void, state: *mut *mut c_void) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3FreeFMUState", |_| {
            if !state.is_null() && !state.read().is_null() {
                // SAFETY: a non-null FMU state is one this crate made, freed once.
                drop(Box::from_raw(state.read() as *mut Snapshot));
                state.write(std::ptr::null_mut());
            }
            Ok(())
        })
    }
}

/// `fmi3SerializedFMUStateSize`.
pub unsafe fn serialized_size<M: Evaluate>(instance: *mut c_void, state: *mut c_void, size: *mut usize) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3SerializedFMUStateSize", |_| {
            if state.is_null() {
                return Err(Failure::error("FMUState is a null pointer"));
            }
            put(size, (*(state as *const Snapshot)).to_bytes().len());
            Ok(())
        })
    }
}

/// `fmi3SerializeFMUState`.
pub unsafe fn serialize<M: Evaluate>(instance: *mut c_void, state: *mut c_void, bytes: *mut u8, size: usize) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3SerializeFMUState", |_| {
            if state.is_null() {
                return Err(Failure::error("FMUState is a null pointer"));
            }
            let serialized = (*(state as *const Snapshot)).to_bytes();
            if serialized.len() != size {
                return Err(Failure::error(format!("the state takes {} bytes, not {size}", serialized.len())));
            }
            slice_mut(bytes, size, "serializedState")?.copy_from_slice(&serialized);
            Ok(())
        })
    }
}

/// `fmi3DeserializeFMUState`.
pub unsafe fn deserialize<M: Evaluate>(
    instance: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    unsafe {
        plain::<M>(instance, "fmi3DeserializeFMUState", |_| {
            if state.is_null() {
                return Err(Failure::error("FMUState is a null pointer"));
            }
            let snapshot = Snapshot::from_bytes::<M>(slice(bytes, size, "serializedState")?)?;
            let existing = state.read();
            if existing.is_null() {
                state.write(Box::into_raw(Box::new(snapshot)) as *mut c_void);
            } else {
                *(existing as *mut Snapshot) = snapshot;
            }
            Ok(())
        })
    }
}
