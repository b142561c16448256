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
