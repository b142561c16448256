//! The per-tick channels of a run ([`Trace`]) as plain Rust vectors, filled while the run goes
//! and moved into numpy by the Python `Run` class; no Python involved.

use contact_core::controller::ModeEvent;
use contact_core::sim::TickRecord;

/// Bytes a trace holds per tick: one `f64` per channel, one `u8` for the mode.
pub const BYTES_PER_TICK: usize =
    (CHANNELS.len() - 1) * std::mem::size_of::<f64>() + std::mem::size_of::<u8>();

/// The per-tick channels of a run.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub t: Vec<f64>,
    pub force: Vec<f64>,
    pub force_desired: Vec<f64>,
    pub command: Vec<f64>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub mode: Vec<u8>,
    pub f_e: Vec<f64>,
    pub theta: Vec<f64>,
    pub omega: Vec<f64>,
    pub u_f: Vec<f64>,
    pub u_p: Vec<f64>,
    pub u_v: Vec<f64>,
    pub u_a: Vec<f64>,
    pub events: Vec<(ModeEvent, f64)>,
}

impl Trace {
    /// Room for `n` ticks.
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            t: v(),
            force: v(),
            force_desired: v(),
            command: v(),
            position: v(),
            velocity: v(),
            acceleration: v(),
            mode: Vec::with_capacity(n),
            f_e: v(),
            theta: v(),
            omega: v(),
            u_f: v(),
            u_p: v(),
            u_v: v(),
            u_a: v(),
            events: Vec::new(),
        }
    }

    /// Room for `n` ticks, or the allocation error when this machine cannot hold them (a
    /// `MemoryError` for Python, never an abort).
    pub fn try_with_capacity(n: usize) -> Result<Self, std::collections::TryReserveError> {
        let mut t = Self::default();
        for v in [
            &mut t.t,
            &mut t.force,
            &mut t.force_desired,
            &mut t.command,
            &mut t.position,
            &mut t.velocity,
            &mut t.acceleration,
            &mut t.f_e,
            &mut t.theta,
            &mut t.omega,
            &mut t.u_f,
            &mut t.u_p,
            &mut t.u_v,
            &mut t.u_a,
        ] {
            v.try_reserve_exact(n)?;
        }
        t.mode.try_reserve_exact(n)?;
        Ok(t)
    }

    /// Appends one tick.
    pub fn push(&mut self, r: &TickRecord<f64>) {
        self.t.push(r.t);
        self.force.push(r.measurement.force);
        self.force_desired.push(r.force_desired);
        self.command.push(r.output.command);
        self.position.push(r.measurement.position);
        self.velocity.push(r.measurement.velocity);
        self.acceleration.push(r.measurement.acceleration);
        self.mode.push(r.output.mode.code());
        self.f_e.push(r.truth.f_e);
        self.theta.push(r.truth.theta);
        self.omega.push(r.truth.omega);
        self.u_f.push(r.output.terms.u_f);
        self.u_p.push(r.output.terms.u_p);
        self.u_v.push(r.output.terms.u_v);
        self.u_a.push(r.output.terms.u_a);
        if let Some(e) = r.output.event {
            self.events.push((e, r.t));
        }
    }
}

/// The array attributes of a `Run`.
pub const CHANNELS: [&str; 15] = [
    "t",
    "force",
    "force_desired",
    "command",
    "position",
    "velocity",
    "acceleration",
    "mode",
    "f_e",
    "theta",
    "omega",
    "u_f",
    "u_p",
    "u_v",
    "u_a",
];
