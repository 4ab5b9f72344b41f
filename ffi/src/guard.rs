//! The one guard every export goes through: handle validation (a registry of live handles),
//! NULL and length checks on raw pointers, and the panic boundary.
//!
//! - **Handles** are boxes whose addresses are kept in a registry with their type, so a NULL,
//!   freed, foreign or wrongly typed pointer is a status ([`mgp_status::ErrInvalidHandle`]),
//!   never a dereference. (An address reused by a new handle of the same type is that handle.)
//! - **Panics** are caught by `catch_unwind`; the call returns [`mgp_status::ErrPanic`] and the
//!   handles involved are poisoned: later calls on them return [`mgp_status::ErrPoisoned`],
//!   since their state may be half-updated.
//! - **Error details** go to the handle's last-error message when the call had a valid handle,
//!   else to the calling thread's (read with `mgp_last_error_message(NULL, ...)`).
//! - **Raw memory** is touched only by the helpers at the end of this file, each checking NULL,
//!   alignment and length before it builds a reference.

use crate::status::mgp_status;
// Renamed: cbindgen takes any `String` for std's (and fails on the generic one).
use core::ffi::{CStr, c_char, c_void};
use heapless::String as FixedString;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;

/// The longest error detail kept (bytes); longer ones are truncated at a character boundary.
pub(crate) const MESSAGE_CAPACITY: usize = 256;

/// An error detail in fixed storage: reporting an error never allocates (the fixed-memory
/// planner will rely on that).
pub(crate) type Message = FixedString<MESSAGE_CAPACITY>;

/// Writes into a [`Message`], dropping what does not fit.
struct Truncating<'a>(&'a mut Message);

impl core::fmt::Write for Truncating<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for c in s.chars() {
            if self.0.push(c).is_err() {
                break;
            }
        }
        Ok(())
    }
}

fn message(text: impl core::fmt::Display) -> Message {
    use core::fmt::Write;
    let mut m = Message::new();
    // `Truncating` never fails; a failing `Display` impl only shortens the message.
    let _ = write!(Truncating(&mut m), "{text}");
    m
}

/// A failed call: its status and a human-readable detail.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Error {
    pub status: mgp_status,
    pub message: Message,
}

impl Error {
    /// An error with the detail `text` (a `&str`, or `format_args!(...)` to avoid allocating).
    pub fn new(status: mgp_status, text: impl core::fmt::Display) -> Error {
        Error {
            status,
            message: message(text),
        }
    }
}

pub(crate) type Res<T = ()> = Result<T, Error>;

/// The kinds of handle (the registry's type tag).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Robot,
    Scene,
    Planner,
    Mtp,
    SceneFile,
}

/// State every handle carries: poisoning and the last error message.
#[derive(Debug, Default)]
pub(crate) struct Header {
    poisoned: bool,
    last_error: Message,
    /// Bumped by every change a planner must notice (robot base/tool, scene obstacles): a
    /// multi-goal problem refuses to run on a robot or scene changed since it was created.
    pub(crate) generation: u64,
}

/// A type that lives behind an opaque handle.
pub(crate) trait Handle {
    const KIND: Kind;
    fn header(&mut self) -> &mut Header;
}

/// Live handles: address → type. A `Mutex` (not a lock-free set) because the critical sections
/// are a map lookup; separate handles stay independent apart from this lookup.
static REGISTRY: Mutex<BTreeMap<usize, Kind>> = Mutex::new(BTreeMap::new());

thread_local! {
    static THREAD_ERROR: RefCell<Message> = const { RefCell::new(Message::new()) };
}

fn registry() -> std::sync::MutexGuard<'static, BTreeMap<usize, Kind>> {
    // A panic while the lock is held cannot leave the map inconsistent (single insert/remove).
    REGISTRY.lock().unwrap_or_else(|e| e.into_inner())
}

fn is_live(addr: usize, kind: Kind) -> bool {
    registry().get(&addr) == Some(&kind)
}

fn set_thread_error(m: &Message) {
    THREAD_ERROR.with(|e| e.borrow_mut().clone_from(m));
}

/// Moves `value` to the heap and registers it; the pointer is the C handle.
pub(crate) fn register<T: Handle>(value: T) -> *mut T {
    let p = Box::into_raw(Box::new(value));
    registry().insert(p as usize, T::KIND);
    p
}

/// Registers a handle the caller has already placed at `p` (caller-provided memory). The
/// registry's map may allocate here, never on later lookups.
///
/// # Safety
/// `p` must point to a live, initialized `T` that stays valid until [`release_with`] removes it.
pub(crate) unsafe fn register_in_place<T: Handle>(p: *mut T) {
    registry().insert(p as usize, T::KIND);
}

/// Unregisters and drops the handle `p`; NULL, unknown and already freed pointers are ignored.
pub(crate) fn release<T: Handle>(p: *mut T) {
    release_with(p, |p| {
        // SAFETY: `p` was in the registry with type `T`, registered by `register::<T>` (every
        // type released with `release` is registered only there), so it came from
        // `Box::into_raw` and has not been freed (it left the registry once, just now).
        drop(unsafe { Box::from_raw(p) })
    })
}

/// Unregisters the handle `p` and passes it to `destroy` (which frees it); NULL, unknown and
/// already freed pointers are ignored.
pub(crate) fn release_with<T: Handle>(p: *mut T, destroy: impl FnOnce(*mut T)) {
    if p.is_null() {
        return;
    }
    let removed = {
        let mut r = registry();
        match r.get(&(p as usize)) {
            Some(k) if *k == T::KIND => r.remove(&(p as usize)).is_some(),
            _ => false,
        }
    };
    if removed {
        // A panicking destructor must not unwind into C.
        let _ = catch_unwind(AssertUnwindSafe(move || destroy(p)));
    }
}

/// Resolves `p` to a live, unpoisoned handle of type `T` (errors name `what`).
pub(crate) fn resolve<'a, T: Handle>(p: *mut T, what: &str) -> Res<&'a mut T> {
    if p.is_null() {
        return Err(Error::new(
            mgp_status::ErrNullArgument,
            format_args!("{what} is NULL"),
        ));
    }
    if !is_live(p as usize, T::KIND) {
        return Err(Error::new(
            mgp_status::ErrInvalidHandle,
            format_args!("{what} is not a live handle of this type (freed or never created)"),
        ));
    }
    // SAFETY: the registry holds `p` with type `T`: it points to a live `Box<T>` allocation.
    // The documented threading rule (one handle used by one thread at a time) makes this the
    // only reference for the duration of the call.
    let h = unsafe { &mut *p };
    if h.header().poisoned {
        return Err(Error::new(
            mgp_status::ErrPoisoned,
            format_args!("{what} is poisoned by an earlier internal panic; free it"),
        ));
    }
    Ok(h)
}

fn panic_error(payload: &(dyn std::any::Any + Send)) -> Error {
    let detail = payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("");
    Error::new(
        mgp_status::ErrPanic,
        format_args!("internal panic: {detail}"),
    )
}

fn status_of(r: Res) -> (mgp_status, Option<Message>) {
    match r {
        Ok(()) => (mgp_status::Ok, None),
        Err(e) => (e.status, Some(e.message)),
    }
}

/// Runs `f` behind the panic boundary for a call without a handle (constructors, free
/// functions); details go to the thread's last error.
pub(crate) fn call(f: impl FnOnce() -> Res) -> mgp_status {
    let r = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(panic_error(&*p)),
    };
    let (status, msg) = status_of(r);
    if let Some(m) = msg {
        set_thread_error(&m);
    }
    status
}

/// Runs `f` on the handle `p` behind the panic boundary; a panic poisons the handle.
pub(crate) fn with<T: Handle>(p: *mut T, what: &str, f: impl FnOnce(&mut T) -> Res) -> mgp_status {
    let h = match resolve(p, what) {
        Ok(h) => h,
        Err(e) => {
            set_thread_error(&e.message);
            return e.status;
        }
    };
    let r = match catch_unwind(AssertUnwindSafe(|| f(&mut *h))) {
        Ok(r) => r,
        Err(payload) => {
            h.header().poisoned = true;
            Err(panic_error(&*payload))
        }
    };
    let (status, msg) = status_of(r);
    if let Some(m) = msg {
        h.header().last_error = m;
    }
    status
}

/// Runs `f` on two handles of different types; errors go to the first, a panic poisons both.
pub(crate) fn with2<A: Handle, B: Handle>(
    a: *mut A,
    what_a: &str,
    b: *mut B,
    what_b: &str,
    f: impl FnOnce(&mut A, &mut B) -> Res,
) -> mgp_status {
    // Distinct types are distinct allocations, so the two references never alias.
    debug_assert!(A::KIND != B::KIND);
    let ha = match resolve(a, what_a) {
        Ok(h) => h,
        Err(e) => {
            set_thread_error(&e.message);
            return e.status;
        }
    };
    let hb = match resolve(b, what_b) {
        Ok(h) => h,
        Err(e) => {
            ha.header().last_error = e.message;
            return e.status;
        }
    };
    let r = match catch_unwind(AssertUnwindSafe(|| f(&mut *ha, &mut *hb))) {
        Ok(r) => r,
        Err(payload) => {
            ha.header().poisoned = true;
            hb.header().poisoned = true;
            Err(panic_error(&*payload))
        }
    };
    let (status, msg) = status_of(r);
    if let Some(m) = msg {
        ha.header().last_error = m;
    }
    status
}

/// The detail of the most recent failed call on `handle` (a robot, scene, planner, multi-goal
/// or scene-file handle), or, for
/// `handle == NULL`, of the most recent failed call on this thread that had no valid handle
/// (constructors, `mgp_distance_shapes`, calls given an invalid handle). Writes the message and
/// its NUL terminator to `buf` (`len` bytes); `*needed` (if `needed` is not NULL) receives the
/// bytes needed, including the NUL. An empty string when there was no failure. Works on
/// poisoned handles.
///
/// Errors: `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (nothing written to `buf`),
/// `MGP_STATUS_ERR_NULL_ARGUMENT` (`buf` NULL with `len > 0`), `MGP_STATUS_ERR_INVALID_HANDLE`.
///
/// # Safety
/// `buf` must be valid for `len` bytes; `handle` NULL or any pointer (it is looked up, not
/// dereferenced unless it is a live handle).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mgp_last_error_message(
    handle: *const c_void,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> mgp_status {
    let r = catch_unwind(AssertUnwindSafe(|| -> Res {
        let message = if handle.is_null() {
            THREAD_ERROR.with(|e| e.borrow().clone())
        } else {
            let kind = registry().get(&(handle as usize)).copied();
            match kind {
                Some(Kind::Robot) => {
                    // SAFETY: registered as a robot handle, so a live `Box<RobotHandle>`.
                    let h = unsafe { &mut *(handle as *mut crate::robot::RobotHandle) };
                    h.header().last_error.clone()
                }
                Some(Kind::Scene) => {
                    // SAFETY: registered as a scene handle, so a live `Box<SceneHandle>`.
                    let h = unsafe { &mut *(handle as *mut crate::scene::SceneHandle) };
                    h.header().last_error.clone()
                }
                Some(Kind::Planner) => {
                    // SAFETY: registered as a planner handle, so a live `PlannerHandle` (boxed
                    // or in the caller's memory).
                    let h = unsafe { &mut *(handle as *mut crate::planner::PlannerHandle) };
                    h.header().last_error.clone()
                }
                Some(Kind::Mtp) => {
                    // SAFETY: registered as a multi-goal handle, so a live `MtpHandle` (heap
                    // block or caller memory).
                    let h = unsafe { &mut *(handle as *mut crate::multi_goal::MtpHandle) };
                    h.header().last_error.clone()
                }
                Some(Kind::SceneFile) => {
                    // SAFETY: registered as a scene-file handle, so a live `Box<FileHandle>`.
                    let h = unsafe { &mut *(handle as *mut crate::scene_file::FileHandle) };
                    h.header().last_error.clone()
                }
                None => {
                    return Err(Error::new(
                        mgp_status::ErrInvalidHandle,
                        "not a live handle",
                    ));
                }
            }
        };
        // SAFETY: forwarded caller contract: `buf` valid for `len` bytes, `needed` NULL or valid.
        unsafe { write_str(&message, buf, len, needed) }
    }));
    match r {
        Ok(Ok(())) => mgp_status::Ok,
        Ok(Err(e)) => e.status,
        Err(_) => mgp_status::ErrPanic,
    }
}

// ------------------------------------------------------------------------------------------
// Raw memory helpers: the only places caller pointers become references.

fn check_ptr<T>(p: *const T, what: &str) -> Res {
    if p.is_null() {
        return Err(Error::new(
            mgp_status::ErrNullArgument,
            format_args!("{what} is NULL"),
        ));
    }
    if !p.is_aligned() {
        return Err(Error::new(
            mgp_status::ErrInvalidArgument,
            format_args!("{what} is not aligned for its type"),
        ));
    }
    Ok(())
}

fn check_len<T>(len: usize, what: &str) -> Res {
    // `slice::from_raw_parts` requires len · size ≤ isize::MAX.
    if len
        .checked_mul(size_of::<T>().max(1))
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(Error::new(
            mgp_status::ErrInvalidArgument,
            format_args!("{what}: length {len} is not a possible buffer length"),
        ));
    }
    Ok(())
}

/// Copies the value `*p`.
///
/// # Safety
/// `p` must be NULL or point to a readable, initialized `T`.
pub(crate) unsafe fn read<T: Copy>(p: *const T, what: &str) -> Res<T> {
    check_ptr(p, what)?;
    // SAFETY: non-NULL and aligned (checked); readable by the caller's contract.
    Ok(unsafe { p.read() })
}

/// The caller's array `p[0..len]`; `(NULL, 0)` is the empty slice.
///
/// # Safety
/// `p` must be NULL or valid for reading `len` initialized values of `T` for the returned
/// lifetime, and not be written during it.
pub(crate) unsafe fn slice<'a, T>(p: *const T, len: usize, what: &str) -> Res<&'a [T]> {
    if len == 0 {
        return Ok(&[]);
    }
    check_ptr(p, what)?;
    check_len::<T>(len, what)?;
    // SAFETY: non-NULL, aligned, length bounded (checked); valid for `len` values by contract.
    Ok(unsafe { core::slice::from_raw_parts(p, len) })
}

/// The caller's output array `p[0..len]`; `(NULL, 0)` is the empty slice.
///
/// # Safety
/// `p` must be NULL or valid for writing `len` values of `T`, not aliased by any input.
pub(crate) unsafe fn slice_mut<'a, T: Copy>(p: *mut T, len: usize, what: &str) -> Res<&'a mut [T]> {
    if len == 0 {
        return Ok(&mut []);
    }
    check_ptr(p, what)?;
    check_len::<T>(len, what)?;
    // SAFETY: non-NULL, aligned, length bounded (checked); writable by contract. `T: Copy`
    // (plain numbers and `repr(C)` structs of them), so any bit pattern the caller left there
    // is only overwritten, never read as a Rust value with invariants.
    Ok(unsafe { core::slice::from_raw_parts_mut(p, len) })
}

/// The caller's NUL-terminated UTF-8 string.
///
/// # Safety
/// `p` must be NULL or point to a NUL-terminated string that lives for the returned lifetime.
pub(crate) unsafe fn str<'a>(p: *const c_char, what: &str) -> Res<&'a str> {
    check_ptr(p, what)?;
    // SAFETY: non-NULL; NUL-terminated by contract.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str().map_err(|_| {
        Error::new(
            mgp_status::ErrInvalidArgument,
            format_args!("{what} is not UTF-8"),
        )
    })
}

/// Checks that an output pointer is usable, before any work is done.
pub(crate) fn check_out<T>(p: *mut T, what: &str) -> Res {
    check_ptr(p as *const T, what)
}

/// Writes `v` to the output `*p` (checked with [`check_out`]).
///
/// # Safety
/// `p` must be NULL or valid for writing a `T`.
pub(crate) unsafe fn write<T>(p: *mut T, v: T, what: &str) -> Res {
    check_out(p, what)?;
    // SAFETY: non-NULL and aligned (checked), writable by contract; `write` does not drop the
    // old (possibly uninitialized) value.
    unsafe { p.write(v) };
    Ok(())
}

/// Writes `*needed = n` when `needed` is not NULL.
///
/// # Safety
/// `needed` must be NULL or valid for writing a `usize`.
pub(crate) unsafe fn write_needed(needed: *mut usize, n: usize) -> Res {
    if needed.is_null() {
        return Ok(());
    }
    // SAFETY: forwarded contract.
    unsafe { write(needed, n, "needed") }
}

/// Copies `items` to the caller's buffer `(buf, len)`, reporting the count through `needed`
/// (always, when `needed` is not NULL); too small a buffer is `ErrBufferTooSmall` and nothing
/// is written to it.
///
/// # Safety
/// `buf` NULL or valid for writing `len` values; `needed` NULL or valid for a `usize`.
pub(crate) unsafe fn write_items<T: Copy>(
    items: &[T],
    buf: *mut T,
    len: usize,
    needed: *mut usize,
    what: &str,
) -> Res {
    // SAFETY: forwarded contract.
    let out = unsafe { slice_mut(buf, len, what)? };
    // SAFETY: forwarded contract.
    unsafe { write_needed(needed, items.len())? };
    if len < items.len() {
        return Err(Error::new(
            mgp_status::ErrBufferTooSmall,
            format_args!(
                "{what}: {} entries needed, the buffer has {len}",
                items.len()
            ),
        ));
    }
    out[..items.len()].copy_from_slice(items);
    Ok(())
}

/// Copies `s` and a NUL terminator to `(buf, len)` (see [`write_items`]).
///
/// # Safety
/// As [`write_items`].
/// Copies without allocating (error messages are reported on the no-malloc paths too).
pub(crate) unsafe fn write_str(s: &str, buf: *mut c_char, len: usize, needed: *mut usize) -> Res {
    let n = s.len() + 1;
    // SAFETY: forwarded contract.
    let out = unsafe { slice_mut(buf, len, "buf")? };
    // SAFETY: forwarded contract.
    unsafe { write_needed(needed, n)? };
    if len < n {
        return Err(Error::new(
            mgp_status::ErrBufferTooSmall,
            format_args!("string buffer: {n} bytes needed, the buffer has {len}"),
        ));
    }
    for (o, b) in out.iter_mut().zip(s.bytes()) {
        *o = b as c_char;
    }
    out[n - 1] = 0;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Dummy {
        header: Header,
    }
    impl Handle for Dummy {
        const KIND: Kind = Kind::Robot;
        fn header(&mut self) -> &mut Header {
            &mut self.header
        }
    }

    #[test]
    fn panic_poisons_and_free_is_idempotent() {
        let p = register(Dummy::default());
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::Ok);
        assert_eq!(with(p, "h", |_| panic!("boom")), mgp_status::ErrPanic);
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::ErrPoisoned);
        release(p);
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::ErrInvalidHandle);
        release(p); // a second free is detected and ignored
        assert_eq!(
            with(core::ptr::null_mut::<Dummy>(), "h", |_| Ok(())),
            mgp_status::ErrNullArgument
        );
    }

    #[test]
    fn long_messages_are_truncated_at_a_character_boundary() {
        let long: std::string::String = "é".repeat(200); // 400 bytes
        let e = Error::new(mgp_status::ErrIo, format_args!("{long}"));
        assert_eq!(e.message.len(), MESSAGE_CAPACITY);
        assert!(e.message.chars().all(|c| c == 'é'));
    }

    #[test]
    fn buffers_report_their_needed_size() {
        let mut needed = 0usize;
        let mut buf = [0 as c_char; 4];
        // SAFETY: valid local buffers.
        let r = unsafe { write_str("hello", buf.as_mut_ptr(), buf.len(), &mut needed) };
        assert_eq!(r.unwrap_err().status, mgp_status::ErrBufferTooSmall);
        assert_eq!(needed, 6);
        assert_eq!(buf, [0; 4]);
    }
}
