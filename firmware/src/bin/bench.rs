//! The measurement on the target: SysTick steps per controller update and per plant period,
//! with the calibration that turns them into instructions.
//!
//! 1. `calibration`: the SysTick steps of a loop of known length (`instructions`), and
//!    `overhead`: the steps of reading SysTick itself (`n` empty brackets).
//! 2. `cost`, for each of the nine paper configurations (three surfaces x three feedbacks): the
//!    loop of `Simulation::step` written out so SysTick can bracket `Controller::update` and the
//!    plant period separately: SysTick steps summed over free-motion and in-contact ticks.
//! 3. `stack`: the stack high-water mark of all of it.
//!
//! The program prints steps, not instructions: the mean instructions of an update are
//! `(free_steps / free_n - overhead steps / n) * instructions / steps` (about 40 instructions a
//! step under QEMU's `-icount shift=0`), which the host computes (`scripts/embedded.sh`, the
//! table of docs/embedded.md).
//!
//! Built with the `release` profile (speed), as a deployed controller would be; the
//! self-contained run with its hash is `steel`.
//!
//! Every line of output is `key=value` pairs; `f32`s are printed as their bits.

#![no_std]
#![no_main]

use contact_core::controller::{Controller, Feedback, Measurement, Mode, Output};
use contact_core::plant::Plant;
use contact_core::scenario::{self, Surface};
use contact_core::sim::SimConfig;
use contact_firmware::console::Console;
use contact_firmware::count::{self, Counter};
use contact_firmware::{exit, stack};
use cortex_m_rt::entry;

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    exit(false)
}
#[cfg(feature = "panic-never")]
use panic_never as _;

/// Length of every run on the target, s.
const DURATION: f64 = 0.5;
/// Iterations of the calibration loop (two instructions each).
const CALIBRATION: u32 = 100_000;

#[entry]
fn main() -> ! {
    stack::paint();
    let mut out = Console::new();
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let counter = Counter::new(peripherals.SYST);

    let steps = count::calibrate(&counter, CALIBRATION);
    out.str("calibration")
        .kv("instructions", 2 * u64::from(CALIBRATION))
        .kv("steps", u64::from(steps))
        .str("\n");

    // Steps of an empty bracket: the cost of reading SysTick itself.
    let mut empty = 0u64;
    for _ in 0..1000 {
        let t = counter.now();
        empty += u64::from(counter.since(t));
    }
    out.str("overhead")
        .kv("n", 1000)
        .kv("steps", empty)
        .str("\n");

    for surface in [Surface::Sponge, Surface::Cardboard, Surface::Steel] {
        for feedback in Feedback::ALL {
            cost(
                &mut out,
                &counter,
                surface,
                feedback.name(),
                config(surface, feedback),
            );
        }
    }
    // The robust preset (its impact phase and least time to post-contact included) on each
    // surface, as a fourth configuration.
    for surface in [Surface::Sponge, Surface::Cardboard, Surface::Steel] {
        let mut c = scenario::robust::<f32>(surface);
        c.duration = DURATION;
        cost(&mut out, &counter, surface, "robust", c);
    }
    out.str("stack")
        .kv("high_water", stack::high_water() as u64)
        .kv("room", stack::room() as u64)
        .str("\n");
    out.str("done\n");
    exit(true)
}

fn config(surface: Surface, feedback: Feedback) -> SimConfig<f32> {
    let mut c = scenario::paper::<f32>(surface, feedback);
    c.duration = DURATION;
    c
}

/// One control tick of the controller alone, kept out of line so its instructions can be
/// bracketed (and found in the ELF for the instruction mix).
#[inline(never)]
fn controller_tick(c: &mut Controller<f32>, m: &Measurement<f32>, f_d: f32) -> Output<f32> {
    c.update(m, f_d)
}

/// One plant period, out of line like [`controller_tick`].
#[inline(never)]
fn plant_period(p: &mut Plant<f32>, command: f32) -> Measurement<f32> {
    p.step(command, 0.0)
}

/// The loop of `Simulation::step` (no disturbance, no metrics), with SysTick around
/// the controller update and around the plant period.
#[inline(never)]
fn cost(out: &mut Console, counter: &Counter, surface: Surface, label: &str, cfg: SimConfig<f32>) {
    let kinematics = cfg.plant.kinematics();
    let (Ok(mut plant), Ok(mut controller)) = (
        Plant::new(&cfg.plant, cfg.dt as f32),
        Controller::new(&cfg.controller, &kinematics, cfg.dt),
    ) else {
        out.str("error refused ").str(surface.name()).str("\n");
        return;
    };
    let (mut free, mut contact, mut period) = ([0u64; 2], [0u64; 2], [0u64; 2]);
    let mut measurement = plant.measurement();
    for _ in 0..cfg.ticks() {
        let t = counter.now();
        let output = controller_tick(&mut controller, &measurement, cfg.force.f_d);
        let steps = u64::from(counter.since(t));
        let bucket = if output.mode == Mode::Free {
            &mut free
        } else {
            &mut contact
        };
        bucket[0] += 1;
        bucket[1] += steps;
        let t = counter.now();
        measurement = plant_period(&mut plant, output.command);
        period[0] += 1;
        period[1] += u64::from(counter.since(t));
    }
    out.str("cost surface=")
        .str(surface.name())
        .str(" feedback=")
        .str(label)
        .kv("free_n", free[0])
        .kv("free_steps", free[1])
        .kv("contact_n", contact[0])
        .kv("contact_steps", contact[1])
        .kv("plant_n", period[0])
        .kv("plant_steps", period[1])
        .str("\n");
}
