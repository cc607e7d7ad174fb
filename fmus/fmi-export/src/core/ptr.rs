//! The C API's pointers as references and slices: every null, misaligned or oversized pointer is
//! refused here (`None`), so that the FMI functions can answer it with fmi2Error.

use std::ffi::CStr;
use std::mem::{size_of, MaybeUninit};

/// Whether `n` values of `T` at `p` could be a Rust slice: non-null, aligned, at most isize::MAX
/// bytes.
fn fits<T>(p: *const T, n: usize) -> bool {
    !p.is_null()
        && p.is_aligned()
        && n.checked_mul(size_of::<T>())
            .is_some_and(|b| b <= isize::MAX as usize)
}

/// The `n` values at `p` (an input array of an FMI function); an empty slice for `n = 0`.
///
/// # Safety
/// If `p` is non-null it points to `n` initialized values of `T` that nothing writes during `'a`.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if !fits(p, n) {
        return None;
    }
    // SAFETY: `fits` checked non-null, alignment and size; the caller guarantees `n` initialized,
    // unaliased-for-writes values.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// The `n` places at `p` (an output array of an FMI function), possibly uninitialized.
///
/// # Safety
/// If `p` is non-null it points to `n` writable places for `T` that nothing else accesses during
/// `'a`.
pub unsafe fn slice_out<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [MaybeUninit<T>]> {
    if n == 0 {
        return Some(&mut []);
    }
    if !fits(p, n) {
        return None;
    }
    // SAFETY: `fits` checked non-null, alignment and size; `MaybeUninit` needs no initialized
    // values, and the caller guarantees exclusive access.
    Some(unsafe { std::slice::from_raw_parts_mut(p.cast::<MaybeUninit<T>>(), n) })
}

/// The one place at `p` (a scalar output of an FMI function), possibly uninitialized.
///
/// # Safety
/// As [`slice_out`] with `n = 1`.
pub unsafe fn out<'a, T>(p: *mut T) -> Option<&'a mut MaybeUninit<T>> {
    // SAFETY: the contract of `slice_out` with n = 1 is this function's.
    unsafe { slice_out(p, 1) }?.first_mut()
}

/// The initialized value at `p`, to read and overwrite (the `*FMUstate` arguments).
///
/// # Safety
/// If `p` is non-null it points to an initialized `T` that nothing else accesses during `'a`.
pub unsafe fn in_out<'a, T>(p: *mut T) -> Option<&'a mut T> {
    if !fits(p, 1) {
        return None;
    }
    // SAFETY: `fits` checked non-null and alignment; the caller guarantees an initialized value
    // and exclusive access.
    Some(unsafe { &mut *p })
}

/// A C string as UTF-8; `None` for null or invalid UTF-8.
///
/// # Safety
/// If `p` is non-null it points to a NUL-terminated string that stays unchanged during `'a`.
pub unsafe fn c_str<'a>(p: *const std::os::raw::c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null, and the caller guarantees a NUL-terminated string valid for `'a`.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}
