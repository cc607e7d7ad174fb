//! [`crate::export_fmu3!`]: the `#[no_mangle] extern "C"` FMI 3.0 functions of a cdylib, one
//! table row each: a call of the layer's function in [`crate::fmi3`]. [`crate::export_fmu!`] invokes it, so every
//! binary exports the functions of both versions (their names differ): the FMI 2.0 and the FMI
//! 3.0 FMU of a model ship the same binary.

/// Emit all FMI 3.0 functions of a cdylib for the model type `$m` (mandatory ones of every
/// interface type; those of Scheduled Execution and clocks answer fmi3Error, those of Model
/// Exchange work for a model with [`crate::FmuModel::MODEL_EXCHANGE`]).
#[macro_export]
macro_rules! export_fmu3 {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        #[deny(unsafe_op_in_unsafe_fn)]
        mod __fmi3_exports {
            use super::*;
            use std::os::raw::c_char;
            use $crate::fmi3 as a;
            use $crate::fmi3::ffi::*;
            use $crate::fmi3::machine as m;
            type M = $m;
            type I = fmi3Instance;
            type S = fmi3Status;
            type VR = *const fmi3ValueReference;

            // Each function below is called by the importer under its FMI 3.0 contract, which
            // is the contract of the layer's function it calls (the `fmi3` module's).

            $crate::__fmi3_none!(fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32");
            $crate::__fmi3_none!(fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8");
            $crate::__fmi3_none!(fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8");
            $crate::__fmi3_none!(fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16");
            $crate::__fmi3_none!(fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16");
            $crate::__fmi3_none!(fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32");
            $crate::__fmi3_none!(fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64");
            $crate::__fmi3_none!(fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64");
            $crate::__fmi3_none!(fmi3GetString, fmi3SetString, fmi3String, "String");

            // Functions of no state this FMU's instances reach (Scheduled Execution, clocks):
            // illegal call sequence, whatever the arguments.
            $crate::__fmi3_other! {
                fmi3EvaluateDiscreteStates();
                fmi3ActivateModelPartition(a1: fmi3ValueReference, a2: f64);
            }

            // Model Exchange (illegal call sequences on a co-simulation instance).
            $crate::__fmi_calls! {
                fmi3EnterContinuousTimeMode => enter_continuous_time_mode();
                fmi3UpdateDiscreteStates => update_discrete_states(a1: *mut bool, a2: *mut bool, a3: *mut bool, a4: *mut bool, a5: *mut bool, a6: *mut f64);
                fmi3CompletedIntegratorStep => completed_integrator_step(a1: fmi3Boolean, a2: *mut bool, a3: *mut bool);
                // Directional and adjoint derivatives (fmi3Error for a model without partials).
                fmi3GetDirectionalDerivative => get_directional_derivative(a1: VR, a2: usize, a3: VR, a4: usize, a5: *const f64, a6: usize, a7: *mut f64, a8: usize);
                fmi3GetAdjointDerivative => get_adjoint_derivative(a1: VR, a2: usize, a3: VR, a4: usize, a5: *const f64, a6: usize, a7: *mut f64, a8: usize);
                fmi3SetTime => set_time(a1: f64);
                fmi3SetContinuousStates => set_continuous_states(a1: *const f64, a2: usize);
                fmi3GetContinuousStateDerivatives => get_continuous_state_derivatives(a1: *mut f64, a2: usize);
                fmi3GetEventIndicators => get_event_indicators(a1: *mut f64, a2: usize);
                fmi3GetContinuousStates => get_continuous_states(a1: *mut f64, a2: usize);
                fmi3GetNominalsOfContinuousStates => get_nominals_of_continuous_states(a1: *mut f64, a2: usize);
                fmi3GetNumberOfEventIndicators => get_number_of_event_indicators(a1: *mut usize);
                fmi3GetNumberOfContinuousStates => get_number_of_continuous_states(a1: *mut usize);
            }

            // Functions this FMU does not provide, in the states the standard allows them.
            $crate::__fmi_unsupported! {
                fmi3GetBinary(a1: VR, a2: usize, a3: *mut usize, a4: *mut fmi3Binary, a5: usize) MASK_GET "the FMU has no Binary variables";
                fmi3SetBinary(a1: VR, a2: usize, a3: *const usize, a4: *const fmi3Binary, a5: usize) MASK_SET "the FMU has no Binary variables";
                fmi3GetClock(a1: VR, a2: usize, a3: *mut fmi3Clock) MASK_CLOCKS "the FMU has no clocks";
                fmi3SetClock(a1: VR, a2: usize, a3: *const fmi3Clock) MASK_CLOCKS "the FMU has no clocks";
                fmi3GetIntervalDecimal(a1: VR, a2: usize, a3: *mut f64, a4: *mut fmi3IntervalQualifier) MASK_CLOCKS "the FMU has no clocks";
                fmi3GetIntervalFraction(a1: VR, a2: usize, a3: *mut u64, a4: *mut u64, a5: *mut fmi3IntervalQualifier) MASK_CLOCKS "the FMU has no clocks";
                fmi3GetShiftDecimal(a1: VR, a2: usize, a3: *mut f64) MASK_CLOCKS "the FMU has no clocks";
                fmi3GetShiftFraction(a1: VR, a2: usize, a3: *mut u64, a4: *mut u64) MASK_CLOCKS "the FMU has no clocks";
                fmi3SetIntervalDecimal(a1: VR, a2: usize, a3: *const f64) MASK_CLOCKS "the FMU has no clocks";
                fmi3SetIntervalFraction(a1: VR, a2: usize, a3: *const u64, a4: *const u64) MASK_CLOCKS "the FMU has no clocks";
                fmi3SetShiftDecimal(a1: VR, a2: usize, a3: *const f64) MASK_CLOCKS "the FMU has no clocks";
                fmi3SetShiftFraction(a1: VR, a2: usize, a3: *const u64, a4: *const u64) MASK_CLOCKS "the FMU has no clocks";
                fmi3GetOutputDerivatives(a1: VR, a2: usize, a3: *const i32, a4: *mut f64, a5: usize) MASK_GET_OUTPUT_DERIVATIVES "maxOutputDerivativeOrder is 0";
            }

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                a::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean,
                logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
            ) -> I {
                // SAFETY: see above.
                unsafe { a::instantiate_model_exchange::<M>(name, token, res, visible, logging, env, log) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean,
                logging: fmi3Boolean, event_mode: fmi3Boolean, early: fmi3Boolean, req: VR,
                n_req: usize, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
                update: fmi3Callback,
            ) -> I {
                // SAFETY: see above.
                unsafe {
                    a::instantiate_co_simulation::<M>(
                        name, token, res, visible, logging, event_mode, early, req, n_req, env, log, update,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String, _token: fmi3String, _res: fmi3String, _visible: fmi3Boolean,
                logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
                _clock: fmi3Callback, _lock: fmi3Callback, _unlock: fmi3Callback,
            ) -> I {
                // SAFETY: see above.
                unsafe { a::instantiate_other::<M>("fmi3InstantiateScheduledExecution", name, logging, env, log) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: I) {
                // SAFETY: see above.
                unsafe { a::free_instance::<M>(c) }
            }
            $crate::__fmi_calls! {
                fmi3SetDebugLogging => set_debug_logging(on: fmi3Boolean, n: usize, cats: *const fmi3String);
                fmi3EnterInitializationMode => enter_initialization_mode(tol_def: fmi3Boolean, tol: f64, start: f64, stop_def: fmi3Boolean, stop: f64);
                fmi3ExitInitializationMode => exit_initialization_mode();
                fmi3EnterEventMode => enter_event_mode();
                fmi3Terminate => terminate();
                fmi3Reset => reset();
                fmi3EnterConfigurationMode => enter_configuration_mode();
                fmi3ExitConfigurationMode => exit_configuration_mode();
                fmi3GetFloat64 => get_float64(vr: VR, n: usize, v: *mut f64, nv: usize);
                fmi3GetInt32 => get_int32(vr: VR, n: usize, v: *mut i32, nv: usize);
                fmi3GetBoolean => get_boolean(vr: VR, n: usize, v: *mut fmi3Boolean, nv: usize);
                fmi3SetFloat64 => set_float64(vr: VR, n: usize, v: *const f64, nv: usize);
                fmi3SetInt32 => set_int32(vr: VR, n: usize, v: *const i32, nv: usize);
                fmi3SetBoolean => set_boolean(vr: VR, n: usize, v: *const fmi3Boolean, nv: usize);
                fmi3GetNumberOfVariableDependencies => get_number_of_variable_dependencies(vr: fmi3ValueReference, n: *mut usize);
                fmi3GetVariableDependencies => get_variable_dependencies(dep: fmi3ValueReference, ed: *mut usize, ind: *mut fmi3ValueReference, ei: *mut usize, kinds: *mut fmi3DependencyKind, n: usize);
                fmi3GetFMUState => get_fmu_state(s: *mut fmi3FMUState);
                fmi3SetFMUState => set_fmu_state(s: fmi3FMUState);
                fmi3FreeFMUState => free_fmu_state(s: *mut fmi3FMUState);
                fmi3SerializedFMUStateSize => serialized_fmu_state_size(s: fmi3FMUState, size: *mut usize);
                fmi3SerializeFMUState => serialize_fmu_state(s: fmi3FMUState, b: *mut fmi3Byte, size: usize);
                fmi3DeserializeFMUState => deserialize_fmu_state(b: *const fmi3Byte, size: usize, s: *mut fmi3FMUState);
                fmi3EnterStepMode => enter_step_mode();
                fmi3DoStep => do_step(t: f64, h: f64, no_prior: fmi3Boolean, ehn: *mut bool, term: *mut bool, early: *mut bool, last: *mut f64);
            }
        }
    };
}

/// [`export_fmu3!`]'s getters and setters of a type the FMU has no variables of. The names it
/// uses (`M`, `I`, `S`, `VR`, `a`, `m`) are those of the invoking module.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_none {
    ($get:ident, $set:ident, $t:ty, $name:literal) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: I, vr: VR, n: usize, _v: *mut $t, _nv: usize) -> S {
            // SAFETY: see `export_fmu3!`.
            unsafe { a::no_variables::<M>(c, stringify!($get), $name, m::MASK_GET, vr, n) }
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: I, vr: VR, n: usize, _v: *const $t, _nv: usize) -> S {
            // SAFETY: see `export_fmu3!`.
            unsafe { a::no_variables::<M>(c, stringify!($set), $name, m::MASK_SET, vr, n) }
        }
    };
}

/// [`export_fmu3!`]'s functions of states this FMU's instances never reach.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_other {
    ($($f:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $f(c: I, $($arg: $t),*) -> S {
            let _ = ($($arg,)*);
            // SAFETY: see `export_fmu3!`.
            unsafe { a::other_interface::<M>(c, stringify!($f)) }
        }
    )*};
}
