//! The tick path of contact-core never touches the heap: a counting global allocator
//! (`allocation-counter`) around the controller + plant loop sees zero allocations.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, pulse, Surface};
use contact_core::sim::Simulation;

#[test]
fn the_counter_sees_heap_use() {
    // Guards the test below against a counter that counts nothing.
    let info = allocation_counter::measure(|| {
        let v: Vec<u64> = (0..100).collect();
        std::hint::black_box(v);
    });
    assert!(info.count_total >= 1);
}

#[test]
fn simulation_ticks_do_not_allocate() {
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            for config in [
                paper::<f64>(surface, feedback),
                pulse::<f64>(surface, feedback),
            ] {
                let mut sim = Simulation::new(&config).unwrap();
                let mut checksum = 0.0;
                let info = allocation_counter::measure(|| {
                    while let Some(r) = sim.step() {
                        checksum += r.output.command;
                    }
                    std::hint::black_box(sim.report());
                });
                assert!(sim.is_done() && checksum.is_finite());
                assert_eq!(
                    info.count_total, 0,
                    "{surface:?} {feedback:?}: {} allocations",
                    info.count_total
                );
            }
        }
    }
}

#[test]
fn f32_ticks_do_not_allocate() {
    let mut sim = Simulation::new(&paper::<f32>(Surface::Steel, Feedback::AccelVelocity)).unwrap();
    let info = allocation_counter::measure(|| while sim.step().is_some() {});
    assert_eq!(info.count_total, 0);
}

/// The Rust side of the Python stepping API: a controller built by `build_controller`, the
/// plant stepped alone, its truth read again through `Sensors::read`, and a state saved and
/// restored every tick (the pickle's path) do not allocate either.
#[test]
fn stepping_pieces_do_not_allocate() {
    use contact_core::plant::Plant;
    use contact_core::rng::Noise;
    let config = pulse::<f64>(Surface::Cardboard, Feedback::AccelVelocity);
    let mut controller = config.build_controller().unwrap();
    let mut plant = Plant::new(&config.plant, config.dt).unwrap();
    let mut noise = Noise::new(config.plant.seed);
    let sensors = config.plant.sensors;
    let length = config.plant.link.length;
    let mut checksum = 0.0;
    let info = allocation_counter::measure(|| {
        for k in 0..config.ticks() {
            let s = *plant.state();
            let m = sensors.read(
                &mut noise,
                s.theta,
                s.omega,
                plant.tip_acceleration(),
                s.f_e,
                length,
            );
            assert_eq!(m, plant.measurement());
            let saved = controller.state();
            controller.restore(&saved);
            let f_d = config.force.at(k as f64 * config.dt);
            let out = controller.update(&m, f_d);
            plant.step(out.command, 0.0);
            checksum += out.command;
        }
    });
    assert!(checksum.is_finite());
    assert_eq!(info.count_total, 0, "{} allocations", info.count_total);
}
