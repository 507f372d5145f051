//! FMI 2.0 C ABI (being written).
