//! Same configuration and seed: bit-identical traces. A different seed (with noise on) differs.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{SimConfig, Simulation, TickRecord};

fn trace(config: &SimConfig<f64>) -> Vec<TickRecord<f64>> {
    let mut sim = Simulation::new(config).unwrap();
    let mut out = Vec::new();
    sim.run(|r| out.push(*r));
    out
}

fn bits(r: &TickRecord<f64>) -> [u64; 8] {
    let m = &r.measurement;
    [
        m.position,
        m.velocity,
        m.acceleration,
        m.force,
        r.output.command,
        r.truth.f_e,
        r.truth.theta,
        r.output.terms.u_f,
    ]
    .map(f64::to_bits)
}

fn noisy(seed: u64) -> SimConfig<f64> {
    let mut c = paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity);
    c.plant.seed = seed;
    c.plant.sensors.force.noise = 0.02;
    c.plant.sensors.tachometer.noise = 1e-4;
    c.plant.sensors.accelerometer.noise = 0.01;
    c
}

#[test]
fn same_configuration_and_seed_give_bit_identical_traces() {
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            let c = paper::<f64>(surface, feedback);
            let (a, b) = (trace(&c), trace(&c));
            assert_eq!(a.len(), b.len());
            assert!(a
                .iter()
                .zip(&b)
                .all(|(x, y)| bits(x) == bits(y) && x.output.mode == y.output.mode));
        }
    }
    let (a, b) = (trace(&noisy(7)), trace(&noisy(7)));
    assert!(a.iter().zip(&b).all(|(x, y)| bits(x) == bits(y)));
}

#[test]
fn a_different_seed_gives_a_different_noisy_trace() {
    let (a, b) = (trace(&noisy(7)), trace(&noisy(8)));
    assert!(a.iter().zip(&b).any(|(x, y)| bits(x) != bits(y)));
    // Noise off by default: the seed then changes nothing.
    let mut quiet = paper::<f64>(Surface::Steel, Feedback::Velocity);
    let q1 = trace(&quiet);
    quiet.plant.seed = 99;
    assert!(trace(&quiet)
        .iter()
        .zip(&q1)
        .all(|(x, y)| bits(x) == bits(y)));
}

#[test]
fn a_cloned_simulation_continues_identically() {
    let mut a = Simulation::new(&noisy(3)).unwrap();
    for _ in 0..137 {
        a.step();
    }
    let mut b = a.clone();
    while let (Some(x), Some(y)) = (a.step(), b.step()) {
        assert_eq!(bits(&x), bits(&y));
    }
}
