//! The analysis figures of the current calibration in `contact_core::scenario`, printed for the
//! calibration notes (`cargo test -p contact-core --test analysis_report -- --nocapture`) and
//! checked for consistency between the independent routes (closed form, Routh on the exact
//! loop polynomial, discrete spectral radius). No calibrated value is hard-coded here.

use contact_core::analysis::{
    bandwidth_hz, closed_loop, continuous_bound_kf, discrete_bound_kf, routh_bound_kf, Loop,
};
use contact_core::controller::{Feedback, Laws};
use contact_core::scenario::{paper, Surface};

#[test]
fn loop_bandwidths() {
    let cfg = paper::<f64>(Surface::Sponge, Feedback::AccelVelocity);
    let bv = bandwidth_hz(&cfg, Loop::Velocity).unwrap().unwrap();
    let ba = bandwidth_hz(&cfg, Loop::Acceleration).unwrap().unwrap();
    let bva = bandwidth_hz(&cfg, Loop::VelocityWithAcceleration).unwrap();
    let stable = |l| closed_loop(&cfg, l).unwrap().spectral_radius().unwrap();
    println!(
        "velocity loop {bv:.3} Hz (rho {:.4}), acceleration loop {ba:.3} Hz (rho {:.4}), \
         ratio {:.3}; both ({:?}): {bva:?} Hz (rho {:.4})",
        stable(Loop::Velocity),
        stable(Loop::Acceleration),
        ba / bv,
        cfg.controller.topology,
        stable(Loop::VelocityWithAcceleration),
    );
    // Bandwidths lie below Nyquist and are found where the gain is 3 dB down.
    for (l, b) in [(Loop::Velocity, bv), (Loop::Acceleration, ba)] {
        let c = closed_loop(&cfg, l).unwrap();
        let g = libm::hypot(c.response(b).re, c.response(b).im);
        assert!((g * core::f64::consts::SQRT_2 / c.dc_gain() - 1.0).abs() < 1e-6);
        assert!(b < 0.5 / cfg.dt);
    }
}

#[test]
fn routh_bounds_per_surface() {
    for s in Surface::ALL {
        for fb in Feedback::ALL {
            let mut c = paper::<f64>(s, fb);
            let env = c.plant.environment;
            let cont24 = continuous_bound_kf(&c, &env, true).unwrap();
            let disc24 = discrete_bound_kf(&c, &env).unwrap();
            let force = closed_loop(&c, Loop::Force).unwrap();
            c.controller.laws = Laws::paper_analytic();
            let closed = routh_bound_kf(&c, &env).unwrap();
            let numeric = continuous_bound_kf(&c, &env, false).unwrap();
            let disc = discrete_bound_kf(&c, &env).unwrap();
            println!(
                "{:9} {:14} eq.(24) laws: continuous (with band) {cont24:?}, discrete {disc24:?}, \
                 force-loop rho {:.4} | eq.(15) paper_analytic: closed form {closed:?}, \
                 discrete {disc:?}",
                s.name(),
                fb.name(),
                force.spectral_radius().unwrap(),
            );
            match (closed, numeric) {
                (Some(a), Some(b)) => assert!((a / b - 1.0).abs() < 1e-9, "{a} {b}"),
                (a, b) => assert_eq!(a, b),
            }
            // The integral law does not use G_v, G_a: the analytic and eq. (24) laws agree.
            if fb == Feedback::Integral {
                let (a, b) = (cont24.unwrap(), closed.unwrap());
                assert!((a / b - 1.0).abs() < 1e-9, "{a} {b}");
            }
        }
    }
}
