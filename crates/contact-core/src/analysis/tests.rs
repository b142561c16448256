use super::closed::abs;
use super::*;
use crate::controller::{ControllerConfig, Laws};
use crate::filter::TransferFunction;
use crate::plant::{Environment, PlantConfig};
use crate::scenario::{paper, Surface};
use nalgebra::Complex;
use proptest::prelude::*;

fn close(a: Complex<f64>, b: Complex<f64>, tol: f64) -> bool {
    abs(a - b) <= tol * abs(b).max(1e-300)
}

#[test]
fn zoh_free_link_is_the_exact_double_integrator() {
    // Velocity path of k_amp / (J s): k_t k_amp dt / (J (z - 1)), exactly.
    let mut p = PlantConfig::<f64>::default();
    p.sensors.tachometer.gain = 2.5;
    p.actuator.gain = 0.7;
    let dt = 1e-3;
    let zoh = DiscretePlant::zoh(&p, false, dt).unwrap();
    for f in [0.3, 5.0, 80.0, 410.0] {
        let z = plant::unit(f, dt);
        let want = Complex::new(2.5 * 0.7 * dt / p.link.inertia, 0.0) / (z - 1.0);
        assert!(close(zoh.response(Signal::Velocity, f), want, 1e-12), "{f}");
    }
    // Acceleration path: the Butterworth band has unit DC gain, so k_acc k_amp / J at DC.
    let dc = zoh.response(Signal::Acceleration, 1e-6).re;
    assert!((dc - p.sensors.accelerometer.gain * 0.7 / p.link.inertia).abs() < 1e-9);
    assert_eq!(zoh.response(Signal::Force, 3.0), Complex::new(0.0, 0.0));
}

#[test]
fn zoh_contact_matches_the_continuous_contact_mode() {
    // Undamped contact: the ZOH poles are e^{± j w dt}, w = sqrt(l^2 k_e / J).
    let p = PlantConfig::<f64> {
        environment: Environment::kelvin_voigt(2e5, 0.0),
        ..Default::default()
    };
    let dt = 1e-3;
    let zoh = DiscretePlant::zoh(&p, true, dt).unwrap();
    let l = p.link.length;
    let w = libm::sqrt(l * l * 2e5 / p.link.inertia);
    let a = zoh.ad();
    // The link block of A_d is the rotation [[cos, sin/w], [-w sin, cos]].
    assert!((a[(0, 0)] - libm::cos(w * dt)).abs() < 1e-12);
    assert!((a[(0, 1)] - libm::sin(w * dt) / w).abs() < 1e-14);
    assert!((a[(1, 0)] + w * libm::sin(w * dt)).abs() < 1e-9);
}

#[test]
fn first_order_velocity_loop_has_its_closed_form_bandwidth() {
    // G_v = k: T(z) = K dt / (z - p), p = 1 - K dt, K = k k_t k_amp / J. |T| = 1/sqrt(2) at
    // cos(w dt) = (1 + p^2 - 2 (K dt)^2) / (2 p).
    for k in [5.0, 50.0, 300.0] {
        let mut cfg = paper::<f64>(Surface::Sponge, Feedback::Velocity);
        cfg.controller.laws.g_v = TransferFunction::gain(k);
        let p = &cfg.plant;
        let kk = k * p.sensors.tachometer.gain * p.actuator.gain / p.link.inertia;
        let kd = kk * cfg.dt;
        let pole = 1.0 - kd;
        let c = (1.0 + pole * pole - 2.0 * kd * kd) / (2.0 * pole);
        let want = libm::acos(c) / (core::f64::consts::TAU * cfg.dt);
        let got = bandwidth_hz(&cfg, Loop::Velocity).unwrap().unwrap();
        assert!((got / want - 1.0).abs() < 1e-7, "k {k}: {got} vs {want}");
        // and its continuous limit K / (2 pi) for K dt << 1
        if kd < 0.01 {
            assert!((got / (kk / core::f64::consts::TAU) - 1.0).abs() < 0.01);
        }
    }
}

#[test]
fn closed_loops_equal_the_scalar_formulas() {
    // State-space closed loop against T = N / (1 + L) from the plant's ZOH responses and the
    // laws' own frequency responses.
    for topology in [Topology::Cascade, Topology::Parallel] {
        for fb in Feedback::ALL {
            for s in Surface::ALL {
                let mut cfg = paper::<f64>(s, fb);
                cfg.controller.topology = topology;
                let free = DiscretePlant::zoh(&cfg.plant, false, cfg.dt).unwrap();
                let cont = DiscretePlant::zoh(&cfg.plant, true, cfg.dt).unwrap();
                let laws = crate::controller::DiscreteLaws::<f64>::design(&cfg.controller, cfg.dt)
                    .unwrap();
                for f in [0.7, 12.0, 95.0, 333.0] {
                    let g =
                        |l: &crate::controller::DiscreteLaw<f64>| l.frequency_response(f, cfg.dt);
                    let (g_f, g_v, g_a) = (g(&laws.g_f), g(&laws.g_v), g(&laws.g_a));
                    for lp in Loop::ALL {
                        let pl = if lp == Loop::Force { &cont } else { &free };
                        let p_v = pl.response(Signal::Velocity, f);
                        let p_f = pl.response(Signal::Force, f);
                        let num = match lp {
                            Loop::Velocity => g_v * p_v,
                            Loop::Acceleration => g_a * pl.response(Signal::Acceleration, f),
                            Loop::VelocityWithAcceleration => match topology {
                                Topology::Cascade => g_a * g_v * p_v,
                                Topology::Parallel => g_v * p_v,
                            },
                            Loop::Force => g_f * p_f,
                        };
                        let l = open_loop_response(&cfg, lp, f).unwrap();
                        let want = num / (l + 1.0);
                        let got = frequency_response(&cfg, lp, f).unwrap();
                        assert!(
                            close(got, want, 1e-8),
                            "{lp:?} {fb:?} {topology:?} {f}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn force_loop_tracks_at_dc_and_velocity_loop_is_unity() {
    let cfg = paper::<f64>(Surface::Cardboard, Feedback::Integral);
    for lp in [Loop::Force, Loop::Velocity] {
        let g = closed_loop(&cfg, lp).unwrap().dc_gain();
        assert!((g - 1.0).abs() < 1e-9, "{lp:?} {g}");
    }
    // The acceleration loop's DC gain is L0 / (1 + L0), not 1: G_a has no integrator.
    let c = closed_loop(&cfg, Loop::Acceleration).unwrap();
    assert!(c.dc_gain() < 0.99 && c.dc_gain() > 0.5);
}

#[test]
fn routh_known_polynomials() {
    assert!(routh_stable(&[1.0, 6.0, 11.0, 6.0]));
    assert!(routh_stable(&[-1.0, -6.0, -11.0, -6.0]));
    assert!(routh_stable(&[0.0, 0.0, 2.0, 3.0])); // leading zeros
    assert!(routh_stable(&[4.0])); // no roots
    assert!(!routh_stable(&[0.0]));
    assert!(!routh_stable(&[1.0, 1.0, 4.0, 6.0])); // a2 a1 = 4 < a0 = 6
    assert!(!routh_stable(&[1.0, 1.0, 1.0, 1.0])); // (s + 1)(s^2 + 1): marginal
    assert!(!routh_stable(&[1.0, -3.0, 2.0])); // (s - 1)(s - 2)
    assert!(!routh_stable(&[1.0, 0.0, 4.0])); // s^2 + 4
    assert!(!routh_stable(&[1.0, f64::NAN]));
    // (s + 1)^8 stable; (s + 1)^7 (s - 0.1) not; (s + 1)^6 (s^2 - 0.02 s + 1) not.
    let mut p = [0.0; 9];
    for (k, c) in p.iter_mut().enumerate() {
        *c = [1.0, 8.0, 28.0, 56.0, 70.0, 56.0, 28.0, 8.0, 1.0][k];
    }
    assert!(routh_stable(&p));
    let mul = |a: &[f64], b: &[f64]| {
        let mut out = [0.0; 13];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        out
    };
    let s7 = [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 1.0];
    assert!(!routh_stable(&mul(&s7, &[1.0, -0.1])[..9]));
    assert!(routh_stable(&mul(&s7, &[1.0, 0.1])[..9]));
    let s6 = [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0];
    assert!(!routh_stable(&mul(&s6, &[1.0, -0.02, 1.0])[..9]));
    assert!(routh_stable(&mul(&s6, &[1.0, 0.02, 1.0])[..9]));
    assert!(!routh_stable(&[1.0; 14])); // degree 13 > MAX_DEGREE
}

fn analytic(fb: Feedback, topology: Topology, k_v: f64, k_a: f64) -> SimConfig<f64> {
    analytic_kf(48.0, fb, topology, k_v, k_a)
}

fn analytic_kf(k_f: f64, fb: Feedback, topology: Topology, k_v: f64, k_a: f64) -> SimConfig<f64> {
    let mut cfg = paper::<f64>(Surface::Sponge, fb);
    cfg.controller = ControllerConfig {
        laws: Laws::analytic(k_f, 500.0, k_v, k_a).unwrap(),
        topology,
        ..cfg.controller
    };
    cfg
}

#[test]
fn closed_form_bounds_are_eqs_19_and_23() {
    let cfg = analytic(Feedback::Integral, Topology::Cascade, 0.0, 0.0);
    let p = &cfg.plant;
    let (l, j) = (p.link.length, p.link.inertia);
    let kappa = p.actuator.gain * p.sensors.force.gain / l;
    for s in Surface::ALL {
        let env = s.environment::<f64>();
        let (k_e, b_e) = env.linear().unwrap();
        let (ke, be) = (l * l * k_e, l * l * b_e);
        // eq. (23) in joint units
        let want = ke * be / (j * ke - be * be) / kappa;
        let got = routh_bound_kf(&cfg, &env).unwrap().unwrap();
        assert!((got / want - 1.0).abs() < 1e-12, "{got} {want}");
        // eq. (19) with eq. (17)'s k_a = k_amp k_acc k_a, k_v k_a = k_amp k_t k_v k_a
        let c = analytic(Feedback::AccelVelocity, Topology::Cascade, 3.0, 500.0);
        let ka = p.actuator.gain * p.sensors.accelerometer.gain * 500.0;
        let kvka = p.actuator.gain * p.sensors.tachometer.gain * 3.0 * 500.0;
        let want = (kvka + ke) * (ka + be) / (j * ke - be * be - be * ka) / kappa;
        let got = routh_bound_kf(&c, &env).unwrap().unwrap();
        assert!((got / want - 1.0).abs() < 1e-12, "{got} {want}");
        // The characteristic polynomial is eq. (17)'s with those symbols.
        let a = characteristic_polynomial(&c, &env).unwrap();
        let kf = kappa * 48.0;
        let want = [j, ka + be, kvka + kf * be + ke, kf * ke];
        for (x, y) in a.iter().zip(want) {
            assert!((x / y - 1.0).abs() < 1e-12);
        }
    }
    // Unbounded when J k_e <= B_e (B_e + k_a): a heavily damped, soft surface.
    let soft = Environment::kelvin_voigt(10.0, 50.0);
    assert_eq!(routh_bound_kf(&cfg, &soft), Ok(None));
    // Non-analytic laws are refused by name.
    let c = paper::<f64>(Surface::Steel, Feedback::Velocity);
    assert_eq!(
        routh_bound_kf(&c, &c.plant.environment),
        Err(Error::OutOfRange { param: "laws.g_v" })
    );
    let hc = Environment::hertz(1e6, 0.1);
    assert_eq!(
        routh_bound_kf(&cfg, &hc),
        Err(Error::OutOfRange {
            param: "environment.model"
        })
    );
}

#[test]
fn numeric_continuous_bound_equals_the_closed_form() {
    for (fb, top) in [
        (Feedback::Integral, Topology::Cascade),
        (Feedback::Velocity, Topology::Cascade),
        (Feedback::AccelVelocity, Topology::Cascade),
        (Feedback::AccelVelocity, Topology::Parallel),
    ] {
        let cfg = analytic(fb, top, 3.0, 500.0);
        for s in Surface::ALL {
            let env = s.environment::<f64>();
            let want = routh_bound_kf(&cfg, &env).unwrap().unwrap();
            let got = continuous_bound_kf(&cfg, &env, false).unwrap().unwrap();
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "{fb:?} {top:?} {s:?}: {got} {want}"
            );
        }
    }
}

#[test]
fn discrete_bound_converges_to_the_continuous_one() {
    let env = Surface::Sponge.environment::<f64>();
    let mut cfg = analytic(Feedback::Velocity, Topology::Cascade, 20.0, 0.0);
    // A fast accelerometer so the band plays no part at the smallest dt.
    cfg.plant.sensors.accelerometer.bandwidth_hz = 2e4;
    let cont = routh_bound_kf(&cfg, &env).unwrap().unwrap();
    let err = |dt: f64| {
        let mut c = cfg;
        c.dt = dt;
        let d = discrete_bound_kf(&c, &env).unwrap().unwrap();
        (d / cont - 1.0, d)
    };
    let (e3, d3) = err(1e-3);
    let (e4, _) = err(1e-4);
    let (e5, _) = err(1e-5);
    assert!(d3 <= cont, "{d3} {cont}");
    assert!(
        e3.abs() > 10.0 * e5.abs() && e4.abs() < e3.abs(),
        "{e3} {e4} {e5}"
    );
    assert!(e5.abs() < 1e-3, "{e5}");
}

#[test]
fn integrator_pair_is_deflated() {
    // G_f = k_f / s with G_a = k_a / s: z = 1 is an exact, unreachable, unseen eigenvalue; the
    // stability test must ignore it (moderate gains are stable, far too high ones are not).
    let cfg = analytic_kf(10.0, Feedback::AccelVelocity, Topology::Cascade, 3.0, 100.0);
    let c = closed_loop(&cfg, Loop::Force).unwrap();
    let v = c.neutral.unwrap();
    assert!((c.a() * v - v).norm() < 1e-12 * v.norm());
    let r = c.spectral_radius().unwrap();
    assert!(r < 1.0, "{r}");
    // Without the pair (G_a of eq. (24)) nothing is deflated.
    let c24 = closed_loop(
        &paper::<f64>(Surface::Steel, Feedback::AccelVelocity),
        Loop::Force,
    );
    assert!(c24.unwrap().neutral.is_none());
    let hot = analytic_kf(10.0, Feedback::AccelVelocity, Topology::Cascade, 3.0, 1e6);
    assert!(!closed_loop(&hot, Loop::Force).unwrap().is_stable());
}

#[test]
fn loops_reject_a_mismatched_plant_and_bad_configs() {
    let cfg = paper::<f64>(Surface::Steel, Feedback::Velocity);
    let free = DiscretePlant::zoh(&cfg.plant, false, cfg.dt).unwrap();
    let laws = crate::controller::DiscreteLaws::<f64>::design(&cfg.controller, cfg.dt).unwrap();
    assert_eq!(
        ClosedLoop::new(
            &free,
            &laws,
            Feedback::Velocity,
            Topology::Cascade,
            Loop::Force
        ),
        Err(Error::OutOfRange { param: "loop" })
    );
    let mut bad = cfg;
    bad.dt = 0.0;
    assert_eq!(
        bandwidth_hz(&bad, Loop::Velocity).unwrap_err().param(),
        "dt"
    );
    let mut hc = cfg;
    hc.plant.environment = Environment::hertz(1e6, 0.1);
    assert_eq!(
        bandwidth_hz(&hc, Loop::Force).unwrap_err().param(),
        "environment.model"
    );
    assert!(bandwidth_hz(&hc, Loop::Velocity).is_ok());
    for l in Loop::ALL {
        assert_eq!(Loop::from_name(l.name()), Some(l));
    }
}

/// The disturbance path against its continuous form, eq. (22) (integral law alone) and eq. (18)
/// without acceleration feedback, written in this model's constants: with `G_f = k_f / s`,
/// `G_v = k_v`, `J theta'' = k_amp u - l f_e - tau_n - c theta'`, `f_e = l (B_e s + k_e) theta`,
/// `f_f = k_s f_e`, `y_v = k_t s theta`:
/// `f_f / tau_n = -s k_s l E / (s (J s^2 + c s + k_amp k_v k_t s + l^2 E) + k_amp k_f k_s l E)`
/// with `E = B_e s + k_e`. At frequencies far below the sampling rate the discrete loop agrees;
/// at DC the integral law rejects the disturbance completely.
#[test]
fn disturbance_path_matches_eqs_18_and_22() {
    for (feedback, k_v) in [(Feedback::Integral, 0.0), (Feedback::Velocity, 40.0)] {
        let mut cfg = paper::<f64>(Surface::Cardboard, feedback);
        cfg.controller.laws = Laws::analytic(48.0, 0.0, k_v, 0.0).unwrap();
        let p = &cfg.plant;
        let (k_e, b_e) = p.environment.linear().unwrap();
        let (j, l, c) = (p.link.inertia, p.link.length, p.link.friction);
        let (k_amp, k_s, k_t) = (
            p.actuator.gain,
            p.sensors.force.gain,
            p.sensors.tachometer.gain,
        );
        let continuous = |f: f64| {
            let s = Complex::new(0.0, core::f64::consts::TAU * f);
            let env = s * b_e + k_e;
            let num = -(s * env * (k_s * l));
            let den = s * (s * s * j + s * c + s * (k_amp * k_v * k_t) + env * (l * l))
                + env * (k_amp * 48.0 * k_s * l);
            num / den
        };
        for f in [0.5, 1.0, 2.0, 5.0] {
            let d = disturbance_response(&cfg, f).unwrap();
            let want = continuous(f);
            assert!(close(d, want, 0.03), "{feedback:?} {f} Hz: {d} vs {want}");
        }
        let dc = disturbance_response(&cfg, 1e-7).unwrap();
        assert!(abs(dc) < 1e-6 * abs(disturbance_response(&cfg, 5.0).unwrap()));
    }
    let mut cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    cfg.plant.actuator.gain = 0.0;
    assert_eq!(
        disturbance_response(&cfg, 1.0),
        Err(Error::OutOfRange {
            param: "actuator.gain"
        })
    );
}

/// Eq. (18) against eq. (22): the paper reads the added k_v and k_a terms as more damping of
/// the disturbance path. In this model, with the eq. (24) filters on the cardboard, the
/// acceleration feedback raises the path's resonant peak instead (the same disagreement as the
/// f_d pulse of Figs. 9-10 in docs/reproduction.md: G_f enters where the acceleration loop
/// acts). Pinned so a change in the model is noticed; every configuration still rejects a
/// constant disturbance.
#[test]
fn disturbance_peak_with_and_without_acceleration_feedback() {
    let peak = |feedback| {
        let cfg = paper::<f64>(Surface::Cardboard, feedback);
        let dc = abs(disturbance_response(&cfg, 1e-7).unwrap());
        let peak = (1..400)
            .map(|k| abs(disturbance_response(&cfg, k as f64 * 0.5).unwrap()))
            .fold(0.0f64, f64::max);
        (dc, peak)
    };
    let (dc_i, integral) = peak(Feedback::Integral);
    let (dc_b, both) = peak(Feedback::AccelVelocity);
    assert!(dc_i < 1e-6 * integral && dc_b < 1e-6 * both);
    assert!(
        both > integral,
        "accel_velocity {both} vs integral {integral}"
    );
}

/// The robust force loop at the stability map's point k_e = 1e3 * 1e4^(11/16) N/m, zeta =
/// 0.01 * 50^(7/8) (examples/stability_map.rs), with `b_e` moved by `ulps` from its exact bits.
fn map_point_loop(ulps: i64) -> ClosedLoop {
    let k_e = f64::from_bits(0x4121_294a_a67f_5974); // 5.62341325190349e5
    let b_e = f64::from_bits(0x4050_9101_c3b3_aef0); // 66.26573269412233 = 2 zeta sqrt(k_e m)
    assert!((k_e - 1e3 * libm::pow(1e4, 11.0 / 16.0)).abs() <= 1e-9 * k_e);
    let zeta = 0.01 * libm::pow(50.0, 7.0 / 8.0);
    let b_map = 2.0 * zeta * libm::sqrt(k_e * crate::scenario::tip_mass());
    assert!((b_e - b_map).abs() <= 1e-12 * b_e);
    let mut cfg = crate::scenario::robust::<f64>(Surface::Steel);
    let b = f64::from_bits(b_e.to_bits().wrapping_add_signed(ulps));
    cfg.plant.environment = Environment::kelvin_voigt(k_e, b);
    closed_loop(&cfg, Loop::Force).unwrap()
}

#[test]
fn radius_is_right_where_the_unbalanced_qr_misreports_it() {
    // An unbalanced QR iteration reports 2.47 at exactly these bits (and 1.2 to 2.5 at about
    // one b_e in four nearby) for a loop whose radius is 0.96650250600882 (LAPACK's dgeev on
    // the same matrix). The radius is continuous in b_e: every ulp around must agree.
    let r = map_point_loop(0).spectral_radius().unwrap();
    assert!((r - 0.966_502_506_008_82).abs() < 1e-9, "{r}");
    for ulps in -40..=40 {
        let r_near = map_point_loop(ulps).spectral_radius().unwrap();
        assert!((r_near - r).abs() < 1e-9, "{ulps} ulps: {r_near} vs {r}");
    }
}

/// A matrix with known poles: the block-diagonal `J` of five 2 x 2 blocks (a complex pair
/// `rho e^{+- j theta}` as a scaled rotation, or two real poles), hidden by `T J T^-1` with `T
/// = D Q`: `Q` a product of Householder reflections, `D` a diagonal of powers of ten over
/// `10^+-spread`. Returns the matrix and its largest `|pole|`.
fn hidden_poles(
    blocks: &[(bool, f64, f64); 5],
    h: &[[f64; STATES]; 3],
    d: &[f64; STATES],
) -> (Square, f64) {
    let mut j = Square::zeros();
    let mut rho = 0.0f64;
    for (k, &(pair, x, y)) in blocks.iter().enumerate() {
        let i = 2 * k;
        if pair {
            // x: modulus, y: angle in (0, pi).
            let (s, c) = (libm::sin(y), libm::cos(y));
            j[(i, i)] = x * c;
            j[(i, i + 1)] = -x * s;
            j[(i + 1, i)] = x * s;
            j[(i + 1, i + 1)] = x * c;
            rho = rho.max(x);
        } else {
            j[(i, i)] = x;
            j[(i + 1, i + 1)] = y;
            rho = rho.max(x.abs()).max(y.abs());
        }
    }
    let mut q = Square::identity();
    for v in h {
        let u = nalgebra::SVector::<f64, STATES>::from_row_slice(v);
        let n2 = u.norm_squared();
        if n2 > 1e-6 {
            q *= Square::identity() - u * u.transpose() * (2.0 / n2);
        }
    }
    let b = q * j * q.transpose();
    let a = Square::from_fn(|r, c| b[(r, c)] * libm::pow(10.0, d[r] - d[c]));
    (a, rho)
}

fn block() -> impl Strategy<Value = (bool, f64, f64)> {
    prop_oneof![
        (0.0..1.6f64, 0.05..3.1f64).prop_map(|(m, t)| (true, m, t)),
        (-1.6..1.6f64, -1.6..1.6f64).prop_map(|(p, q)| (false, p, q)),
    ]
}

proptest! {
    /// The radius equals the largest |pole| to 1e-11, for stable and unstable matrices, also
    /// under similarity transforms that spread the entries over up to 24 decades (where a QR
    /// iteration on the unbalanced matrix misses it by up to 9e2 relative).
    #[test]
    fn radius_of_hidden_poles(
        blocks in [block(), block(), block(), block(), block()],
        h in proptest::array::uniform3(proptest::array::uniform::<_, STATES>(-1.0..1.0f64)),
        d in proptest::array::uniform::<_, STATES>(-6.0..6.0f64),
    ) {
        let (a, rho) = hidden_poles(&blocks, &h, &d);
        let r = spectral_radius(a);
        prop_assert!(r.is_some_and(|r| (r - rho).abs() <= 1e-11 * rho.max(1.0)), "{r:?} vs {rho}");
    }
}

#[test]
fn radius_of_special_matrices() {
    // Nilpotent (a shift), the zero matrix, a Jordan block, and matrices that are not finite.
    let shift = Square::from_fn(|r, c| if c == r + 1 { 1e3 } else { 0.0 });
    assert_eq!(spectral_radius(shift), Some(0.0));
    assert_eq!(spectral_radius(Square::zeros()), Some(0.0));
    let jordan = Square::from_fn(|r, c| match c.wrapping_sub(r) {
        0 => 0.9,
        1 => 1.0,
        _ => 0.0,
    });
    let r = spectral_radius(jordan).unwrap();
    assert!((r - 0.9).abs() < 0.05, "{r}");
    let mut nan = Square::identity();
    nan[(3, 4)] = f64::NAN;
    assert_eq!(spectral_radius(nan), None);
    nan[(3, 4)] = f64::INFINITY;
    assert_eq!(spectral_radius(nan), None);
}
