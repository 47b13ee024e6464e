//! Allocations sized by user input — a scene's size, a run's length, a path's waypoints —
//! made fallibly.
//!
//! Rust aborts the process when the allocator refuses a request. Inside a Python
//! interpreter that is a crash where numpy would raise `MemoryError`, so every buffer whose
//! size a caller chooses goes through [`try_filled`] or [`try_with_capacity`], and a refusal
//! becomes an [`OutOfMemory`] error naming the buffer and its size. Buffers of a fixed,
//! small size (three-vectors, a robot's handful of links) allocate the ordinary way.

use std::collections::TryReserveError;

/// An allocation that the allocator refused (or whose size does not fit in memory at all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cannot allocate {what}: {} needed", human_bytes(*bytes))]
pub struct OutOfMemory {
    /// What the buffer was for (`"trajectory record"`, `"distance pairs"`, ...).
    pub what: &'static str,
    /// The size asked for, in bytes (`u128`: the product of two user sizes may not fit a
    /// `usize`).
    pub bytes: u128,
}

/// `bytes` for a message: `"3.0 GiB (3221225472 bytes)"`.
pub fn human_bytes(bytes: u128) -> String {
    let b = bytes as f64;
    let unit = |k: i32| b / 1024f64.powi(k);
    let (value, name) = if b >= 1024f64.powi(4) {
        (unit(4), "TiB")
    } else if b >= 1024f64.powi(3) {
        (unit(3), "GiB")
    } else if b >= 1024f64.powi(2) {
        (unit(2), "MiB")
    } else {
        return format!("{bytes} bytes");
    };
    format!("{value:.1} {name} ({bytes} bytes)")
}

/// The size in bytes of `len` values of `T`, without overflow.
pub fn bytes_of<T>(len: u128) -> u128 {
    len.saturating_mul(std::mem::size_of::<T>() as u128)
}

fn refused<T>(len: usize, what: &'static str) -> impl FnOnce(TryReserveError) -> OutOfMemory {
    move |_| OutOfMemory {
        what,
        bytes: bytes_of::<T>(len as u128),
    }
}

/// An empty vector with room for `len` values, or [`OutOfMemory`].
pub fn try_with_capacity<T>(len: usize, what: &'static str) -> Result<Vec<T>, OutOfMemory> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(refused::<T>(len, what))?;
    Ok(v)
}

/// `len` copies of `value`, or [`OutOfMemory`].
pub fn try_filled<T: Clone>(
    len: usize,
    value: T,
    what: &'static str,
) -> Result<Vec<T>, OutOfMemory> {
    let mut v = try_with_capacity(len, what)?;
    v.resize(len, value);
    Ok(v)
}

/// `a · b` as a length, or [`OutOfMemory`] for `T`-sized elements if the product overflows.
pub fn try_product<T>(a: usize, b: usize, what: &'static str) -> Result<usize, OutOfMemory> {
    a.checked_mul(b).ok_or(OutOfMemory {
        what,
        bytes: bytes_of::<T>(a as u128 * b as u128),
    })
}

/// A copy of `values`, or [`OutOfMemory`].
pub fn try_copy<T: Clone>(values: &[T], what: &'static str) -> Result<Vec<T>, OutOfMemory> {
    let mut v = try_with_capacity(values.len(), what)?;
    v.extend_from_slice(values);
    Ok(v)
}
