//! contact-rs: the umbrella crate of the workspace. It hosts the examples, benches and
//! integration tests, and re-exports the member crates.
#![forbid(unsafe_code)]

pub mod calibration;

pub use contact_core as core;
pub use contact_io as io;
