//! Multi-goal planning (the paper's section 4): the MTP graph, the goal-selection strategies
//! P0–P3 and the shortest-sequence solver for TSP++/SSP++.
//!
//! The data path: the caller plans paths between configurations (point-to-point planner, see
//! [`crate::search`]) and records them in an [`graph::MtpGraph`] (`add_edge`). A
//! [`strategy`] function chooses the next planning run from the graph's state. Once the graph
//! is xSP++ connected ([`graph::MtpGraph::connectivity`]), it is completed by Dijkstra
//! ([`graph::MtpGraph::complete`]) and its distances, one cluster per pose, form a
//! [`gtsp::Problem`] solved by the memetic GA ([`ga::Ga`]); a virtual edge of the chosen
//! sequence expands back to the real paths it is made of ([`graph::MtpGraph::expand`]).
//!
//! All storage is caller-provided (typed slices sized by `required_sizes` helpers); nothing
//! here allocates, panics on bad input, or reads a clock. [`rng::Rng`] makes every random
//! choice reproducible from a seed.

pub mod ga;
pub mod graph;
pub mod gtsp;
pub mod rng;
pub mod strategy;

use core::fmt;

/// Errors of the sequencing layer: what the caller must fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SequenceError {
    /// An argument is malformed; the text says which rule it breaks.
    InvalidArgument(&'static str),
    /// A caller-provided buffer is too small.
    Capacity {
        /// Which buffer.
        what: &'static str,
        /// Elements it needs.
        needed: usize,
    },
}

impl fmt::Display for SequenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SequenceError::InvalidArgument(s) => write!(f, "invalid argument: {s}"),
            SequenceError::Capacity { what, needed } => {
                write!(f, "{what} too small: {needed} elements needed")
            }
        }
    }
}
