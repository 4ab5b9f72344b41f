//! Caller-provided storage, after smoltcp's `ManagedSlice`: a borrowed slice always, an owned
//! `Vec` only with the `alloc` feature. Storage never grows once handed over.

use core::ops::Deref;

/// A read-only slice that is either borrowed from the caller or (with `alloc`) owned.
#[derive(Debug, Clone)]
pub enum Slice<'a, T: 'a> {
    /// Storage the caller keeps alive.
    Borrowed(&'a [T]),
    /// Storage owned by the value (only with the `alloc` feature).
    #[cfg(feature = "alloc")]
    Owned(alloc::vec::Vec<T>),
}

impl<T> Deref for Slice<'_, T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        match self {
            Slice::Borrowed(s) => s,
            #[cfg(feature = "alloc")]
            Slice::Owned(v) => v,
        }
    }
}

impl<'a, T> From<&'a [T]> for Slice<'a, T> {
    fn from(s: &'a [T]) -> Self {
        Slice::Borrowed(s)
    }
}

impl<'a, T, const N: usize> From<&'a [T; N]> for Slice<'a, T> {
    fn from(s: &'a [T; N]) -> Self {
        Slice::Borrowed(s)
    }
}

#[cfg(feature = "alloc")]
impl<T> From<alloc::vec::Vec<T>> for Slice<'static, T> {
    fn from(v: alloc::vec::Vec<T>) -> Self {
        Slice::Owned(v)
    }
}
