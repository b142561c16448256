//! Tustin (bilinear) design of the paper's continuous control laws, G_f, G_a, G_v of eq. (24)
//! and G_f, G_p, G_v, G_a of eq. (15), and the discrete filters that run them.
//!
//! Design (f64, validated, returns [`crate::Error`]) is kept apart from running: an [`Iir`]
//! holds immutable `Copy` coefficients, an [`IirState`] the delay line, and
//! [`Iir::process`] is the allocation-free, panic-free hot path. [`Iir::bumpless`] and
//! [`Iir::init_steady`] set the state for a switch between laws (the switches K1-K3 of
//! Fig. 2). The state-space route ([`StateSpace`] -> [`DiscreteStateSpace`]) follows scipy's
//! `cont2discrete(..., method="bilinear")` exactly.
//!
//! ```
//! use contact_core::filter::{Iir, IirState, TransferFunction};
//! // G_a = 3.96e6 / ((s + 30)(s + 219)) of eq. (24), run at 1 kHz in f32.
//! let g_a = TransferFunction::<3>::new(&[3.96e6], &[1.0, 249.0, 6570.0]).unwrap();
//! let f = Iir::tustin(&g_a, 1e-3, None).unwrap().cast::<f32>();
//! let mut s = IirState::default();
//! let y: f32 = (0..5000).map(|_| f.process(&mut s, 1.0)).last().unwrap();
//! let dc = 3.96e6 / 6570.0; // the continuous DC gain, kept by the bilinear map
//! assert!((y / dc - 1.0).abs() < 1e-4, "{y} vs {dc}");
//! ```

mod iir;
#[cfg(test)]
mod proptests;
mod statespace;
mod tf;
mod tustin;

pub use iir::{Iir, IirState};
pub use statespace::{DiscreteStateSpace, StateSpace};
pub use tf::TransferFunction;
