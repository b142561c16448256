//! The plant's sub-steps per period are a discretisation, not part of the model: each of the
//! nine paper runs at the rig's 20 sub-steps ends with the verdict of 80 sub-steps (the
//! reference) and within a small relative error of its peak force and contact oscillation
//! frequency; 10 sub-steps are further from the reference than 20 over the nine runs.

use contact_core::controller::Feedback;
use contact_core::metrics::{Report, Verdict};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::Simulation;

/// The reference sub-step count.
const REFERENCE: u32 = 80;
/// Largest relative peak-force error at the rig's sub-steps (a margin of a few times over the
/// worst run, steel with velocity feedback).
const PEAK_TOL: f64 = 1e-4;
/// Largest relative oscillation-frequency error at the rig's sub-steps (the worst run is
/// further inside it).
const FREQ_TOL: f64 = 1e-4;

fn run(surface: Surface, feedback: Feedback, substeps: u32) -> Report<f64> {
    let mut cfg = paper::<f64>(surface, feedback);
    cfg.plant.substeps = substeps;
    Simulation::new(&cfg)
        .expect("the paper's run is valid")
        .run(|_| ())
}

/// Relative peak-force and frequency errors of `r` against `reference` (frequency 0 when
/// neither oscillates).
fn errors(r: &Report<f64>, reference: &Report<f64>) -> (f64, f64) {
    let peak = (r.peak_force / reference.peak_force - 1.0).abs();
    let freq = match (r.oscillation_hz, reference.oscillation_hz) {
        (Some(a), Some(b)) => (a / b - 1.0).abs(),
        (None, None) => 0.0,
        (a, b) => panic!("one run oscillates, the other not: {a:?} vs {b:?}"),
    };
    (peak, freq)
}

#[test]
fn the_rigs_substeps_agree_with_the_reference_on_every_paper_run() {
    let rig = paper::<f64>(Surface::Steel, Feedback::Integral)
        .plant
        .substeps;
    assert_eq!(rig, 20, "the rig's sub-steps, as the module docs say");
    let (mut sum_rig, mut sum_coarse) = (0.0, 0.0);
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            let reference = run(surface, feedback, REFERENCE);
            let at_rig = run(surface, feedback, rig);
            let coarse = run(surface, feedback, rig / 2);
            let name = format!("{} {}", surface.name(), feedback.name());
            assert_eq!(at_rig.verdict, reference.verdict, "{name}");
            assert_ne!(reference.verdict, Verdict::Fault, "{name}");
            let (peak, freq) = errors(&at_rig, &reference);
            assert!(peak < PEAK_TOL, "{name}: peak force off by {peak:.2e}");
            assert!(freq < FREQ_TOL, "{name}: frequency off by {freq:.2e}");
            let (peak_coarse, freq_coarse) = errors(&coarse, &reference);
            sum_rig += peak + freq;
            sum_coarse += peak_coarse + freq_coarse;
        }
    }
    assert!(sum_coarse > sum_rig, "{sum_coarse:.2e} vs {sum_rig:.2e}");
}
