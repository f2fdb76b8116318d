//! Placeholder: the non-linear single-shaft gas turbine simulator is being written.
