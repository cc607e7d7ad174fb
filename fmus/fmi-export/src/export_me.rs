//! [`crate::export_fmu_me!`]: the `#[no_mangle] extern "C"` FMI 2.0 Model Exchange functions of a
//! cdylib, each a call of the layer's function of the same name in [`crate::api_me`]. Part of
//! [`crate::export_fmu!`]: every binary has them; a co-simulation-only FMU refuses
//! fmi2ModelExchange at fmi2Instantiate, so they only ever answer "illegal call sequence" there.

/// Emit the FMI 2.0 Model Exchange functions of a cdylib for the model type `$m`.
#[macro_export]
macro_rules! export_fmu_me {
    ($m:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[deny(unsafe_op_in_unsafe_fn)]
        mod __fmi2_me_exports {
            use super::*;
            use $crate::ffi::*;
            type M = $m;

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer calls this function under its FMI 2.0 contract, which is
                // the contract of the layer's function of the same name.
                unsafe { $crate::api_me::enter_event_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::new_discrete_states::<M>(c, info) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::enter_continuous_time_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_set_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate_simulation: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe {
                    $crate::api_me::completed_integrator_step::<M>(
                        c,
                        no_set_prior,
                        enter_event_mode,
                        terminate_simulation,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::set_time::<M>(c, t) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::set_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::get_derivatives::<M>(c, dx, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::get_event_indicators::<M>(c, z, ni) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::get_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                // SAFETY: as above.
                unsafe { $crate::api_me::get_nominals_of_continuous_states::<M>(c, x, nx) }
            }
        }
    };
}
