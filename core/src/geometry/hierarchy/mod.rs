//! The paper's hierarchical distance between collision classes (section 2.4, Figures 7–8).
//!
//! STUB: replaced by the real implementation.
