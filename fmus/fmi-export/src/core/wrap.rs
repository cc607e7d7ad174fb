//! [`thin`]: the thin per-version wrappers of the core's bodies, one row each.

/// One thin wrapper per row: `pub unsafe fn $name<M: FmuModel>(c, args...) -> fmiStatus` that
/// calls the core's body `$body::<M>(&$kit, [extra arguments,] c, args...)`. The invoking module
/// has `FmuModel`, the body and the kit in scope; `$c` is the version's instance pointer type.
/// The extra arguments in `[...]` may name `M` (the identity of an FMU state:
/// `[super::xml::guid::<M>]`).
macro_rules! thin {
    ($kit:expr, $c:ty, $status:ty; $(
        $(#[$doc:meta])*
        $name:ident => $body:ident [$($pre:expr),*] ( $($arg:ident : $t:ty),* );
    )*) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// The contract of the FMI function of this name (the module's).
        pub unsafe fn $name<M: FmuModel>(c: $c, $($arg: $t),*) -> $status {
            // SAFETY: the arguments are passed on under this function's contract (the module's).
            unsafe { $body::<M>(&$kit, $($pre,)* c, $($arg),*) }
        }
    )*};
}
pub(crate) use thin;
