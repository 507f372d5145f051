//! instance (being written).
