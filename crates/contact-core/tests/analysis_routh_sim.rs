//! The stability bounds of `contact_core::analysis` checked by simulation: the real
//! `Controller` (Tustin laws, mode machine) against a linear link on a bilateral Kelvin-Voigt
//! surface (the crate's `Plant` lets the tip separate, which ends linearity): eqs. (23), (19)
//! and the velocity-only analogue with a near-continuous loop (dt = 1e-5, 20 kHz accelerometer
//! band), and the discrete bound at the paper's 1 kHz (20 RK4 sub-steps, 200 Hz band). A gain
//! 10 % below the bound settles, 10 % above grows.

use contact_core::analysis::{continuous_bound_kf, discrete_bound_kf, routh_bound_kf};
use contact_core::controller::Controller;
use contact_core::controller::{ControllerConfig, Feedback, Laws, ModeConfig, Topology};
use contact_core::controller::{Measurement, SensorRange};
use contact_core::plant::{ContactModel, Environment, PlantConfig};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;

/// A stiff, damped surface with fast enough post-contact dynamics to judge growth in seconds.
fn surface() -> Environment<f64> {
    Environment::kelvin_voigt(2e4, 20.0).literal()
}

/// Starts in contact (gap 0, pressing at 0.05 m/s) with a mode machine that enters Transition
/// on the first tick and never reports a contact loss, so the loop stays linear.
fn config(fb: Feedback, k_f: f64, k_v: f64, k_a: f64, dt: f64, duration: f64) -> SimConfig<f64> {
    let mut cfg = paper::<f64>(Surface::Sponge, fb);
    cfg.dt = dt;
    cfg.duration = duration;
    // A fixed rig (not the evolving calibration): J = 0.05 kg m^2, l = 0.31 m, 0.05 N m per
    // command unit, velocity in rad/s, acceleration in g at the tip.
    cfg.plant = PlantConfig {
        environment: surface(),
        gap: 0.0,
        approach_speed: 0.05,
        ..PlantConfig::default()
    };
    cfg.plant.link.inertia = 0.05;
    cfg.plant.link.length = 0.31;
    cfg.plant.actuator.gain = 0.05;
    cfg.plant.sensors.tachometer.gain = 1.0;
    cfg.plant.sensors.accelerometer.gain = 0.31 / 9.80665;
    cfg.plant.sensors.accelerometer.resolution = 0.0;
    cfg.controller = ControllerConfig {
        laws: Laws::analytic(k_f, 500.0, k_v, k_a).unwrap(),
        topology: Topology::Cascade,
        mode: ModeConfig {
            epsilon: 1e-6,
            loss_threshold: 1e-6,
            loss_dwell: 1e9,
            ..ModeConfig::for_force(cfg.force.f_d)
        },
        ..cfg.controller
    };
    cfg
}

/// Near-continuous: 1e-5 s ticks, one RK4 step each, a 20 kHz accelerometer band.
fn continuous(fb: Feedback, k_f: f64, k_v: f64, k_a: f64) -> SimConfig<f64> {
    let mut cfg = config(fb, k_f, k_v, k_a, 1e-5, 3.0);
    cfg.plant.substeps = 1;
    cfg.plant.sensors.accelerometer.bandwidth_hz = 2e4;
    cfg
}

/// The linear link of eq. (1) against a bilateral Kelvin-Voigt surface (eq. (2) for every x,
/// so the tip never separates), with the 2nd-order Butterworth accelerometer band, RK4.
struct LinearLink {
    x: [f64; 4], // θ, θ', y (filtered tip acceleration), y'
    j: f64,
    l: f64,
    k_e: f64,
    b_e: f64,
    wc: f64,
}

impl LinearLink {
    fn deriv(&self, x: &[f64; 4], tau: f64) -> [f64; 4] {
        let f = self.k_e * self.l * x[0] + self.b_e * self.l * x[1];
        let alpha = (tau - self.l * f) / self.j;
        let w = self.wc;
        let ydd = w * w * (self.l * alpha - x[2]) - core::f64::consts::SQRT_2 * w * x[3];
        [x[1], alpha, x[3], ydd]
    }

    fn step(&mut self, tau: f64, h: f64) {
        let add = |a: &[f64; 4], k: &[f64; 4], s: f64| core::array::from_fn(|i| a[i] + s * k[i]);
        let k1 = self.deriv(&self.x, tau);
        let k2 = self.deriv(&add(&self.x, &k1, h / 2.0), tau);
        let k3 = self.deriv(&add(&self.x, &k2, h / 2.0), tau);
        let k4 = self.deriv(&add(&self.x, &k3, h), tau);
        for i in 0..4 {
            self.x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }
}

/// Runs the real controller against the linear link (same read -> update -> hold order as
/// `Simulation`) and returns the peak force error in the last sixth of the run over the peak
/// in its second sixth.
fn growth(cfg: &SimConfig<f64>) -> f64 {
    let p = &cfg.plant;
    let (k_e, b_e) = match p.environment.model {
        ContactModel::KelvinVoigt { k_e, b_e } => (k_e, b_e),
        _ => unreachable!(),
    };
    let mut link = LinearLink {
        x: [0.0, p.approach_speed / p.link.length, 0.0, 0.0],
        j: p.link.inertia,
        l: p.link.length,
        k_e,
        b_e,
        wc: core::f64::consts::TAU * p.sensors.accelerometer.bandwidth_hz,
    };
    let kin = p.kinematics();
    // The unstable side of a bound grows without limit: let the readings grow past the default
    // sensor range rather than fault, so the growth itself is measured.
    let mut controller = cfg.controller;
    controller.sensor_range = SensorRange {
        position: 1e300,
        velocity: 1e300,
        acceleration: 1e300,
        force: 1e300,
    };
    let mut ctl = Controller::<f64>::new(&controller, &kin, cfg.dt).unwrap();
    let n = cfg.ticks();
    let h = cfg.dt / p.substeps as f64;
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for tick in 0..n {
        let x = &link.x;
        let force = p.sensors.force.gain * (k_e * link.l * x[0] + b_e * link.l * x[1]);
        let m = Measurement {
            position: x[0],
            velocity: p.sensors.tachometer.gain * x[1],
            acceleration: p.sensors.accelerometer.gain * x[2] / link.l,
            force,
        };
        let out = ctl.update(&m, cfg.force.f_d);
        assert!(out.mode.in_contact(), "left contact mode at tick {tick}");
        let e = (force - cfg.force.f_d).abs();
        if tick >= n / 6 && tick < n / 3 {
            early = early.max(e);
        } else if tick >= n - n / 6 {
            late = late.max(e);
        }
        let tau = p.actuator.gain * out.command;
        for _ in 0..p.substeps {
            link.step(tau, h);
        }
    }
    late / early
}

fn check(bound: f64, make: impl Fn(f64) -> SimConfig<f64>) {
    let below = growth(&make(0.9 * bound));
    let above = growth(&make(1.1 * bound));
    assert!(below < 0.2, "0.9 x {bound}: late/early {below}");
    assert!(above > 5.0, "1.1 x {bound}: late/early {above}");
}

#[test]
fn eq_23_integral_law() {
    let cfg = continuous(Feedback::Integral, 1.0, 0.0, 0.0);
    let bound = routh_bound_kf(&cfg, &surface()).unwrap().unwrap();
    check(bound, |k| continuous(Feedback::Integral, k, 0.0, 0.0));
}

#[test]
fn eq_19_acceleration_and_velocity_feedback() {
    let (k_v, k_a) = (15.0, 1200.0);
    let cfg = continuous(Feedback::AccelVelocity, 1.0, k_v, k_a);
    let bound = routh_bound_kf(&cfg, &surface()).unwrap().unwrap();
    // The 20 kHz band moves the bound by well under the 10 % margin.
    let band = continuous_bound_kf(&cfg, &surface(), true)
        .unwrap()
        .unwrap();
    assert!((band / bound - 1.0).abs() < 0.01, "{band} {bound}");
    // The acceleration feedback raises the bound above eq. (23)'s (Sec. III).
    let integral = routh_bound_kf(&continuous(Feedback::Integral, 1.0, 0.0, 0.0), &surface());
    assert!(bound > integral.unwrap().unwrap());
    check(bound, |k| continuous(Feedback::AccelVelocity, k, k_v, k_a));
}

#[test]
fn velocity_feedback_bound() {
    let k_v = 20.0;
    let cfg = continuous(Feedback::Velocity, 1.0, k_v, 0.0);
    let bound = routh_bound_kf(&cfg, &surface()).unwrap().unwrap();
    check(bound, |k| continuous(Feedback::Velocity, k, k_v, 0.0));
}

#[test]
fn discrete_bound_at_1_khz() {
    // The real 1 kHz loop (20 RK4 sub-steps, 200 Hz accelerometer) against the bound of the
    // ZOH + Tustin model, for the three feedbacks.
    for (fb, k_v, k_a) in [
        (Feedback::Integral, 0.0, 0.0),
        (Feedback::Velocity, 20.0, 0.0),
        (Feedback::AccelVelocity, 15.0, 1200.0),
    ] {
        let make = |k: f64| config(fb, k, k_v, k_a, 1e-3, 6.0);
        let bound = discrete_bound_kf(&make(1.0), &surface()).unwrap().unwrap();
        let cont = continuous_bound_kf(&make(1.0), &surface(), true)
            .unwrap()
            .unwrap();
        println!("{fb:?}: discrete {bound:.3}, continuous {cont:.3}");
        check(bound, make);
    }
}
