//! The one guard every export goes through: handle validation (a registry of live handles),
//! NULL and length checks on raw pointers, and the panic boundary.
//!
//! - **Handles** are tokens, not addresses: a slot index and the slot's generation, looked up
//!   in a registry that holds the object's address and type. Freeing a handle bumps its slot's
//!   generation, so a freed handle stays [`mgp_status::ErrInvalidHandle`] for ever, even when a
//!   new object lands at the same address (a slot whose generation would wrap is retired).
//!   NULL, foreign and wrongly typed tokens are statuses too, never a dereference.
//! - **Shared reading**: calls that only read a robot or a scene resolve it to `&T`
//!   (`resolve_ref`, `with_ref`): several threads may do that at the same time, so one
//!   robot and one scene can serve planners on many threads. Calls that change a handle
//!   resolve it to `&mut T` and need it to themselves (the documented threading rule).
//! - **Panics** are caught by `catch_unwind`; the call returns [`mgp_status::ErrPanic`] and the
//!   handles involved are poisoned: later calls on them return [`mgp_status::ErrPoisoned`],
//!   since their state may be half-updated.
//! - **Error details** go to the handle's last-error message when the call had a valid handle,
//!   else to the calling thread's (read with `mgp_last_error_message(NULL, ...)`); a successful
//!   call clears the message it would have written. The thread's message is a plain byte array
//!   (no destructor), so storing it never makes libc allocate a TLS destructor record.
//! - **Raw memory** is touched only by the helpers at the end of this file, each checking NULL,
//!   alignment and length before it builds a reference.

use crate::status::mgp_status;
// Renamed: cbindgen takes any `String` for std's (and fails on the generic one).
use core::ffi::{CStr, c_char, c_void};
use core::sync::atomic::{AtomicBool, AtomicPtr, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use heapless::String as FixedString;
use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;

/// The longest error detail kept (bytes); longer ones are truncated at a character boundary.
pub(crate) const MESSAGE_CAPACITY: usize = 256;

/// An error detail in fixed storage: reporting an error never allocates (the fixed-memory
/// planner relies on that).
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
    Shape,
    Trajectory,
}

/// State every handle carries: poisoning, the last error message, the change counter and the
/// reference count. All of it can be updated through a shared reference, so calls that only
/// read a handle may run on several threads at once.
///
/// `repr(C)` with the message last: the fields every call reads (`poisoned`, `has_error`)
/// come first, so a handle that puts its hot data just before its header (shapes) reads
/// both from one cache line and never touches the 256-byte message on success.
#[derive(Debug)]
#[repr(C)]
pub(crate) struct Header {
    poisoned: AtomicBool,
    /// Whether `last_error` is not empty: a success on a clean handle (the common case) then
    /// clears nothing and takes no lock.
    has_error: AtomicBool,
    /// References to the object: its handle (until freed) and every [`Shared`] hold on it
    /// (the planners and problems built on a robot or scene). The last one frees it. 32 bits
    /// fit beside the flags; 2^32 holds would need terabytes of planners.
    refs: AtomicU32,
    /// Bumped by every change a planner must notice (robot base/tool, scene obstacles): a
    /// multi-goal problem refuses to run on a robot or scene changed since it was created.
    generation: AtomicU64,
    /// A mutex without allocation (futex based): held only to copy a message in or out.
    last_error: Mutex<Message>,
}

impl Default for Header {
    fn default() -> Header {
        Header {
            poisoned: AtomicBool::new(false),
            last_error: Mutex::new(Message::new()),
            has_error: AtomicBool::new(false),
            generation: AtomicU64::new(0),
            refs: AtomicU32::new(1),
        }
    }
}

impl Header {
    /// The change counter.
    pub(crate) fn generation(&self) -> u64 {
        self.generation.load(Ordering::Acquire)
    }
    /// Records a change (called with the handle held exclusively).
    pub(crate) fn changed(&self) {
        self.generation.fetch_add(1, Ordering::AcqRel);
    }
    #[inline]
    fn set_error(&self, m: Option<&Message>) {
        if m.is_none() && !self.has_error.load(Ordering::Acquire) {
            return;
        }
        // A panic while the lock is held cannot leave a message half-written in a way that
        // matters (it is plain text), so a poisoned lock is used as is.
        let mut e = self.last_error.lock().unwrap_or_else(|e| e.into_inner());
        match m {
            Some(m) => e.clone_from(m),
            None => e.clear(),
        }
        self.has_error.store(m.is_some(), Ordering::Release);
    }
    fn error(&self) -> Message {
        self.last_error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

/// A type that lives behind an opaque handle.
pub(crate) trait Handle {
    const KIND: Kind;
    fn header(&self) -> &Header;
}

// ------------------------------------------------------------------------------------------
// The registry: slots of (generation, type, address); handles are (index, generation) tokens.
//
// Lookups (every call) take no lock: a slot's state (generation and type) is one atomic word,
// published with Release after its address, read with Acquire. Slots live in chunks that are
// allocated once and never moved or freed (chunk k holds `FIRST_CHUNK << k` slots), so a
// lookup reads a slot while another thread adds a chunk. Creating and freeing handles (rare)
// take the allocation lock, which guards the free list and the slot count.

/// Bits of a token for the slot index (`index + 1`), the rest for the generation.
const INDEX_BITS: u32 = usize::BITS / 2;
/// The largest generation a slot may reach; a slot freed at it is retired, never reused, so
/// no token is ever issued twice.
const MAX_GENERATION: usize = (1usize << (usize::BITS - INDEX_BITS)) - 1;
/// The most slots (tokens hold `index + 1` in `INDEX_BITS` bits).
const MAX_SLOTS: usize = (1usize << INDEX_BITS) - 1;
/// No free slot.
const NONE: usize = usize::MAX;
/// Bits of a slot's state for the type (`Kind` code, 0 when free); the generation above them.
const KIND_BITS: u32 = 3;
/// The first chunk's slot count is `1 << FIRST_CHUNK_BITS`; each next chunk doubles it.
const FIRST_CHUNK_BITS: u32 = 6;
/// Chunks enough for `MAX_SLOTS` slots (`2^(CHUNKS + FIRST_CHUNK_BITS) - 2^FIRST_CHUNK_BITS`).
const CHUNKS: usize = (INDEX_BITS + 1 - FIRST_CHUNK_BITS) as usize;

impl Kind {
    fn code(self) -> usize {
        self as usize + 1
    }
    fn from_code(c: usize) -> Option<Kind> {
        Some(match c {
            1 => Kind::Robot,
            2 => Kind::Scene,
            3 => Kind::Planner,
            4 => Kind::Mtp,
            5 => Kind::SceneFile,
            6 => Kind::Shape,
            7 => Kind::Trajectory,
            _ => return None,
        })
    }
}

#[derive(Debug, Default)]
struct Slot {
    /// `generation << KIND_BITS | kind code`. While free the generation is the next one to
    /// issue (0 in a new slot means 1, so no token is 0 or a small integer) and the code 0.
    state: AtomicUsize,
    /// The live object's address (written before `state` publishes it); while the slot is
    /// free, the next free slot (an intrusive list: releasing never allocates; only touched
    /// under the allocation lock). 16-byte slots: four to a cache line.
    addr: AtomicUsize,
}

/// What the allocation lock guards.
struct Alloc {
    /// Slots handed out so far (free or live); the first `len` slots exist.
    len: usize,
    /// The head of the free list.
    free: usize,
}

struct Registry {
    chunks: [AtomicPtr<Slot>; CHUNKS],
    alloc: Mutex<Alloc>,
}

/// Live handles.
static REGISTRY: Registry = Registry::new();

fn token(index: usize, generation: usize) -> usize {
    (generation << INDEX_BITS) | (index + 1)
}

/// Chunk and offset of slot `index`.
#[inline(always)]
fn locate(index: usize) -> (usize, usize) {
    let j = index + (1 << FIRST_CHUNK_BITS);
    let high = usize::BITS - 1 - j.leading_zeros();
    ((high - FIRST_CHUNK_BITS) as usize, j - (1 << high))
}

impl Registry {
    const fn new() -> Registry {
        Registry {
            chunks: [const { AtomicPtr::new(core::ptr::null_mut()) }; CHUNKS],
            alloc: Mutex::new(Alloc { len: 0, free: NONE }),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Alloc> {
        // A panic while the lock is held cannot leave the table inconsistent (each update is
        // a single slot write after any allocation).
        self.alloc.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Slot `index`, if its chunk exists.
    #[inline(always)]
    fn slot(&self, index: usize) -> Option<&Slot> {
        let (k, offset) = locate(index);
        let chunk = self.chunks.get(k)?.load(Ordering::Acquire);
        if chunk.is_null() {
            return None;
        }
        // SAFETY: a non-NULL chunk pointer is a leaked `Box<[Slot]>` of `1 << (k +
        // FIRST_CHUNK_BITS)` slots (`offset` is below that by `locate`), never freed while
        // the registry lives (the static one lives for ever).
        Some(unsafe { &*chunk.add(offset) })
    }

    /// The type and address of the live `token` of type `kind` (any type for `None`), without
    /// a lock.
    #[inline]
    fn find(&self, token: usize, kind: Option<Kind>) -> Option<(Kind, usize)> {
        let index = (token & MAX_SLOTS).checked_sub(1)?;
        let state = self.slot(index)?.state.load(Ordering::Acquire);
        let k = Kind::from_code(state & ((1 << KIND_BITS) - 1))?;
        let live = state >> KIND_BITS == token >> INDEX_BITS && kind.is_none_or(|w| w == k);
        // Relaxed: the address was written before the Release store of `state` read above.
        // It changes only after this token is freed (the caller's contract: not during a
        // call that uses it).
        live.then(|| {
            (
                k,
                self.slot(index)
                    .map_or(0, |s| s.addr.load(Ordering::Relaxed)),
            )
        })
    }

    /// The address of the live `token` of type `kind`, as [`Registry::find`] but with one
    /// comparison: the slot's state must equal the token's generation and the type's code.
    /// The fast paths' lookup.
    #[inline(always)]
    fn find_live(&self, token: usize, kind: Kind) -> Option<usize> {
        let index = (token & MAX_SLOTS).checked_sub(1)?;
        let slot = self.slot(index)?;
        let want = (token >> INDEX_BITS) << KIND_BITS | kind.code();
        // Relaxed for the address: as in `find`.
        (slot.state.load(Ordering::Acquire) == want).then(|| slot.addr.load(Ordering::Relaxed))
    }

    /// Makes sure slot `index` exists (allocating its chunk); false when out of memory.
    fn grow_to(&self, index: usize) -> bool {
        let (k, _) = locate(index);
        if !self.chunks[k].load(Ordering::Acquire).is_null() {
            return true;
        }
        let n = 1usize << (k as u32 + FIRST_CHUNK_BITS);
        let mut v: Vec<Slot> = Vec::new();
        if v.try_reserve_exact(n).is_err() {
            return false;
        }
        v.resize_with(n, Slot::default);
        let chunk = Box::into_raw(v.into_boxed_slice()).cast::<Slot>();
        self.chunks[k].store(chunk, Ordering::Release);
        true
    }

    /// A new token for the object at `addr`; `None` when no slot can be had.
    fn insert(&self, addr: usize, kind: Kind) -> Option<usize> {
        if FAIL_REGISTRATIONS.with(Cell::get) {
            return None;
        }
        let mut a = self.lock();
        let index = if a.free != NONE {
            let i = a.free;
            a.free = self.slot(i)?.addr.load(Ordering::Relaxed);
            i
        } else {
            if a.len >= MAX_SLOTS || !self.grow_to(a.len) {
                return None;
            }
            a.len += 1;
            a.len - 1
        };
        let s = self.slot(index)?;
        let generation = (s.state.load(Ordering::Relaxed) >> KIND_BITS).max(1);
        s.addr.store(addr, Ordering::Relaxed);
        s.state
            .store(generation << KIND_BITS | kind.code(), Ordering::Release);
        Some(token(index, generation))
    }

    /// Unregisters the live `token` of type `kind`, returning the object's address.
    fn remove(&self, token: usize, kind: Kind) -> Option<usize> {
        let mut a = self.lock();
        let (_, addr) = self.find(token, Some(kind))?;
        let index = (token & MAX_SLOTS) - 1;
        let s = self.slot(index)?;
        let generation = s.state.load(Ordering::Relaxed) >> KIND_BITS;
        if generation < MAX_GENERATION {
            s.state
                .store((generation + 1) << KIND_BITS, Ordering::Release);
            s.addr.store(a.free, Ordering::Relaxed);
            a.free = index;
        } else {
            // Retired: free (code 0) for ever, its last generation never issued again.
            s.state.store(generation << KIND_BITS, Ordering::Release);
            s.addr.store(0, Ordering::Relaxed);
        }
        Some(addr)
    }

    /// Whether a live object starts inside `[a, b)`.
    fn live_within(&self, a: usize, b: usize) -> bool {
        let alloc = self.lock();
        (0..alloc.len).filter_map(|i| self.slot(i)).any(|s| {
            s.state.load(Ordering::Acquire) & ((1 << KIND_BITS) - 1) != 0
                && (a..b).contains(&s.addr.load(Ordering::Relaxed))
        })
    }
}

impl Drop for Registry {
    fn drop(&mut self) {
        for (k, c) in self.chunks.iter_mut().enumerate() {
            let p = *c.get_mut();
            if !p.is_null() {
                let n = 1usize << (k as u32 + FIRST_CHUNK_BITS);
                // SAFETY: made by `grow_to` from a boxed slice of `n` slots; freed once, here.
                drop(unsafe { Box::from_raw(core::ptr::slice_from_raw_parts_mut(p, n)) });
            }
        }
    }
}

thread_local! {
    // `Copy` types: no destructor, so the first use on a thread registers nothing with libc.
    // The length apart from the bytes, so that a success reads one word and writes nothing.
    static THREAD_ERROR_LEN: Cell<usize> = const { Cell::new(0) };
    static THREAD_ERROR: Cell<[u8; MESSAGE_CAPACITY]> = const { Cell::new([0; MESSAGE_CAPACITY]) };
}

thread_local! {
    /// Test hook ([`test_fail_registrations`]): the thread's registrations fail as if the
    /// registry could not allocate.
    static FAIL_REGISTRATIONS: Cell<bool> = const { Cell::new(false) };
}

/// Test hook, not part of the C ABI: while `on`, every handle the calling thread creates
/// fails to register as if the registry's allocation had failed, so a test can drive each
/// constructor's `MGP_STATUS_OUT_OF_MEMORY` (other threads are unaffected). Read only when a
/// handle is created, never by a call on a live handle.
#[doc(hidden)]
pub fn test_fail_registrations(on: bool) {
    FAIL_REGISTRATIONS.with(|f| f.set(on));
}

/// Test hook, not part of the C ABI: poisons the live handle `handle` (of any type) as an
/// internal panic in a call on it would, so a test can drive `MGP_STATUS_ERR_POISONED` on
/// handles without a `_test_panic` aid (shapes). Unknown handles are ignored.
#[doc(hidden)]
pub fn test_poison(handle: *const c_void) {
    if let Some(h) = any_header(handle) {
        h.poisoned.store(true, Ordering::Release);
    }
}

fn set_thread_error(m: Option<&Message>) {
    match m {
        Some(m) => {
            let mut raw = [0; MESSAGE_CAPACITY];
            raw[..m.len()].copy_from_slice(m.as_bytes());
            THREAD_ERROR.with(|e| e.set(raw));
            THREAD_ERROR_LEN.with(|l| l.set(m.len()));
        }
        // The common case: nothing to clear, nothing written.
        None => THREAD_ERROR_LEN.with(|l| {
            if l.get() != 0 {
                l.set(0)
            }
        }),
    }
}

fn thread_error() -> Message {
    let len = THREAD_ERROR_LEN.with(Cell::get);
    let raw = THREAD_ERROR.with(Cell::get);
    // Written from a `Message` (UTF-8, at most the capacity), so this never fails.
    core::str::from_utf8(&raw[..len.min(MESSAGE_CAPACITY)])
        .ok()
        .and_then(|s| Message::try_from(s).ok())
        .unwrap_or_default()
}

fn no_slot() -> Error {
    Error::new(
        mgp_status::OutOfMemory,
        "no memory for another handle in the handle registry",
    )
}

/// Moves `value` to the heap and registers it; returns the C handle (a token).
pub(crate) fn register<T: Handle>(value: T) -> Res<*mut T> {
    let p = Box::into_raw(Box::new(value));
    match REGISTRY.insert(p as usize, T::KIND) {
        Some(t) => Ok(t as *mut T),
        None => {
            // SAFETY: `p` came from `Box::into_raw` just now and was never handed out.
            drop(unsafe { Box::from_raw(p) });
            Err(no_slot())
        }
    }
}

/// Registers a handle the caller has already placed at `p` (caller-provided memory) and
/// returns its token. The registry may allocate a slot here, never on later lookups or on
/// release.
///
/// # Safety
/// `p` must point to a live, initialized `T` that stays valid until [`release_with`] removes it.
pub(crate) unsafe fn register_in_place<T: Handle>(p: *mut T) -> Res<*mut T> {
    REGISTRY
        .insert(p as usize, T::KIND)
        .map(|t| t as *mut T)
        .ok_or_else(no_slot)
}

/// Whether a live handle's object starts inside `[start, start + len)` (caller memory that
/// already holds a planner or problem must not be initialized again).
pub(crate) fn live_within(start: *const c_void, len: usize) -> bool {
    let (a, b) = (start as usize, (start as usize).saturating_add(len));
    REGISTRY.live_within(a, b)
}

/// Unregisters the handle `p` and drops its reference: the object is dropped now, or by the
/// last [`Shared`] hold on it. NULL, unknown and already freed handles are ignored.
pub(crate) fn release<T: Handle>(p: *mut T) {
    release_with(p, |p| {
        // SAFETY: `p` was in the registry with type `T`, registered by `register::<T>` (every
        // type released with `release` is registered only there), so it came from
        // `Box::into_raw`; the handle's reference is dropped once (it left the registry once,
        // just now).
        unsafe { unref(p) }
    })
}

/// Drops one reference to the boxed object `p`, and the object with the last.
///
/// # Safety
/// `p` came from `Box::into_raw` (via [`register`]) and the caller owns one of its references.
unsafe fn unref<T: Handle>(p: *mut T) {
    // SAFETY: alive while the caller's reference is.
    let refs = unsafe { &(*p).header().refs };
    // Release/Acquire as `Arc`: every use through another reference happens before the drop.
    if refs.fetch_sub(1, Ordering::Release) == 1 {
        // An Acquire load rather than a fence (as `Arc` under ThreadSanitizer): the same
        // ordering, and visible to race detectors.
        refs.load(Ordering::Acquire);
        // SAFETY: the last reference; from `Box::into_raw` by contract.
        drop(unsafe { Box::from_raw(p) });
    }
}

/// A planner's or multi-goal problem's hold on the robot or scene it was built on: a counted
/// reference that keeps the object alive after its handle is freed (`mgp_robot_free` then
/// only invalidates the token), so freeing a robot while planners use it, on any thread, is
/// never a use after free. Only for objects made by [`register`] (robots and scenes).
pub(crate) struct Shared<T: Handle>(core::ptr::NonNull<T>);

impl<T: Handle> Shared<T> {
    /// A new hold on `h`, an object made by [`register`] (resolved from a live handle).
    pub(crate) fn hold(h: &T) -> Shared<T> {
        // Relaxed as `Arc::clone`: the caller already has a reference.
        h.header().refs.fetch_add(1, Ordering::Relaxed);
        Shared(core::ptr::NonNull::from(h))
    }

    /// The object, unless poisoned (errors name `what`).
    pub(crate) fn get(&self, what: &str) -> Res<&T> {
        // SAFETY: alive while this hold is.
        let h = unsafe { self.0.as_ref() };
        if h.header().poisoned.load(Ordering::Acquire) {
            return Err(poisoned_error(what));
        }
        Ok(h)
    }
}

impl<T: Handle> Drop for Shared<T> {
    fn drop(&mut self) {
        // SAFETY: `hold` took a reference to an object made by `register`; dropped once here.
        unsafe { unref(self.0.as_ptr()) }
    }
}

/// Unregisters the handle `p` and passes the object's address to `destroy` (which frees it);
/// NULL, unknown and already freed handles are ignored.
pub(crate) fn release_with<T: Handle>(p: *mut T, destroy: impl FnOnce(*mut T)) {
    if p.is_null() {
        return;
    }
    let Some(addr) = REGISTRY.remove(p as usize, T::KIND) else {
        return;
    };
    // A panicking destructor must not unwind into C.
    let _ = catch_unwind(AssertUnwindSafe(move || destroy(addr as *mut T)));
}

#[cold]
#[inline(never)]
fn null_error(what: &str) -> Error {
    Error::new(mgp_status::ErrNullArgument, format_args!("{what} is NULL"))
}

#[cold]
#[inline(never)]
fn invalid_handle_error(what: &str) -> Error {
    Error::new(
        mgp_status::ErrInvalidHandle,
        format_args!("{what} is not a live handle of this type (freed or never created)"),
    )
}

#[cold]
#[inline(never)]
fn poisoned_error(what: &str) -> Error {
    Error::new(
        mgp_status::ErrPoisoned,
        format_args!("{what} is poisoned by an earlier internal panic; free it"),
    )
}

/// The object behind the live handle `p` of type `T`, unless NULL, unknown or poisoned. Takes
/// no lock.
#[inline]
fn lookup<T: Handle>(p: *const T, what: &str) -> Res<*mut T> {
    if p.is_null() {
        return Err(null_error(what));
    }
    let Some((_, addr)) = REGISTRY.find(p as usize, Some(T::KIND)) else {
        return Err(invalid_handle_error(what));
    };
    let h = addr as *mut T;
    // SAFETY: the registry holds the object with type `T` at `addr`: a live `Box<T>` or an
    // object in caller memory, valid until released (not during this call, by the contract).
    if unsafe { (*h).header() }.poisoned.load(Ordering::Acquire) {
        return Err(poisoned_error(what));
    }
    Ok(h)
}

/// The live, unpoisoned handle `p` of type `T` for reading, or `None` (NULL, unknown or
/// poisoned): the fast paths' lookup, which builds no message (a `None` sends the call down
/// its checked path, which says what is wrong). Takes no lock.
#[inline(always)]
pub(crate) fn peek<'a, T: Handle>(p: *const T) -> Option<&'a T> {
    if p.is_null() {
        return None;
    }
    let addr = REGISTRY.find_live(p as usize, T::KIND)?;
    // SAFETY: as in `lookup`: a live object of type `T`, only read (see `resolve_ref`).
    let h = unsafe { &*(addr as *const T) };
    (!h.header().poisoned.load(Ordering::Acquire)).then_some(h)
}

/// The value `*p` when `p` is non-NULL and aligned, else `None` (see [`peek`]).
///
/// # Safety
/// `p` must be NULL or point to a readable, initialized `T`.
#[inline]
pub(crate) unsafe fn peek_read<T: Copy>(p: *const T) -> Option<T> {
    // SAFETY: non-NULL and aligned (checked); readable by the caller's contract.
    (!p.is_null() && p.is_aligned()).then(|| unsafe { p.read() })
}

/// The reference `&*p` when `p` is non-NULL and aligned, else `None` (see [`peek`]).
///
/// # Safety
/// `p` must be NULL or point to a readable, initialized `T` not written during `'a`.
#[inline]
pub(crate) unsafe fn peek_ref<'a, T>(p: *const T) -> Option<&'a T> {
    // SAFETY: non-NULL and aligned (checked); readable by the caller's contract.
    (!p.is_null() && p.is_aligned()).then(|| unsafe { &*p })
}

/// Whether `p` is a usable output pointer (non-NULL, aligned), for the fast paths.
#[inline]
pub(crate) fn out_ok<T>(p: *mut T) -> bool {
    !p.is_null() && p.is_aligned()
}

/// Records a successful call on `h` (clears its last error; no write when there is none).
#[inline]
pub(crate) fn succeeded(h: &Header) {
    h.set_error(None)
}

/// Resolves `p` to a live, unpoisoned handle of type `T` held exclusively (errors name `what`).
pub(crate) fn resolve<'a, T: Handle>(p: *mut T, what: &str) -> Res<&'a mut T> {
    let h = lookup(p, what)?;
    // SAFETY: a live object (see `lookup`). The documented threading rule (a handle that is
    // changed is used by one thread at a time, and not read by another meanwhile) makes this
    // the only reference for the duration of the call.
    Ok(unsafe { &mut *h })
}

/// Resolves `p` to a live, unpoisoned handle of type `T` for reading; several threads may
/// hold such references to one handle at the same time.
pub(crate) fn resolve_ref<'a, T: Handle>(p: *const T, what: &str) -> Res<&'a T> {
    let h = lookup(p, what)?;
    // SAFETY: a live object (see `lookup`); by the threading rule nobody changes it while it
    // is read (changing calls need the handle to themselves).
    Ok(unsafe { &*h })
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

/// Panics without running the panic hook (nothing is printed to the host's stderr): the test
/// aids of the panic boundary.
pub(crate) fn test_panic(what: &'static str) -> ! {
    std::panic::resume_unwind(Box::new(what))
}

fn status_of(r: &Res) -> mgp_status {
    match r {
        Ok(()) => mgp_status::Ok,
        Err(e) => e.status,
    }
}

/// Runs `f` behind the panic boundary for a call without a handle (constructors, free
/// functions); details go to the thread's last error (cleared on success).
pub(crate) fn call(f: impl FnOnce() -> Res) -> mgp_status {
    let r = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(panic_error(&*p)),
    };
    set_thread_error(r.as_ref().err().map(|e| &e.message));
    status_of(&r)
}

/// Records the outcome `r` of a call on `h` (its message, or none) and returns its status.
fn finish(h: &Header, r: Res) -> mgp_status {
    h.set_error(r.as_ref().err().map(|e| &e.message));
    status_of(&r)
}

/// Runs `f` on the handle `p` (held exclusively) behind the panic boundary; a panic poisons
/// the handle.
pub(crate) fn with<T: Handle>(p: *mut T, what: &str, f: impl FnOnce(&mut T) -> Res) -> mgp_status {
    let h = match resolve(p, what) {
        Ok(h) => h,
        Err(e) => {
            set_thread_error(Some(&e.message));
            return e.status;
        }
    };
    let r = match catch_unwind(AssertUnwindSafe(|| f(&mut *h))) {
        Ok(r) => r,
        Err(payload) => {
            h.header().poisoned.store(true, Ordering::Release);
            Err(panic_error(&*payload))
        }
    };
    finish(h.header(), r)
}

/// Runs `f` on the handle `p` for reading behind the panic boundary (see [`resolve_ref`]); a
/// panic poisons the handle.
pub(crate) fn with_ref<T: Handle>(
    p: *const T,
    what: &str,
    f: impl FnOnce(&T) -> Res,
) -> mgp_status {
    let h = match resolve_ref(p, what) {
        Ok(h) => h,
        Err(e) => {
            set_thread_error(Some(&e.message));
            return e.status;
        }
    };
    let r = match catch_unwind(AssertUnwindSafe(|| f(h))) {
        Ok(r) => r,
        Err(payload) => {
            h.header().poisoned.store(true, Ordering::Release);
            Err(panic_error(&*payload))
        }
    };
    finish(h.header(), r)
}

/// Runs `f` reading two handles of different types; errors go to the first, a panic poisons
/// both.
pub(crate) fn with2<A: Handle, B: Handle>(
    a: *const A,
    what_a: &str,
    b: *const B,
    what_b: &str,
    f: impl FnOnce(&A, &B) -> Res,
) -> mgp_status {
    let (ra, rb) = (lookup(a, what_a), lookup(b, what_b));
    // SAFETY (both): live objects (see `lookup`), only read, as in `resolve_ref`.
    let ha: &A = match ra {
        Ok(h) => unsafe { &*h },
        Err(e) => {
            set_thread_error(Some(&e.message));
            return e.status;
        }
    };
    let hb: &B = match rb {
        Ok(h) => unsafe { &*h },
        Err(e) => return finish(ha.header(), Err(e)),
    };
    let r = match catch_unwind(AssertUnwindSafe(|| f(ha, hb))) {
        Ok(r) => r,
        Err(payload) => {
            ha.header().poisoned.store(true, Ordering::Release);
            hb.header().poisoned.store(true, Ordering::Release);
            Err(panic_error(&*payload))
        }
    };
    finish(ha.header(), r)
}

/// The header of the live handle `handle` of any type, for `mgp_last_error_message`.
fn any_header<'a>(handle: *const c_void) -> Option<&'a Header> {
    let (kind, addr) = REGISTRY.find(handle as usize, None)?;
    // SAFETY: the registry holds an object of type `kind` at `addr` (boxed or in caller
    // memory), live until released; only its header is read, through a shared reference.
    unsafe {
        Some(match kind {
            Kind::Robot => (*(addr as *const crate::robot::RobotHandle)).header(),
            Kind::Scene => (*(addr as *const crate::scene::SceneHandle)).header(),
            Kind::Planner => (*(addr as *const crate::planner::PlannerHandle)).header(),
            Kind::Mtp => (*(addr as *const crate::multi_goal::MtpHandle)).header(),
            Kind::SceneFile => (*(addr as *const crate::scene_file::FileHandle)).header(),
            Kind::Shape => (*(addr as *const crate::scene::ShapeHandle)).header(),
            Kind::Trajectory => (*(addr as *const crate::trajectory::TrajectoryHandle)).header(),
        })
    }
}

/// The detail of the most recent call on `handle` (a robot, scene, shape, planner,
/// multi-goal or scene-file handle) if it failed, or, for `handle == NULL`, of the most recent
/// call on this thread that had no valid handle (constructors, `mgp_distance_shapes`, calls
/// given an invalid handle) if it failed. Writes the message and its NUL terminator to `buf`
/// (`len` bytes); `*needed` (if `needed` is not NULL) receives the bytes needed, including the
/// NUL. An empty string when that call succeeded (a success clears the message) or there was
/// none. Works on poisoned handles. Never allocates; safe on a shared handle.
///
/// Errors: `MGP_STATUS_ERR_BUFFER_TOO_SMALL` (nothing written to `buf`),
/// `MGP_STATUS_ERR_NULL_ARGUMENT` (`buf` NULL with `len > 0`), `MGP_STATUS_ERR_INVALID_HANDLE`.
///
/// # Safety
/// `buf` must be valid for `len` bytes; `handle` NULL or any value (it is looked up, not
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
            thread_error()
        } else {
            match any_header(handle) {
                Some(h) => h.error(),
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
        fn header(&self) -> &Header {
            &self.header
        }
    }

    #[test]
    fn panic_poisons_and_free_is_idempotent() {
        let p = register(Dummy::default()).unwrap();
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::Ok);
        assert_eq!(with(p, "h", |_| panic!("boom")), mgp_status::ErrPanic);
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::ErrPoisoned);
        release(p);
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::ErrInvalidHandle);
        release(p); // a second free is detected and ignored
        // A new handle in the freed one's slot has another token; the old one stays invalid.
        let q = register(Dummy::default()).unwrap();
        assert_ne!(p, q);
        assert_eq!(with(p, "h", |_| Ok(())), mgp_status::ErrInvalidHandle);
        release(p);
        assert_eq!(with(q, "h", |_| Ok(())), mgp_status::Ok);
        release(q);
        assert_eq!(
            with(core::ptr::null_mut::<Dummy>(), "h", |_| Ok(())),
            mgp_status::ErrNullArgument
        );
    }

    #[test]
    fn a_held_object_outlives_its_handle() {
        static DROPS: AtomicUsize = AtomicUsize::new(0);
        struct Counted(Header);
        impl Handle for Counted {
            const KIND: Kind = Kind::Scene;
            fn header(&self) -> &Header {
                &self.0
            }
        }
        impl Drop for Counted {
            fn drop(&mut self) {
                DROPS.fetch_add(1, Ordering::Relaxed);
            }
        }
        let p = register(Counted(Header::default())).unwrap();
        let (a, b) = {
            let h = resolve_ref(p, "h").unwrap();
            (Shared::hold(h), Shared::hold(h))
        };
        release(p);
        assert_eq!(with_ref(p, "h", |_| Ok(())), mgp_status::ErrInvalidHandle);
        assert!(a.get("a").is_ok() && b.get("b").is_ok());
        drop(a);
        assert_eq!(DROPS.load(Ordering::Relaxed), 0);
        drop(b);
        assert_eq!(DROPS.load(Ordering::Relaxed), 1);
        // Never held: freed at once.
        release(register(Counted(Header::default())).unwrap());
        assert_eq!(DROPS.load(Ordering::Relaxed), 2);
    }

    #[test]
    fn the_thread_error_needs_no_destructor() {
        // What makes `thread_local!` skip registering a TLS destructor with libc.
        assert!(!core::mem::needs_drop::<Cell<usize>>());
        assert!(!core::mem::needs_drop::<Cell<[u8; MESSAGE_CAPACITY]>>());
    }

    #[test]
    fn retired_slots_are_never_reused() {
        let r = Registry::new();
        let t = r.insert(8, Kind::Scene).unwrap();
        let s = r.slot(0).unwrap();
        s.state.store(
            MAX_GENERATION << KIND_BITS | Kind::Scene.code(),
            Ordering::Release,
        );
        let t = t & MAX_SLOTS | MAX_GENERATION << INDEX_BITS;
        assert_eq!(r.find(t, Some(Kind::Scene)), Some((Kind::Scene, 8)));
        assert_eq!(r.remove(t, Kind::Scene), Some(8));
        assert_eq!(r.lock().free, NONE);
        let u = r.insert(16, Kind::Scene).unwrap();
        assert_eq!(u & MAX_SLOTS, 2);
        assert!(r.find(t, None).is_none());
    }

    #[test]
    fn slots_span_chunks_and_stale_tokens_stay_invalid() {
        let r = Registry::new();
        // Over three chunks (64 + 128 + ...): every token finds its own address.
        let tokens: Vec<usize> = (0..300)
            .map(|i| r.insert(8 * (i + 1), Kind::Shape).unwrap())
            .collect();
        for (i, &t) in tokens.iter().enumerate() {
            assert_eq!(
                r.find(t, Some(Kind::Shape)),
                Some((Kind::Shape, 8 * (i + 1)))
            );
            assert_eq!(r.find(t, Some(Kind::Robot)), None);
        }
        assert!(r.live_within(8 * 300, 8 * 301));
        for &t in &tokens {
            assert_eq!(r.remove(t, Kind::Shape).map(|_| ()), Some(()));
            assert_eq!(r.remove(t, Kind::Shape), None);
        }
        assert!(!r.live_within(0, usize::MAX));
        // Reused slots issue new tokens; the old ones stay invalid.
        let again: Vec<usize> = (0..300)
            .map(|_| r.insert(1, Kind::Shape).unwrap())
            .collect();
        for (&t, &u) in tokens.iter().zip(&again) {
            assert_eq!(r.find(t, None), None);
            assert_ne!(t, u);
        }
    }

    #[test]
    fn lookups_race_creation_and_release_safely() {
        // Readers resolve their own live handles while other threads create and free handles
        // (adding chunks): every lookup finds its object (run under TSan by the C suite's
        // threads as well).
        let live: Vec<*mut Dummy> = (0..8)
            .map(|_| register(Dummy::default()).unwrap())
            .collect();
        let tokens: Vec<usize> = live.iter().map(|&p| p as usize).collect();
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    for _ in 0..200 {
                        let v: Vec<*mut Dummy> = (0..50)
                            .map(|_| register(Dummy::default()).unwrap())
                            .collect();
                        v.into_iter().for_each(release);
                    }
                });
                s.spawn(|| {
                    for _ in 0..20_000 {
                        for &t in &tokens {
                            assert_eq!(
                                with_ref(t as *const Dummy, "h", |_| Ok(())),
                                mgp_status::Ok
                            );
                        }
                    }
                });
            }
        });
        live.into_iter().for_each(release);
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
