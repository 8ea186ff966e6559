//! No code: this crate exists for the features its dependencies are declared with (see Cargo.toml).
