//! Generated models as FMI 3.0 Functional Mock-up Units, for Model Exchange and Co-Simulation.
//!
//! `cargo lagrange fmu MODEL` writes a small `cdylib` crate that invokes [`export!`] for the
//! model, builds it, writes `modelDescription.xml` with [`description::model_description`] and
//! zips both into `MODEL.fmu`. Users of the FMU need nothing of this crate.
//!
//! What the FMU holds ([`variables`]): the parameters (tunable, their doc comments as
//! descriptions), the inputs, the state `(q, q̇)` as continuous states and outputs, their
//! derivatives, and as outputs the kinetic and potential energies, the model's `outputs { … }`
//! and a constrained model's multipliers. Model Exchange evaluates the right-hand side with
//! the model's generated code; Co-Simulation integrates each communication step with the
//! runtime's integrator ([`lagrange_runtime::model::Model::simulate`], inputs held over the
//! step). Directional and adjoint derivatives are the exact Jacobians `∂ẋ/∂x`, `∂ẋ/∂u`. A
//! constrained model's continuous states are its independent coordinates and speeds
//! ([`start::Reduction`]), the dependent ones calculated outputs solved from the constraints.
//!
//! This crate was preferred to `fmi-export` 0.3, whose model is a derived struct with one
//! field per variable (a generated model's sizes are constants of its traits) and whose
//! directional derivative is left unimplemented (a panic across the C boundary).
//!
//! ```text
//! // src/lib.rs of the crate `cargo lagrange fmu` writes:
//! lagrange_fmi::export!(::models::SpringMassDamper, EXPORT);
//! ```

#![warn(missing_docs)]

pub mod description;
pub mod ffi;
pub mod instance;
pub mod start;
pub mod variables;

#[cfg(test)]
mod tests;

pub use description::{model_description, Documentation, Export};
pub use start::Assignments;

/// The FMI 3.0 platform tuple of a Rust target triple (the folder of `binaries/` its library
/// goes in), or `None` for a platform FMI names no tuple for.
///
/// ```
/// assert_eq!(lagrange_fmi::platform_tuple("x86_64-unknown-linux-gnu"), Some("x86_64-linux"));
/// assert_eq!(lagrange_fmi::platform_tuple("aarch64-apple-darwin"), Some("aarch64-darwin"));
/// assert_eq!(lagrange_fmi::platform_tuple("x86_64-pc-windows-msvc"), Some("x86_64-windows"));
/// ```
pub fn platform_tuple(triple: &str) -> Option<&'static str> {
    let architecture = match triple.split('-').next()? {
        "x86_64" => "x86_64",
        "aarch64" => "aarch64",
        "i686" | "i586" => "x86",
        _ => return None,
    };
    let system = if triple.contains("linux") {
        "linux"
    } else if triple.contains("windows") {
        "windows"
    } else if triple.contains("darwin") {
        "darwin"
    } else {
        return None;
    };
    Some(match (architecture, system) {
        ("x86_64", "linux") => "x86_64-linux",
        ("x86_64", "windows") => "x86_64-windows",
        ("x86_64", "darwin") => "x86_64-darwin",
        ("aarch64", "linux") => "aarch64-linux",
        ("aarch64", "windows") => "aarch64-windows",
        ("aarch64", "darwin") => "aarch64-darwin",
        ("x86", "linux") => "x86-linux",
        ("x86", "windows") => "x86-windows",
        _ => return None,
    })
}

/// Defines the FMI 3.0 C API of the model `$model` (a generated model type) exported as
/// `$export` (a [`Export`] constant): every `fmi3…` function of Model Exchange and
/// Co-Simulation, each a thin `extern "C"` shim over [`ffi`]. Invoke it once, in a `cdylib`.
#[macro_export]
macro_rules! export {
    // `fmi3Get…`/`fmi3Set…` of a type the FMU has none of: `(instance, references, count,
    // values, value_count)`; the values' type does not matter behind a pointer.
    (@absent_types $($function:ident)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $function(
                instance: __Instance,
                _references: *const u32,
                count: usize,
                _values: *mut c_void,
                _value_count: usize,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, stringify!($function), count) }
            }
        )*
    };
    // Clock intervals and shifts, never supported: `(instance, references, count, arrays…)`,
    // declared with the longest form's three arrays (the C caller passes two or three; the
    // extra argument is never read).
    (@unsupported_with_arrays $($function:ident)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $function(
                instance: __Instance,
                _references: *const u32,
                _count: usize,
                _first: *mut c_void,
                _second: *mut c_void,
                _third: *mut c_void,
            ) -> ffi::Status {
                unsafe { ffi::unsupported::<__Model>(instance, stringify!($function)) }
            }
        )*
    };
    ($model:ty, $export:expr $(,)?) => {
        #[doc(hidden)]
        #[allow(non_snake_case, unsafe_code, clippy::missing_safety_doc)]
        pub mod __lagrange_fmi_exports {
            // The model and the export are named as at the invocation (explicit items below
            // shadow the glob).
            #[allow(unused_imports)]
            use super::*;
            use ::core::ffi::{c_char, c_void};
            use $crate::ffi;
            type __Model = $model;
            type __Instance = *mut c_void;
            const __EXPORT: $crate::Export = $export;

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                ffi::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                instance: __Instance,
                on: bool,
                _categories: usize,
                _names: *const *const c_char,
            ) -> ffi::Status {
                unsafe { ffi::set_debug_logging::<__Model>(instance, on) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: *const c_char,
                token: *const c_char,
                _resources: *const c_char,
                _visible: bool,
                logging: bool,
                environment: *mut c_void,
                log: ffi::LogMessage,
            ) -> __Instance {
                unsafe {
                    ffi::instantiate::<__Model>(
                        &__EXPORT,
                        $crate::instance::Interface::ModelExchange,
                        name,
                        token,
                        logging,
                        environment,
                        log,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: *const c_char,
                token: *const c_char,
                _resources: *const c_char,
                _visible: bool,
                logging: bool,
                _event_mode_used: bool,
                _early_return_allowed: bool,
                _required_intermediate: *const u32,
                _required_count: usize,
                environment: *mut c_void,
                log: ffi::LogMessage,
                _intermediate_update: *const c_void,
            ) -> __Instance {
                unsafe {
                    ffi::instantiate::<__Model>(
                        &__EXPORT,
                        $crate::instance::Interface::CoSimulation,
                        name,
                        token,
                        logging,
                        environment,
                        log,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                _name: *const c_char,
                _token: *const c_char,
                _resources: *const c_char,
                _visible: bool,
                _logging: bool,
                _environment: *mut c_void,
                _log: ffi::LogMessage,
                _clock_update: *const c_void,
                _lock: *const c_void,
                _unlock: *const c_void,
            ) -> __Instance {
                ::core::ptr::null_mut()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(instance: __Instance) {
                unsafe { ffi::free::<__Model>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                instance: __Instance,
                tolerance_defined: bool,
                tolerance: f64,
                start_time: f64,
                _stop_time_defined: bool,
                _stop_time: f64,
            ) -> ffi::Status {
                unsafe { ffi::enter_initialization_mode::<__Model>(instance, tolerance_defined, tolerance, start_time) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3ExitInitializationMode", |i| i.exit_initialization()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3EnterEventMode", |i| i.enter_event_mode()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3Terminate", |i| i.terminate()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3Reset", |i| i.reset()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                instance: __Instance,
                references: *const u32,
                count: usize,
                values: *mut f64,
                value_count: usize,
            ) -> ffi::Status {
                unsafe { ffi::get_float64::<__Model>(instance, references, count, values, value_count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                instance: __Instance,
                references: *const u32,
                count: usize,
                values: *const f64,
                value_count: usize,
            ) -> ffi::Status {
                unsafe { ffi::set_float64::<__Model>(instance, references, count, values, value_count) }
            }
            $crate::export!(@absent_types
                fmi3GetFloat32 fmi3SetFloat32 fmi3GetInt8 fmi3SetInt8 fmi3GetUInt8 fmi3SetUInt8
                fmi3GetInt16 fmi3SetInt16 fmi3GetUInt16 fmi3SetUInt16 fmi3GetInt32 fmi3SetInt32
                fmi3GetUInt32 fmi3SetUInt32 fmi3GetInt64 fmi3SetInt64 fmi3GetUInt64 fmi3SetUInt64
                fmi3GetBoolean fmi3SetBoolean fmi3GetString fmi3SetString
            );
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                instance: __Instance,
                _references: *const u32,
                count: usize,
                _sizes: *mut usize,
                _values: *mut c_void,
                _value_count: usize,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, "fmi3GetBinary", count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                instance: __Instance,
                _references: *const u32,
                count: usize,
                _sizes: *const usize,
                _values: *const c_void,
                _value_count: usize,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, "fmi3SetBinary", count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                instance: __Instance,
                _references: *const u32,
                count: usize,
                _values: *mut c_void,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, "fmi3GetClock", count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                instance: __Instance,
                _references: *const u32,
                count: usize,
                _values: *const c_void,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, "fmi3SetClock", count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                instance: __Instance,
                _reference: u32,
                count: *mut usize,
            ) -> ffi::Status {
                unsafe { ffi::number_of_variable_dependencies::<__Model>(instance, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                instance: __Instance,
                _dependent: u32,
                _element_indices: *mut usize,
                _independents: *mut u32,
                _independent_indices: *mut usize,
                _kinds: *mut c_void,
                count: usize,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, "fmi3GetVariableDependencies", count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(instance: __Instance, state: *mut *mut c_void) -> ffi::Status {
                unsafe { ffi::get_fmu_state::<__Model>(instance, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(instance: __Instance, state: *mut c_void) -> ffi::Status {
                unsafe { ffi::set_fmu_state::<__Model>(instance, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(instance: __Instance, state: *mut *mut c_void) -> ffi::Status {
                unsafe { ffi::free_fmu_state::<__Model>(instance, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                instance: __Instance,
                state: *mut c_void,
                size: *mut usize,
            ) -> ffi::Status {
                unsafe { ffi::serialized_size::<__Model>(instance, state, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                instance: __Instance,
                state: *mut c_void,
                bytes: *mut u8,
                size: usize,
            ) -> ffi::Status {
                unsafe { ffi::serialize::<__Model>(instance, state, bytes, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                instance: __Instance,
                bytes: *const u8,
                size: usize,
                state: *mut *mut c_void,
            ) -> ffi::Status {
                unsafe { ffi::deserialize::<__Model>(instance, bytes, size, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                instance: __Instance,
                unknowns: *const u32,
                unknown_count: usize,
                knowns: *const u32,
                known_count: usize,
                seed: *const f64,
                seed_count: usize,
                sensitivity: *mut f64,
                sensitivity_count: usize,
            ) -> ffi::Status {
                unsafe {
                    ffi::derivative::<__Model>(
                        instance, false, unknowns, unknown_count, knowns, known_count, seed, seed_count,
                        sensitivity, sensitivity_count,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                instance: __Instance,
                unknowns: *const u32,
                unknown_count: usize,
                knowns: *const u32,
                known_count: usize,
                seed: *const f64,
                seed_count: usize,
                sensitivity: *mut f64,
                sensitivity_count: usize,
            ) -> ffi::Status {
                unsafe {
                    ffi::derivative::<__Model>(
                        instance, true, unknowns, unknown_count, knowns, known_count, seed, seed_count,
                        sensitivity, sensitivity_count,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: __Instance) -> ffi::Status {
                unsafe { ffi::unsupported::<__Model>(instance, "fmi3EnterConfigurationMode") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: __Instance) -> ffi::Status {
                unsafe { ffi::unsupported::<__Model>(instance, "fmi3ExitConfigurationMode") }
            }
            $crate::export!(@unsupported_with_arrays
                fmi3GetIntervalDecimal fmi3GetIntervalFraction fmi3GetShiftDecimal fmi3GetShiftFraction
                fmi3SetIntervalDecimal fmi3SetIntervalFraction fmi3SetShiftDecimal fmi3SetShiftFraction
            );
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3EvaluateDiscreteStates", |_| Ok(())) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                instance: __Instance,
                need_update: *mut bool,
                terminate: *mut bool,
                nominals_changed: *mut bool,
                values_changed: *mut bool,
                next_event_time_defined: *mut bool,
                next_event_time: *mut f64,
            ) -> ffi::Status {
                unsafe {
                    ffi::update_discrete_states::<__Model>(
                        instance, need_update, terminate, nominals_changed, values_changed,
                        next_event_time_defined, next_event_time,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                instance: __Instance,
                _no_set_state_prior: bool,
                enter_event_mode: *mut bool,
                terminate: *mut bool,
            ) -> ffi::Status {
                unsafe { ffi::completed_integrator_step::<__Model>(instance, enter_event_mode, terminate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(instance: __Instance, time: f64) -> ffi::Status {
                unsafe { ffi::set_time::<__Model>(instance, time) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                instance: __Instance,
                states: *const f64,
                count: usize,
            ) -> ffi::Status {
                unsafe { ffi::set_continuous_states::<__Model>(instance, states, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                instance: __Instance,
                derivatives: *mut f64,
                count: usize,
            ) -> ffi::Status {
                unsafe { ffi::get_continuous_state_derivatives::<__Model>(instance, derivatives, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                instance: __Instance,
                _indicators: *mut f64,
                count: usize,
            ) -> ffi::Status {
                unsafe { ffi::get_event_indicators::<__Model>(instance, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                instance: __Instance,
                states: *mut f64,
                count: usize,
            ) -> ffi::Status {
                unsafe { ffi::get_continuous_states::<__Model>(instance, states, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                instance: __Instance,
                nominals: *mut f64,
                count: usize,
            ) -> ffi::Status {
                unsafe { ffi::get_nominals::<__Model>(instance, nominals, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(instance: __Instance, count: *mut usize) -> ffi::Status {
                unsafe { ffi::get_count::<__Model>(instance, "fmi3GetNumberOfEventIndicators", false, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(instance: __Instance, count: *mut usize) -> ffi::Status {
                unsafe { ffi::get_count::<__Model>(instance, "fmi3GetNumberOfContinuousStates", true, count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(instance: __Instance) -> ffi::Status {
                unsafe { ffi::plain::<__Model>(instance, "fmi3EnterStepMode", |i| i.enter_step_mode()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                instance: __Instance,
                _references: *const u32,
                count: usize,
                _orders: *const i32,
                _values: *mut f64,
                _value_count: usize,
            ) -> ffi::Status {
                unsafe { ffi::no_variables_of_type::<__Model>(instance, "fmi3GetOutputDerivatives", count) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                instance: __Instance,
                current: f64,
                step: f64,
                _no_set_state_prior: bool,
                event_handling_needed: *mut bool,
                terminate: *mut bool,
                early_return: *mut bool,
                last_successful_time: *mut f64,
            ) -> ffi::Status {
                unsafe {
                    ffi::do_step::<__Model>(
                        instance, current, step, event_handling_needed, terminate, early_return, last_successful_time,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                instance: __Instance,
                _clock: u32,
                _time: f64,
            ) -> ffi::Status {
                unsafe { ffi::unsupported::<__Model>(instance, "fmi3ActivateModelPartition") }
            }
        }
    };
}
