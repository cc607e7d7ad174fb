//! fmi3GetXxx and fmi3SetXxx: Float64, Int32 and Boolean through the getters and setters FMI 2.0
//! uses ([`crate::core::values`]: the same lookup, set-time rules and messages), every other type
//! (the FMU has no variables of it) answered with fmi3Error naming the value reference.

use super::ffi::*;
use super::machine::*;
use super::xml::{indicator_of, time_vr};
use crate::core::instance::Instance;
use crate::core::model::FmuModel;
use crate::core::model_exchange::n_indicators;
use crate::core::ptr::slice;
use crate::core::values::{check_integer, check_real, get_in, set_in};
use crate::core::vars::{Ty, VarDef};

/// The variables are scalars: `nValues` must equal `nValueReferences`. Otherwise fmi3Error.
///
/// # Safety
/// `c` as for [`with3`].
unsafe fn scalars<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    mask: u32,
    nvr: usize,
    n_values: usize,
) -> Option<fmi3Status> {
    if nvr == n_values {
        return None;
    }
    let f = |inst: &mut Instance<M>| {
        inst.core.error(&format!(
            "{func}: nValues = {n_values} but nValueReferences = {nvr} (the FMU has only scalar variables)."
        ));
        fmi3Error
    };
    // SAFETY: `c` is passed on under this function's contract.
    Some(unsafe { with3::<M>(c, func, mask, f) })
}

/// The Float64 variables after the table's: `time` ([`time_vr`]) and the event indicators
/// ([`super::xml::indicator_vr`], the values fmi3GetEventIndicators gives).
fn extra_float64<M: FmuModel>(inst: &Instance<M>, vr: u32) -> Option<f64> {
    if vr == time_vr::<M>() {
        return Some(inst.run.time);
    }
    let i = indicator_of::<M>(vr)?;
    let mut z = vec![0.0; n_indicators::<M>()];
    let run = &inst.run;
    run.model.me_event_indicators(&run.values, run.time, &mut z);
    z.get(i).copied()
}

fn check_boolean(_: &VarDef, x: u8) -> Result<(), String> {
    if x == fmi3False || x == fmi3True {
        Ok(())
    } else {
        Err("is neither fmi3True (1) nor fmi3False (0)".into())
    }
}

/// The getter and setter of each type the FMU has variables of: the bodies of
/// [`crate::core::values`] after the [`scalars`] check, with FMI 3.0's names and masks. A row:
/// getter, setter, C type, the type tag, the field of [`crate::Values`], the conversions from
/// and to the stored value, the set-time check, and the getter's extra values.
macro_rules! typed {
    ($($get:ident $gname:literal, $set:ident $sname:literal: $t:ty = $ty:expr, $field:ident,
       $to_c:expr, $from_c:expr, $check:expr, $extra:expr;)*) => {$(
        #[doc = concat!($gname, ".")]
        pub unsafe fn $get<M: FmuModel>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            v: *mut $t,
            n_values: usize,
        ) -> fmi3Status {
            let read = |inst: &Instance<M>, i: usize| ($to_c)(inst.run.values.$field[i]);
            // SAFETY: the arguments are passed on under this function's contract (the module's).
            unsafe {
                if let Some(s) = scalars::<M>(c, $gname, MASK_GET, nvr, n_values) {
                    return s;
                }
                get_in::<M, $t>(&V3, MASK_GET, c, $gname, $ty, vr, nvr, v, read, $extra)
            }
        }

        #[doc = concat!($sname, ".")]
        pub unsafe fn $set<M: FmuModel>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            v: *const $t,
            n_values: usize,
        ) -> fmi3Status {
            let store =
                |inst: &mut Instance<M>, i: usize, x: $t| inst.run.values.$field[i] = ($from_c)(x);
            // SAFETY: the arguments are passed on under this function's contract (the module's).
            unsafe {
                if let Some(s) = scalars::<M>(c, $sname, MASK_SET, nvr, n_values) {
                    return s;
                }
                set_in::<M, $t>(&V3, MASK_SET, c, $sname, $ty, vr, nvr, v, $check, store)
            }
        }
    )*};
}

typed! {
    get_float64 "fmi3GetFloat64", set_float64 "fmi3SetFloat64": f64 = Ty::Real, real,
        |x: f64| x, |x: f64| x, check_real, extra_float64::<M>;
    get_int32 "fmi3GetInt32", set_int32 "fmi3SetInt32": i32 = Ty::Integer, integer,
        |x: i32| x, |x: i32| x, check_integer, |_: &Instance<M>, _: u32| None;
    get_boolean "fmi3GetBoolean", set_boolean "fmi3SetBoolean": u8 = Ty::Boolean, boolean,
        u8::from, |x: u8| x != 0, check_boolean, |_: &Instance<M>, _: u32| None;
}

/// A getter or setter of a type the FMU has no variables of (`ty` as FMI 3.0 names it): with
/// value references, fmi3Error naming the first and what it is; with none, fmi3OK.
///
/// # Safety
/// `vr` is null or an array of `nvr` value references, `c` as for [`with3`].
pub unsafe fn no_variables<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    ty: &str,
    mask: u32,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    let f = |inst: &mut Instance<M>| {
        if nvr == 0 {
            return fmi3OK;
        }
        // SAFETY: by the contract, `vr` is null or an array of `nvr` value references.
        let Some(&r) = unsafe { slice(vr, nvr) }.and_then(<[_]>::first) else {
            inst.core.error(&format!(
                "{func}: valueReferences is null with nValueReferences = {nvr}."
            ));
            return fmi3Error;
        };
        let what = match M::VARIABLES.get(r as usize) {
            Some(d) => format!(
                "value reference {r} is {}, a {} variable, not a {ty} one",
                d.name,
                (V3.type_name)(d.kind.ty())
            ),
            None => format!("unknown value reference {r}"),
        };
        inst.core.error(&format!(
            "{func}: {what} ({} has no {ty} variables).",
            M::MODEL_IDENTIFIER
        ));
        fmi3Error
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with3::<M>(c, func, mask, f) }
}
