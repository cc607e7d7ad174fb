//! [`crate::export_fmu!`]: the `#[no_mangle] extern "C"` FMI 2.0 functions of a cdylib, each a
//! call of the layer's function of the same name in [`crate::api`].

/// Emit all FMI 2.0 functions of a cdylib for the model type `$m`: co-simulation, Model Exchange
/// ([`crate::export_fmu_me!`]) and the FMI 3.0 ones ([`crate::export_fmu3!`]).
///
/// ```ignore
/// fmi_export::export_fmu!(hill_fmus::contractile_element::ContractileElement);
/// ```
#[macro_export]
macro_rules! export_fmu {
    ($m:ty) => {
        $crate::export_fmu3!($m);
        $crate::export_fmu_me!($m);
        #[allow(non_snake_case, non_upper_case_globals, clippy::missing_safety_doc)]
        #[deny(unsafe_op_in_unsafe_fn)]
        mod __fmi2_exports {
            use super::*;
            use std::os::raw::{c_char, c_int, c_void};
            use $crate::ffi::*;
            type M = $m;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                $crate::api::types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                $crate::api::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging: fmi2Boolean,
            ) -> fmi2Component {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::instantiate::<M>(name, ty, guid, res, f, visible, logging) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_def: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_def: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe {
                    $crate::api::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::enter_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::exit_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::terminate::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::reset::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::set_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::set_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::set_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::set_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                u: *const fmi2ValueReference,
                nu: usize,
                z: *const fmi2ValueReference,
                nz: usize,
                dv: *const fmi2Real,
                dz: *mut fmi2Real,
            ) -> fmi2Status {
                let _ = (u, nu, z, nz, dv, dz);
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe {
                    $crate::api::unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        "providesDirectionalDerivative is false",
                        $crate::machine::MASK_GET_DIRECTIONAL_DERIVATIVE,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                order: *const fmi2Integer,
                v: *const fmi2Real,
            ) -> fmi2Status {
                let _ = (vr, n, order, v);
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe {
                    $crate::api::unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        "canInterpolateInputs is false",
                        $crate::machine::MASK_SET_REAL_INPUT_DERIVATIVES,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                order: *const fmi2Integer,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                let _ = (vr, n, order, v);
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe {
                    $crate::api::unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        "maxOutputDerivativeOrder is 0",
                        $crate::machine::MASK_GET_REAL_OUTPUT_DERIVATIVES,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::do_step::<M>(c, t, h, no_prior) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::cancel_step::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_real_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_integer_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_boolean_status::<M>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api::get_string_status::<M>(c, k, v) }
            }
            #[allow(dead_code)]
            fn _unused(_: *mut c_void, _: c_int) {}
        }
    };
}
