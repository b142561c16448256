//! What a recording must say consistently about itself: a file whose every CRC checks can
//! still lie (rewritten, spliced, edited by hand). Each check names what is inconsistent and
//! where; the reader then keeps the consistent prefix of the ticks and reads the file as not
//! complete.
//!
//! - The summary's statistics count what the file holds (messages per channel, channels,
//!   schemas, metadata, the first and last log time).
//! - The configuration's period `dt` and the run metadata's agree.
//! - Tick numbers start at 0 and are consecutive (with gaps only as large as the records the
//!   run dropped), each tick's `t` is its tick's time (`dt` apart from the first), and ground
//!   truth is in every state message or in none.
//! - Every mode event is at a recorded tick, with that tick's time and the modes before and
//!   after it; every change of mode between two ticks has its event.
//! - Diagnostics go forward in ticks, their `dropped_records` never decreases, the final one
//!   is the last, and it counts the ticks the file holds.

use super::{RecordedRun, Scan};
use crate::recorder::schema::parse_number;
use contact_core::controller::Mode;
use std::collections::BTreeMap;

/// Note damage (the first one found is the one reported).
fn note(damage: &mut Option<String>, what: impl FnOnce() -> String) {
    damage.get_or_insert_with(what);
}

/// The summary's statistics against what the scan found.
pub(super) fn statistics(scan: &mut Scan) {
    let Some(s) = scan.statistics.clone() else {
        return;
    };
    let mut counted: BTreeMap<u16, u64> = BTreeMap::new();
    for m in &scan.messages {
        *counted.entry(m.channel).or_default() += 1;
    }
    let held = scan.messages.len() as u64;
    let mismatch = |what: &str, said: u64, held: u64| {
        format!("the summary's statistics count {said} {what}, the file holds {held}")
    };
    if s.message_count != held {
        scan.damage(|| mismatch("messages", s.message_count, held));
    }
    for id in s.channel_message_counts.keys().chain(counted.keys()) {
        let said = s.channel_message_counts.get(id).copied().unwrap_or(0);
        let held = counted.get(id).copied().unwrap_or(0);
        if said != held {
            let topic = scan.channels.get(id).cloned().unwrap_or_default();
            scan.damage(|| mismatch(&format!("messages on channel {id} `{topic}`"), said, held));
        }
    }
    let channels = scan.channels.len() as u64;
    if u64::from(s.channel_count) != channels {
        scan.damage(|| mismatch("channels", s.channel_count.into(), channels));
    }
    let schemas = scan.schemas.len() as u64;
    if u64::from(s.schema_count) != schemas {
        scan.damage(|| mismatch("schemas", s.schema_count.into(), schemas));
    }
    let metadata = u64::from(scan.metadata_records);
    if u64::from(s.metadata_count) != metadata {
        scan.damage(|| mismatch("metadata records", s.metadata_count.into(), metadata));
    }
    let first = scan.messages.iter().map(|m| m.log_time).min();
    let last = scan.messages.iter().map(|m| m.log_time).max();
    if let (Some(first), Some(last)) = (first, last) {
        if (s.message_start_time, s.message_end_time) != (first, last) {
            scan.damage(|| {
                format!(
                    "the summary's statistics give log times {}..{} ns, the messages {first}..{last} ns",
                    s.message_start_time, s.message_end_time
                )
            });
        }
    }
}

/// The run's period: the configuration's, checked against the run metadata's.
fn period(run: &RecordedRun, damage: &mut Option<String>) -> Option<f64> {
    let config = run
        .config_json
        .as_deref()
        .and_then(|j| serde_json::from_str::<serde_json::Value>(j).ok())
        .and_then(|v| v.get("dt").and_then(parse_number));
    let meta = run.metadata.get("dt").map(|s| (s, s.parse::<f64>().ok()));
    match (config, meta) {
        (_, Some((text, None))) => {
            note(damage, || {
                format!("the run metadata's `dt` is not a number: `{text}`")
            });
        }
        (Some(c), Some((_, Some(m)))) if c.to_bits() != m.to_bits() => {
            note(damage, || {
                format!("the run metadata's dt = {m:?} contradicts the configuration's dt = {c:?}")
            });
        }
        _ => {}
    }
    config
        .or(meta.and_then(|(_, m)| m))
        .filter(|dt| dt.is_finite() && *dt > 0.0)
}

/// The ticks: keeps the consistent prefix.
fn ticks(run: &mut RecordedRun, truth: &[bool], dt: Option<f64>, damage: &mut Option<String>) {
    let dropped = run.dropped_records;
    let mut skipped = 0u64;
    let mut keep = run.ticks.len();
    for (i, r) in run.ticks.iter().enumerate() {
        let at = || format!("state message {i} (tick {})", r.tick);
        let bad = if i == 0 {
            (r.tick > dropped).then(|| format!("{}: the first tick is not 0", at()))
        } else {
            let prev = run.ticks[i - 1].tick;
            skipped += r.tick.saturating_sub(prev + 1);
            if r.tick <= prev {
                Some(format!("{}: tick {} after tick {prev}", at(), r.tick))
            } else if skipped > dropped {
                Some(format!(
                    "{}: ticks {}..{} are missing (the run dropped {dropped} records)",
                    at(),
                    prev + 1,
                    r.tick - 1
                ))
            } else {
                None
            }
        };
        let bad = bad.or_else(|| {
            let dt = dt?;
            let first = &run.ticks[0];
            let expected = first.t + (r.tick - first.tick) as f64 * dt;
            // Half a period: a clock of the device (serial rigs) need not add up bit for bit.
            // A NaN time is never within it.
            let within = (r.t - expected).abs() <= 0.5 * dt;
            (!within).then(|| {
                format!(
                    "{}: t = {} s, tick and dt = {dt} s give {expected} s",
                    at(),
                    r.t
                )
            })
        });
        let bad = bad.or_else(|| {
            (truth[i] != truth[0]).then(|| {
                format!(
                    "{}: ground truth {} while the first state message {} it",
                    at(),
                    if truth[i] { "present" } else { "missing" },
                    if truth[0] { "has" } else { "lacks" }
                )
            })
        });
        if let Some(b) = bad {
            note(damage, || b);
            keep = i;
            break;
        }
    }
    run.ticks.truncate(keep);
    run.has_truth = !run.ticks.is_empty() && truth[..keep].iter().all(|t| *t);
}

/// The mode events against the ticks.
fn events(run: &mut RecordedRun, damage: &mut Option<String>) {
    let Some(last) = run.ticks.last().map(|r| r.tick) else {
        return;
    };
    // Events past the kept ticks belong to the part of the file that is not read.
    run.events.retain(|e| e.event.tick <= last);
    let lossless = run.dropped_records == 0;
    let find = |tick: u64| {
        run.ticks
            .binary_search_by_key(&tick, |r| r.tick)
            .ok()
            .map(|i| (i, &run.ticks[i]))
    };
    let mut prev_tick = None;
    for (k, e) in run.events.iter().enumerate() {
        let ev = &e.event;
        let at = || format!("mode event {k} (tick {})", ev.tick);
        if prev_tick.is_some_and(|p| ev.tick <= p) {
            note(damage, || format!("{}: not after the previous event", at()));
            return;
        }
        prev_tick = Some(ev.tick);
        let Some((i, r)) = find(ev.tick) else {
            if lossless {
                note(damage, || format!("{}: no state message at its tick", at()));
            }
            continue;
        };
        let before = i.checked_sub(1).map(|j| &run.ticks[j]);
        let wrong = if e.t.to_bits() != r.t.to_bits() {
            Some(format!("t = {} s, its tick's is {} s", e.t, r.t))
        } else if r.output.mode != ev.to {
            Some(format!(
                "to {} but the tick is in {}",
                ev.to.name(),
                r.output.mode.name()
            ))
        } else if before.is_some_and(|b| b.tick + 1 == r.tick && b.output.mode != ev.from) {
            let b = before.map_or(Mode::Free, |b| b.output.mode);
            Some(format!(
                "from {} but the tick before is in {}",
                ev.from.name(),
                b.name()
            ))
        } else {
            None
        };
        if let Some(w) = wrong {
            note(damage, || format!("{}: {w}", at()));
            return;
        }
    }
    if !lossless {
        return;
    }
    for w in run.ticks.windows(2) {
        if w[0].output.mode != w[1].output.mode
            && !run.events.iter().any(|e| e.event.tick == w[1].tick)
        {
            note(damage, || {
                format!(
                    "tick {}: the mode changes from {} to {} without a mode event",
                    w[1].tick,
                    w[0].output.mode.name(),
                    w[1].output.mode.name()
                )
            });
            return;
        }
    }
}

/// The diagnostics against each other and the ticks.
fn diagnostics(run: &RecordedRun, held: usize, damage: &mut Option<String>) {
    let n = run.diagnostics.len();
    for (k, d) in run.diagnostics.iter().enumerate() {
        let at = || format!("diagnostics message {k} (tick {})", d.tick);
        if !matches!(d.kind.as_str(), "periodic" | "fault" | "final") {
            note(damage, || format!("{}: unknown kind `{}`", at(), d.kind));
            return;
        }
        if d.kind == "final" && k + 1 != n {
            note(damage, || {
                format!("{}: a final diagnostics message before the last", at())
            });
            return;
        }
        if let Some(p) = k.checked_sub(1).map(|j| &run.diagnostics[j]) {
            if d.tick < p.tick {
                note(damage, || format!("{}: after one at tick {}", at(), p.tick));
                return;
            }
            if d.dropped < p.dropped {
                note(damage, || {
                    format!(
                        "{}: dropped_records = {} after {} (a count never decreases)",
                        at(),
                        d.dropped,
                        p.dropped
                    )
                });
                return;
            }
        }
    }
    let Some(fin) = run.diagnostics.last().filter(|d| d.kind == "final") else {
        return;
    };
    let held = held as u64;
    // Every tick run is a state message in the file, or a record the run dropped.
    if held > fin.tick || held + fin.dropped < fin.tick {
        note(damage, || {
            format!(
                "the final diagnostics count {} ticks and {} dropped records, the file holds \
                 {held} state messages",
                fin.tick, fin.dropped
            )
        });
    }
}

/// Every check of the run read from the file (see the module docs); `truth` says which state
/// messages carried ground truth.
pub(super) fn run(run: &mut RecordedRun, truth: &[bool]) {
    let mut damage = run.damage.take();
    // The ticks first: their damage names the message where it is.
    let held = run.ticks.len();
    let dt = period(run, &mut damage);
    ticks(run, truth, dt, &mut damage);
    events(run, &mut damage);
    diagnostics(run, held, &mut damage);
    run.damage = damage;
}
