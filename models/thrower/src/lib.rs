//! Two-mass thrower (being written).
