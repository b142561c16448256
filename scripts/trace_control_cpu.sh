#!/usr/bin/env bash
# Traces the control CPU with ftrace while the loop runs under load, and writes what delayed
# its wake-ups into docs/realtime.md (between the realtime-trace markers): per pacing sleep
# later than the spin, how much of the latency was the timer interrupt arriving late and how
# much the wait for the CPU after it (and which task held the CPU), and the stretches with no
# event at all on the CPU. The loop: `record_run steel accel_velocity --realtime --cpu 1
# --writer-cpu 0`, beside two CPU-bound processes on CPU 0, as scripts/realtime_load.sh runs it.
# Needs root (tracefs; mounted on /sys/kernel/tracing when it is not) and two CPUs or more;
# the trace is taken in a tracefs instance of its own, removed at the end.
# Usage: bash scripts/trace_control_cpu.sh [seconds]      (default 15)
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-15}"
if ! [[ "$secs" =~ ^[0-9]+$ ]] || [ "$secs" -eq 0 ] || [ "$#" -gt 1 ]; then
  echo "trace_control_cpu.sh: seconds must be a positive whole number, got '$*'" >&2
  exit 2
fi
[ "$(id -u)" = 0 ] || { echo "trace_control_cpu.sh: needs root (tracefs)" >&2; exit 1; }
ncpu="$(nproc)"
[ "$ncpu" -ge 2 ] || { echo "trace_control_cpu.sh: needs two CPUs" >&2; exit 1; }
cpu=$((ncpu - 1))
cargo build --release -p contact-io --example record_run >/dev/null 2>&1 \
  || cargo build --release -p contact-io --example record_run
tracefs=/sys/kernel/tracing
[ -e "$tracefs/instances" ] || mount -t tracefs nodev "$tracefs"
inst="$tracefs/instances/contact-rt-$$"
tmp="$(mktemp -d)"
hogs=()
cleanup() {
  for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -d "$inst" ] && { echo 0 >"$inst/tracing_on"; rmdir "$inst"; } || true
  rm -rf "$tmp"
}
trap cleanup EXIT
mkdir "$inst"
printf '%x\n' $((1 << cpu)) >"$inst/tracing_cpumask"
echo 16384 >"$inst/buffer_size_kb"
for e in sched/sched_switch sched/sched_wakeup timer/hrtimer_start timer/hrtimer_expire_entry \
  irq/irq_handler_entry; do
  echo 1 >"$inst/events/$e/enable"
done
for _ in 1 2; do taskset -c 0 bash -c 'while :; do :; done' & hogs+=("$!"); done
sleep 1
echo 1 >"$inst/tracing_on"
target/release/examples/record_run steel accel_velocity "$tmp/run.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy best_effort --cpu "$cpu" --writer-cpu 0 >"$tmp/run.out" &
pid=$!
wait "$pid"
echo 0 >"$inst/tracing_on"
cat "$inst/trace" >"$tmp/trace"
load="$(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$tmp" "$pid" "$secs" "$cpu" "$load" "$(uname -r)" <<'PY'
import collections, datetime, pathlib, re, sys
tmp, pid, secs, cpu, load, kernel = (pathlib.Path(sys.argv[1]), *sys.argv[2:])
SPIN_US = 250
rx = re.compile(r"^\s*(.+?)-(\d+)\s+\[(\d+)\]\s+(\S+)\s+([\d.]+): (\w+): (.*)$")
pending, sleeps, events, starts, irqs = None, [], [], 0, collections.Counter()
for line in (tmp / "trace").read_text().split("\n"):
    m = rx.match(line)
    if not m:
        continue
    comm, tid, _, _, ts, ev, rest = m.groups()
    ts = float(ts)
    events.append(ts)
    if ev == "irq_handler_entry":
        irqs[re.search(r"name=(\S+)", rest).group(1)] += 1
    if ev == "hrtimer_start" and tid == pid and "function=hrtimer_wakeup" in rest:
        starts += 1
        pending = dict(ptr=re.search(r"hrtimer=(\w+)", rest).group(1),
                       exp=int(re.search(r" expires=(\d+)", rest).group(1)), start=ts)
    elif ev == "hrtimer_expire_entry" and pending and pending["ptr"] in rest:
        pending["late"] = (int(re.search(r"now=(\d+)", rest).group(1)) - pending["exp"]) / 1e3
        pending["fired"], pending["under"] = ts, comm
    elif ev == "sched_switch" and f"next_pid={pid} " in rest and pending and "fired" in pending:
        held = re.search(r"prev_comm=(.*?) prev_pid=", rest).group(1)
        sleeps.append(dict(timer=pending["late"], wait=(ts - pending["fired"]) * 1e6, held=held,
                           under=pending["under"], start=pending["start"]))
        pending = None
out = (tmp / "run.out").read_text()
miss = re.search(r"deadline misses (\d+)", out)
if not sleeps or not miss:
    sys.exit(f"no pacing sleep traced: {out.strip()[-300:]}")
first, last = sleeps[0]["start"], sleeps[-1]["start"]
inrun = [t for t in events if first <= t <= last]
gaps = [(b - a) * 1e3 for a, b in zip(inrun, inrun[1:]) if b - a > 0.0012]
late = [s for s in sleeps if s["timer"] + s["wait"] > SPIN_US]
timer = [s for s in late if s["timer"] >= s["wait"]]
wait = [s for s in late if s["timer"] < s["wait"]]


def names(c):
    return ", ".join(f"`{n}` {k}" for n, k in c.most_common(5)) or "-"


def ms(xs):
    return f"{min(xs):.2f}-{max(xs):.2f} ms" if xs else "-"


phase = collections.Counter(f"{(s['start'] % 0.1) * 1e3:.0f}" for s in timer)
rows = [
    f"| pacing sleeps traced | {len(sleeps)} (the loop's deadline misses: {miss.group(1)}) |",
    f"| pacing sleeps without their timer expiring on CPU {cpu} (a migrated timer would be one) "
    f"| {starts - len(sleeps)} |",
    f"| device interrupts handled on CPU {cpu} | {sum(irqs.values())} ({names(irqs)}) |",
    f"| later than the {SPIN_US} us spin | {len(late)} |",
    f"| ... mostly the timer interrupt arriving late | {len(timer)} (the task running when it "
    f"fired: {names(collections.Counter(s['under'] for s in timer))}) |",
    f"| ... mostly the wait for the CPU after the interrupt | {len(wait)} (the task that held the "
    f"CPU: {names(collections.Counter(s['held'] for s in wait))}) |",
    f"| stretches over 1.2 ms with no event on CPU {cpu} | {len(gaps)} ({ms(gaps)}) |",
    f"| phase within 100 ms of the late interrupts, ms (count) | "
    f"{', '.join(f'{p} ({k})' for p, k in phase.most_common(4)) or '-'} |",
]
block = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/trace_control_cpu.sh {secs}`: ftrace (`sched_switch`, `sched_wakeup`, "
    f"`hrtimer_start`, `hrtimer_expire_entry`, `irq_handler_entry`) on CPU {cpu} while `record_run --realtime --cpu "
    f"{cpu} --writer-cpu 0` ran {secs} s beside two CPU-bound processes on CPU 0, Linux {kernel}, "
    f"load average {load} at the end (the machine shared with other users' builds).",
    "",
    "| | |",
    "|---|---|",
    *rows,
])
sys.path.insert(0, "scripts")
import docblocks
docblocks.replace("docs/realtime.md", "realtime-trace", block + "\n")
print(block)
PY
