//! # contact-io
//!
//! The host side of contact-rs: small sensor/actuator traits in embedded-hal's style ([`hal`]),
//! the loop read (state) -> update -> write (command) around the contact-core controller.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod emulator;
pub mod hal;
pub mod serial;
pub mod wire;
