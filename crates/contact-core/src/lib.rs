//! # contact-core
//!
//! A `no_std`, heap-free implementation of the contact-transition force controller of
//! Xu, Han and Tso, "Experimental Study of Contact Transition Control Incorporating Joint
//! Acceleration Feedback", IEEE/ASME Trans. Mechatronics 5(3), 2000: an integral force law with
//! joint velocity and joint acceleration feedback in one unified structure (the paper's Fig. 2)
//! for free motion, contact transition and post-contact force tracking.
//!
//! - [`filter`]: Tustin (bilinear) design of the continuous laws G_f, G_a, G_v, G_p, and the
//!   discrete filters that run them (coefficients and state kept apart).
//! - [`plant`]: the single link of eq. (1) against the environment of eq. (2), with sensors and
//!   actuator.
//! - [`controller`]: the unified scheme with switches K1-K3 and the mode machine.
//! - [`sim`]: controller and plant stepped together, deterministic and allocation-free.
//! - [`metrics`]: streaming figures of merit of a contact transition.
//! - [`analysis`]: frequency responses and bandwidths of the discrete loops, Routh bounds.
//!
//! Everything is generic over the sample type (`f32` or `f64`). Design and validation happen at
//! construction and return [`Error`]; the tick path never allocates, panics or returns NaN.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod analysis;
pub mod controller;
pub mod error;
pub mod filter;
pub mod metrics;
pub mod plant;
pub mod rng;
pub mod scenario;
pub mod sim;

pub use error::Error;
