//! The measurement on the target: SysTick steps per controller update and per plant period,
//! with the calibration that turns them into instructions, and the exact instruction count of
//! every single update.
//!
//! 1. `calibration`: the SysTick steps of a loop of known length (`instructions`), and
//!    `overhead`: the steps of reading SysTick itself (`n` empty brackets) and the exact length
//!    of an empty bracket (`exact`, instructions).
//! 2. `cost`, for each configuration of [`run`] (the paper's nine, three surfaces x three
//!    feedbacks; the robust preset on each surface; the robust preset with the loop-gain
//!    estimate): the loop of `Simulation::step` written out so SysTick can bracket
//!    `Controller::update` and the plant period separately: SysTick steps summed over
//!    free-motion and in-contact ticks. Then the same run again (it is deterministic), in
//!    which before each tick's update a copy of the controller runs the same update once from
//!    each start phase of a SysTick step ([`Counter::anchor`], [`count::delay`]):
//!    the steps summed over the phases are the bracket's exact length in instructions
//!    ([`count`] explains why), of which the line gives the sum and the largest, with its tick,
//!    in free motion and in contact (`contact_exact`, `contact_exact_max`,
//!    `contact_exact_max_tick`).
//! 3. `stack`: the stack high-water mark of all of it.
//!
//! The program prints steps, not instructions: the mean instructions of an update are
//! `(free_steps / free_n - overhead steps / n) * instructions / steps` (about 40 instructions a
//! step under QEMU's `-icount shift=0`), and the worst single update is
//! `free_exact_max - exact` (in contact: `contact_exact_max - exact`), which the host computes
//! (`scripts/embedded.sh`, the table of docs/embedded.md).
//!
//! Built with the `release` profile (speed), as a deployed controller would be; the
//! self-contained run with its hash is `steel`.
//!
//! Every line of output is `key=value` pairs; `f32`s are printed as their bits.

#![no_std]
#![no_main]

use contact_core::calibration;
use contact_core::controller::{Controller, Feedback, Measurement, Mode, Output};
use contact_core::plant::Plant;
use contact_core::scenario::{self, Surface};
use contact_core::sim::SimConfig;
use contact_firmware::console::Console;
use contact_firmware::count::{self, Counter};
use contact_firmware::{args, exit, stack};
use cortex_m_rt::{entry, exception};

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
/// The configurations of [`run`].
const RUNS: usize = 13;
/// The loop-gain estimate's window in the configuration that has it, s.
const GAIN_WINDOW: f64 = 0.01;

/// SysTick wakes [`Counter::anchor`]'s `wfi`; nothing to do.
#[exception]
fn SysTick() {}

#[entry]
fn main() -> ! {
    stack::paint();
    let mut out = Console::new();
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let mut counter = Counter::new(peripherals.SYST);
    // The exact counts run every update STEP times more; a trace of every instruction (the
    // instruction mix) does without them.
    let exact = !args::given("no-exact");

    let steps = count::calibrate(&counter, CALIBRATION);
    out.str("calibration")
        .kv("instructions", 2 * u64::from(CALIBRATION))
        .kv("steps", u64::from(steps))
        .str("\n");

    // Steps of an empty bracket: the cost of reading SysTick itself; and its exact length.
    let mut empty = 0u64;
    for _ in 0..1000 {
        let t = counter.now();
        empty += u64::from(counter.since(t));
    }
    out.str("overhead").kv("n", 1000).kv("steps", empty);
    if exact {
        let mut sum = 0u64;
        for phase in 0..count::STEP {
            counter.anchor();
            count::delay(phase);
            let t = counter.now();
            sum += u64::from(counter.since(t));
        }
        out.kv("exact", sum);
    }
    out.str("\n");

    for i in 0..RUNS {
        let (surface, label, config) = run(i);
        cost(&mut out, &mut counter, surface, label, config, exact);
    }
    out.str("stack")
        .kv("high_water", stack::high_water() as u64)
        .kv("room", stack::room() as u64)
        .str("\n");
    out.str("done\n");
    exit(true)
}

/// Configuration `i` of the [`RUNS`], its surface and its label (the feedback's name for the
/// paper's nine): the paper's configurations (surface-major), then the robust preset (as
/// `scenario::robust` defines it) on each surface, then on steel the robust preset with the
/// loop-gain estimate at the rig's nominal loop gain and tip momentum. Built one at a time,
/// out of line, so the program holds one copy of each scenario's construction.
#[inline(never)]
fn run(i: usize) -> (Surface, &'static str, SimConfig<f32>) {
    let surface = Surface::ALL[i / 3 % 3];
    let (surface, label, mut c) = if i < 9 {
        let feedback = Feedback::ALL[i % 3];
        let c = scenario::paper::<f32>(surface, feedback);
        (surface, feedback.name(), c)
    } else {
        let estimate = i >= 12;
        let surface = if estimate {
            Surface::Steel
        } else {
            Surface::ALL[i % 3]
        };
        let mut c = scenario::robust::<f32>(surface);
        if !estimate {
            (surface, "robust", c)
        } else {
            // The force sensor's gain k_s is 1 on the calibrated rig.
            c.controller.gain_window = GAIN_WINDOW;
            c.controller.loop_gain = calibration::AMPLIFIER_GAIN / calibration::LINK_LENGTH;
            c.controller.loop_momentum =
                calibration::tip_mass() * calibration::LINK_LENGTH / calibration::TACHOMETER_GAIN;
            (surface, "robust_estimate", c)
        }
    };
    c.duration = DURATION;
    (surface, label, c)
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

/// One [`controller_tick`] between two SysTick reads, out of line, so that nothing but the call
/// (its argument set-up, the call, the update, the return) lands between the reads: inlined
/// into a loop, the compiler schedules the loop's own bookkeeping between them. The SysTick
/// steps of the bracket.
#[inline(never)]
fn timed_tick(
    counter: &Counter,
    c: &mut Controller<f32>,
    m: &Measurement<f32>,
    f_d: f32,
    steps: &mut u32,
) -> Output<f32> {
    let t = counter.now();
    // Returned as it comes: the update writes it where the caller wants it, no copy.
    let output = controller_tick(c, m, f_d);
    *steps = counter.since(t);
    output
}

/// The exact length in instructions of the bracket of [`timed_tick`] around one update of a
/// copy of `c`: its SysTick steps summed over the [`count::STEP`] start phases.
#[inline(never)]
fn exact_tick(counter: &mut Counter, c: &Controller<f32>, m: &Measurement<f32>, f_d: f32) -> u32 {
    let mut sum = 0;
    for phase in 0..count::STEP {
        let mut copy = c.clone();
        counter.anchor();
        count::delay(phase);
        let mut steps = 0;
        let output = timed_tick(counter, &mut copy, m, f_d, &mut steps);
        core::hint::black_box(&output);
        sum += steps;
    }
    sum
}

/// Per phase (free motion, contact): ticks, SysTick steps, and from the second pass the exact
/// instructions summed, the largest exact count and its tick.
#[derive(Default)]
struct Bucket {
    n: u64,
    steps: u64,
    exact: u64,
    max: u32,
    max_tick: u64,
}

impl Bucket {
    /// The bucket of a tick that ended in `mode`.
    fn of<'a>(free: &'a mut Self, contact: &'a mut Self, mode: Mode) -> &'a mut Self {
        if mode == Mode::Free {
            free
        } else {
            contact
        }
    }
}

/// The loop of `Simulation::step` (no disturbance, no metrics) twice from the start: first
/// with SysTick around the controller update and around the plant period; then, when `exact`,
/// with the exact count of each update ([`exact_tick`]), which anchors every tick to the
/// SysTick wrap, so it cannot share the first pass (whose sums need the start phases to vary).
/// The two passes compute the same ticks: the run is deterministic.
#[inline(never)]
fn cost(
    out: &mut Console,
    counter: &mut Counter,
    surface: Surface,
    label: &str,
    cfg: SimConfig<f32>,
    exact: bool,
) {
    let (mut free, mut contact, mut period) = (Bucket::default(), Bucket::default(), [0u64; 2]);
    let built = pass(counter, &cfg, false, &mut free, &mut contact, &mut period)
        && (!exact || pass(counter, &cfg, true, &mut free, &mut contact, &mut period));
    if !built {
        out.str("error refused ").str(surface.name()).str("\n");
        return;
    }
    out.str("cost surface=")
        .str(surface.name())
        .str(" feedback=")
        .str(label);
    fields(out, "free", &free, exact);
    fields(out, "contact", &contact, exact);
    out.kv("plant_n", period[0])
        .kv("plant_steps", period[1])
        .str("\n");
}

/// The `cost` line's fields of one bucket (`name` is `free` or `contact`).
#[inline(never)]
fn fields(out: &mut Console, name: &str, b: &Bucket, exact: bool) {
    let all = [
        ("_n=", b.n),
        ("_steps=", b.steps),
        ("_exact=", b.exact),
        ("_exact_max=", u64::from(b.max)),
        ("_exact_max_tick=", b.max_tick),
    ];
    let shown = if exact { &all[..] } else { &all[..2] };
    for (key, v) in shown {
        out.str(" ").str(name).str(key).dec(*v);
    }
}

/// One pass of [`cost`] with its own plant and controller (out of line, so the two passes'
/// plants and controllers never share the stack); false when either refuses `cfg`.
#[inline(never)]
fn pass(
    counter: &mut Counter,
    cfg: &SimConfig<f32>,
    exact: bool,
    free: &mut Bucket,
    contact: &mut Bucket,
    period: &mut [u64; 2],
) -> bool {
    let kinematics = cfg.plant.kinematics();
    let (Ok(mut plant), Ok(mut controller)) = (
        Plant::new(&cfg.plant, cfg.dt as f32),
        Controller::new(&cfg.controller, &kinematics, cfg.dt),
    ) else {
        return false;
    };
    let mut measurement = plant.measurement();
    for tick in 0..cfg.ticks() {
        if exact {
            let exact = exact_tick(counter, &controller, &measurement, cfg.force.f_d);
            let output = controller_tick(&mut controller, &measurement, cfg.force.f_d);
            let bucket = Bucket::of(free, contact, output.mode);
            bucket.exact += u64::from(exact);
            if exact > bucket.max {
                bucket.max = exact;
                bucket.max_tick = tick;
            }
            measurement = plant_period(&mut plant, output.command);
            continue;
        }
        let mut steps = 0;
        let output = timed_tick(
            counter,
            &mut controller,
            &measurement,
            cfg.force.f_d,
            &mut steps,
        );
        let steps = u64::from(steps);
        let bucket = Bucket::of(free, contact, output.mode);
        bucket.n += 1;
        bucket.steps += steps;
        let t = counter.now();
        measurement = plant_period(&mut plant, output.command);
        period[0] += 1;
        period[1] += u64::from(counter.since(t));
    }
    true
}
