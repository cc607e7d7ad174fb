//! The table macros both versions' export macros ([`crate::export_fmu!`],
//! [`crate::export_fmu3!`]) write their C functions with: one row per function. The names they
//! use (`M` the model, `I` the instance pointer type, `S` the status type, `a` the version's
//! module of functions, `m` its masks) are those of the invoking module.

/// One `#[no_mangle] extern "C"` function per row `fmiXxx => inner(args);`: a call of the
/// version's `a::inner::<M>(c, args)`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_calls {
    ($($f:ident => $inner:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $f(c: I, $($arg: $t),*) -> S {
            // SAFETY: the importer calls this function under its FMI contract, which is the
            // contract of the layer's function it calls.
            unsafe { a::$inner::<M>(c, $($arg),*) }
        }
    )*};
}

/// One `#[no_mangle] extern "C"` function per row `fmiXxx(args) MASK "why";`: a function this
/// FMU does not provide (error with the reason, in the states of `m::MASK`).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_unsupported {
    ($($f:ident ( $($arg:ident : $t:ty),* ) $mask:ident $why:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $f(c: I, $($arg: $t),*) -> S {
            let _ = ($($arg,)*);
            // SAFETY: the importer calls this function under its FMI contract, which is the
            // contract of the layer's function it calls.
            unsafe { a::unsupported::<M>(c, stringify!($f), $why, m::$mask) }
        }
    )*};
}
