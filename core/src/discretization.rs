//! C-space discretization (paper, section 2.2) and the reach bounds of the free test (2.4).
