//! [`crate::export_fmu!`]: the `#[no_mangle] extern "C"` FMI 2.0 functions of a cdylib
//! (co-simulation and Model Exchange), one table row each: a call of the layer's function of
//! [`crate::fmi2`].

/// Emit all C functions of a cdylib for the model type `$m`: those of FMI 2.0 (co-simulation
/// and Model Exchange) and those of FMI 3.0 ([`crate::export_fmu3!`]; the names differ, so the
/// FMI 2.0 and the FMI 3.0 FMU of a model ship the same binary). A co-simulation-only FMU
/// refuses fmi2ModelExchange at fmi2Instantiate, so its Model Exchange functions only ever
/// answer "illegal call sequence".
///
/// ```ignore
/// fmi_export::export_fmu!(hill_fmus::contractile_element::ContractileElement);
/// ```
#[macro_export]
macro_rules! export_fmu {
    ($m:ty) => {
        $crate::export_fmu3!($m);
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        #[deny(unsafe_op_in_unsafe_fn)]
        mod __fmi2_exports {
            use super::*;
            use std::os::raw::c_char;
            use $crate::fmi2 as a;
            use $crate::fmi2::ffi::*;
            use $crate::fmi2::machine as m;
            type M = $m;
            type I = fmi2Component;
            type S = fmi2Status;
            type VR = *const fmi2ValueReference;

            // Each function below is called by the importer under its FMI 2.0 contract, which
            // is the contract of the layer's function it calls (the `fmi2` module's).

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                a::types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                a::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String,
                f: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging: fmi2Boolean,
            ) -> I {
                // SAFETY: see above.
                unsafe { a::instantiate::<M>(name, ty, guid, res, f, visible, logging) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: I) {
                // SAFETY: see above.
                unsafe { a::free_instance::<M>(c) }
            }

            $crate::__fmi_calls! {
                fmi2SetDebugLogging => set_debug_logging(on: fmi2Boolean, n: usize, cats: *const fmi2String);
                fmi2SetupExperiment => setup_experiment(tol_def: fmi2Boolean, tol: fmi2Real, start: fmi2Real, stop_def: fmi2Boolean, stop: fmi2Real);
                fmi2EnterInitializationMode => enter_initialization_mode();
                fmi2ExitInitializationMode => exit_initialization_mode();
                fmi2Terminate => terminate();
                fmi2Reset => reset();
                fmi2GetReal => get_real(vr: VR, n: usize, v: *mut fmi2Real);
                fmi2GetInteger => get_integer(vr: VR, n: usize, v: *mut fmi2Integer);
                fmi2GetBoolean => get_boolean(vr: VR, n: usize, v: *mut fmi2Boolean);
                fmi2GetString => get_string(vr: VR, n: usize, v: *mut fmi2String);
                fmi2SetReal => set_real(vr: VR, n: usize, v: *const fmi2Real);
                fmi2SetInteger => set_integer(vr: VR, n: usize, v: *const fmi2Integer);
                fmi2SetBoolean => set_boolean(vr: VR, n: usize, v: *const fmi2Boolean);
                fmi2SetString => set_string(vr: VR, n: usize, v: *const fmi2String);
                fmi2GetFMUstate => get_fmu_state(s: *mut fmi2FMUstate);
                fmi2SetFMUstate => set_fmu_state(s: fmi2FMUstate);
                fmi2FreeFMUstate => free_fmu_state(s: *mut fmi2FMUstate);
                fmi2SerializedFMUstateSize => serialized_fmu_state_size(s: fmi2FMUstate, size: *mut usize);
                fmi2SerializeFMUstate => serialize_fmu_state(s: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize);
                fmi2DeSerializeFMUstate => deserialize_fmu_state(bytes: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate);
                // Co-simulation.
                fmi2DoStep => do_step(t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean);
                fmi2CancelStep => cancel_step();
                fmi2GetStatus => get_status(k: fmi2StatusKind, v: *mut fmi2Status);
                fmi2GetRealStatus => get_real_status(k: fmi2StatusKind, v: *mut fmi2Real);
                fmi2GetIntegerStatus => get_integer_status(k: fmi2StatusKind, v: *mut fmi2Integer);
                fmi2GetBooleanStatus => get_boolean_status(k: fmi2StatusKind, v: *mut fmi2Boolean);
                fmi2GetStringStatus => get_string_status(k: fmi2StatusKind, v: *mut fmi2String);
                // Model Exchange (illegal call sequences on a co-simulation instance).
                fmi2EnterEventMode => enter_event_mode();
                fmi2NewDiscreteStates => new_discrete_states(info: *mut fmi2EventInfo);
                fmi2EnterContinuousTimeMode => enter_continuous_time_mode();
                fmi2CompletedIntegratorStep => completed_integrator_step(no_set_prior: fmi2Boolean, enter: *mut fmi2Boolean, term: *mut fmi2Boolean);
                fmi2SetTime => set_time(t: fmi2Real);
                fmi2SetContinuousStates => set_continuous_states(x: *const fmi2Real, nx: usize);
                fmi2GetDerivatives => get_derivatives(dx: *mut fmi2Real, nx: usize);
                fmi2GetEventIndicators => get_event_indicators(z: *mut fmi2Real, ni: usize);
                fmi2GetContinuousStates => get_continuous_states(x: *mut fmi2Real, nx: usize);
                fmi2GetNominalsOfContinuousStates => get_nominals_of_continuous_states(x: *mut fmi2Real, nx: usize);
                // Directional derivatives (fmi2Error for a model without partials).
                fmi2GetDirectionalDerivative => get_directional_derivative(z: VR, nz: usize, u: VR, nu: usize, dv: *const fmi2Real, dz: *mut fmi2Real);
            }

            // Functions this FMU does not provide, in the states the standard allows them.
            $crate::__fmi_unsupported! {
                fmi2SetRealInputDerivatives(vr: VR, n: usize, order: *const fmi2Integer, v: *const fmi2Real) MASK_SET_REAL_INPUT_DERIVATIVES "canInterpolateInputs is false";
                fmi2GetRealOutputDerivatives(vr: VR, n: usize, order: *const fmi2Integer, v: *mut fmi2Real) MASK_GET_REAL_OUTPUT_DERIVATIVES "maxOutputDerivativeOrder is 0";
            }
        }
    };
}
