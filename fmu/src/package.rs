//! FMU packaging (stub; being written).
