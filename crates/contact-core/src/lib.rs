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
//! - [`controller`]: the unified scheme with switches K1-K3 and the mode machine.
//! - [`calibration`]: the paper's rig in numbers (sampling period, gains, surfaces), and the
//!   [`Kinematics`](controller::Kinematics) a controller of that rig is built with.
//! - [`plant`] (feature `plant`): the single link of eq. (1) against the environment of
//!   eq. (2), with sensors and actuator.
//! - [`sim`] (feature `sim`): controller and plant stepped together, deterministic and
//!   allocation-free.
//! - [`metrics`] (feature `sim`): streaming figures of merit of a contact transition.
//! - [`analysis`] (feature `analysis`): frequency responses and bandwidths of the discrete
//!   loops, Routh bounds.
//!
//! Cargo features choose the parts, by who uses them. Without any, the crate is what a
//! controller on a microcontroller needs: [`filter`], [`controller`] (the law and the mode
//! machine), [`Error`] and the calibrated rig's numbers ([`calibration`]). `plant` adds the
//! plant model and its sensor noise (`rng`); `sim` adds the closed loop, the metrics and the
//! paper's scenarios (it implies `plant`); `analysis` adds the loop analysis (it implies `sim`);
//! `std` implements `std::error::Error`.
//!
//! Everything is generic over the sample type (`f32` or `f64`). Design and validation happen at
//! construction and return [`Error`]; the tick path never allocates, panics or returns NaN.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "analysis")]
pub mod analysis;
pub mod calibration;
pub mod controller;
pub mod error;
pub mod filter;
#[cfg(feature = "sim")]
pub mod metrics;
#[cfg(feature = "plant")]
pub mod plant;
#[cfg(feature = "plant")]
pub mod rng;
#[cfg(feature = "sim")]
pub mod scenario;
#[cfg(feature = "sim")]
pub mod sim;

pub use error::Error;
