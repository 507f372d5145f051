//! Unit definitions (stub; being written).
