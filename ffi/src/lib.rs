//! The C ABI of mgp (`libmgp.a`, `libmgp.so`, header `include/mgp.h`).
//!
//! Conventions (repeated in the header's preamble): every symbol is prefixed `mgp_` / `MGP_`;
//! inputs are copied, never retained. The planner API arrives with the C ABI issue; for now the
//! library exports its ABI version so that C programs can check what they linked against.

/// The ABI version of this header; bumped on every incompatible change.
pub const MGP_ABI_VERSION: u32 = 0;

/// The ABI version the linked library implements; compare it with `MGP_ABI_VERSION`.
#[unsafe(no_mangle)]
pub extern "C" fn mgp_abi_version() -> u32 {
    MGP_ABI_VERSION
}
