//! The presets in `contact_core::scenario` are the output of the calibration fit
//! (`cargo run --release --example calibrate`, docs/calibration.md), and they give the paper's
//! loop bandwidths.

use contact_core::analysis::{bandwidth_hz, Loop};
use contact_core::controller::Feedback;
use contact_core::scenario::{self, paper, Surface};
use contact_rs::calibration::{fit, BANDWIDTH_RATIO, VELOCITY_BANDWIDTH_HZ};

#[test]
fn presets_are_the_fit() {
    let f = fit();
    let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs();
    assert!(
        close(f.velocity_loop_gain, scenario::VELOCITY_LOOP_GAIN, 1e-3),
        "{f:?}"
    );
    assert!(
        close(
            f.acceleration_loop_gain,
            scenario::ACCELERATION_LOOP_GAIN,
            3e-3
        ),
        "{f:?}"
    );
    assert_eq!(
        f.surface_hz,
        [scenario::SPONGE.0, scenario::CARDBOARD.0, scenario::STEEL.0],
        "{f:?}"
    );
}

#[test]
fn presets_give_the_papers_bandwidths() {
    for surface in Surface::ALL {
        let c = paper::<f64>(surface, Feedback::AccelVelocity);
        let v = bandwidth_hz(&c, Loop::Velocity).unwrap().unwrap();
        let a = bandwidth_hz(&c, Loop::Acceleration).unwrap().unwrap();
        assert!(
            (v - VELOCITY_BANDWIDTH_HZ).abs() < 0.01 * VELOCITY_BANDWIDTH_HZ,
            "velocity loop {v} Hz"
        );
        assert!(
            (a / v - BANDWIDTH_RATIO).abs() < 0.02 * BANDWIDTH_RATIO,
            "ratio {}",
            a / v
        );
    }
}

#[test]
fn the_rig_is_physically_plausible() {
    // Tachometer in V per rad/s, accelerometer about 22 mV/g at the tip, amplifier N m per V.
    let mv_per_g = scenario::ACCELEROMETER_GAIN / scenario::LINK_LENGTH * scenario::G0 * 1e3;
    assert!((5.0..100.0).contains(&mv_per_g), "{mv_per_g} mV/g");
    assert!((0.005..0.5).contains(&scenario::TACHOMETER_GAIN));
    assert!((scenario::LINK_LENGTH - 0.3104).abs() < 1e-3);
}
