#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

pub mod calibration;

pub use contact_core as core;
pub use contact_io as io;
pub mod architecture;
pub mod claims;
pub mod docblock;
pub mod field_docs;
pub mod reproduction;
pub mod stability_map;
