#!/usr/bin/env bash
# Measures the 1 kHz loop under load beside cyclictest (rt-tests), the standard tool, and writes
# two tables into docs/realtime.md (between the realtime-anchor and the realtime-load markers).
#
# 1. The anchor: under two CPU-bound processes on CPU 0 (`taskset -c 0`), alternating rounds of
#    the loop (`record_run steel accel_velocity --realtime --no-miss-limit --policy best_effort
#    --cpu 1 --writer-cpu 0`: SCHED_FIFO 80, memory locked, the recorder on, its writer on CPU 0)
#    and of `cyclictest -m -p80 -i1000 -t1 -a1` (SCHED_FIFO 80, memory locked, 1000 us, CPU 1),
#    ROUNDS of each, SECONDS long, so both see the same machine. cyclictest is installed with
#    apt-get when missing (as root; otherwise the script says what to install).
# 2. Four runs of SECONDS each: `record_run` best effort without load (the machine's own
#    wake-up latency), then under the same load the real-time policy off (no CPU chosen), best
#    effort pinned, and over a pseudo-terminal with `contact-emulator` free-running at 1 kHz.
# 3. Over the pseudo-terminal, without and with the load: the emulator's frame-to-command delay
#    histogram, the late periods and commands on both sides, and the steel impact's peak force
#    against the simulated run's (docs/wire-protocol.md, between the pty-delay markers).
# On a machine with one CPU there is no split (no pinning, the load shares the CPU). Steal time
# (the hypervisor running other guests on our CPUs) is read from /proc/stat around each run,
# the load average (/proc/loadavg) at its end. Not a test: timing depends on the machine; the
# figures are this machine's, and rounds of one run compare.
# Usage: bash scripts/realtime_load.sh [seconds] [rounds]       (default 12 s, 5 rounds)
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-12}"
rounds="${2:-5}"
# Refused before the build: positive whole numbers of seconds (record_run's --seconds) and rounds.
if ! [[ "$secs" =~ ^[0-9]+$ && "$rounds" =~ ^[0-9]+$ ]] || [ "$secs" -eq 0 ] || [ "$rounds" -eq 0 ] \
  || [ "$#" -gt 2 ]; then
  echo "realtime_load.sh: seconds and rounds must be positive whole numbers, got '$*' (usage: bash scripts/realtime_load.sh [seconds] [rounds])" >&2
  exit 2
fi
cargo build --release -p contact-io --example record_run --bin contact-emulator >/dev/null 2>&1 \
  || cargo build --release -p contact-io --example record_run --bin contact-emulator
rr=target/release/examples/record_run
emu=target/release/contact-emulator
if ! command -v cyclictest >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ]; then
    { apt-get install -y -qq rt-tests || { apt-get update -qq && apt-get install -y -qq rt-tests; }; } \
      >/dev/null
  else
    echo "realtime_load.sh: cyclictest is missing: install rt-tests (sudo apt-get install rt-tests)" >&2
    exit 1
  fi
fi
tmp="$(mktemp -d)"
hogs=()
cleanup() {
  for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -n "${emu_pid:-}" ] && kill "$emu_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

cpu_line() { awk '/^cpu /{print $2+$3+$4+$5+$6+$7+$8+$9, $9}' /proc/stat; }
pty_phase() { # name: a free-running emulator on a pty and record_run over it
  local name="$1"
  "$emu" --surface steel --feedback accel_velocity --free-running --idle-ms 5000 \
    --delay-histogram "$tmp/$name.delay" >"$tmp/$name.path" 2>"$tmp/$name.emu" &
  emu_pid=$!
  for _ in $(seq 50); do [ -s "$tmp/$name.path" ] && break; sleep 0.1; done
  run_phase "$name" "$rr" steel accel_velocity "$tmp/$name.mcap" --serial "$(head -n1 "$tmp/$name.path")" \
    --no-miss-limit --seconds "$secs" --policy best_effort "${pin[@]}"
  wait "$emu_pid" 2>/dev/null || true
  emu_pid=
}
run_phase() { # name, command...
  local name="$1"; shift
  local before after
  before="$(cpu_line)"
  "$@" >"$tmp/$name.out" 2>"$tmp/$name.err" || true
  after="$(cpu_line)"
  echo "$before $after $(cut -d' ' -f1-3 /proc/loadavg)" >"$tmp/$name.cpu"
}

ncpu="$(nproc)"
pin=() load_cpu=() ct_cpu=()
if [ "$ncpu" -ge 2 ]; then
  pin=(--cpu "$((ncpu - 1))" --writer-cpu 0)
  load_cpu=(taskset -c 0)
  ct_cpu=(-a "$((ncpu - 1))")
fi

run_phase sim "$rr" steel accel_velocity "$tmp/sim.mcap"
run_phase idle "$rr" steel accel_velocity "$tmp/idle.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy best_effort "${pin[@]}"
pty_phase pty_quiet

for _ in 1 2; do "${load_cpu[@]}" bash -c 'while :; do :; done' & hogs+=("$!"); done
sleep 1

for i in $(seq "$rounds"); do
  run_phase "loop$i" "$rr" steel accel_velocity "$tmp/loop$i.mcap" --realtime --no-miss-limit \
    --seconds "$secs" --policy best_effort "${pin[@]}" --latency-histogram "$tmp/loop$i.hist"
  run_phase "ct$i" cyclictest -m -p80 -i1000 -t1 "${ct_cpu[@]}" -D "$secs" -q -h 100000
done

run_phase off "$rr" steel accel_velocity "$tmp/off.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy off
run_phase best_effort "$rr" steel accel_velocity "$tmp/be.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy best_effort "${pin[@]}"
# Over the pty: the emulator free-running at 1 kHz (best effort by default), the host paced by
# its frames.
pty_phase pty
for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
hogs=()

python3 - "$tmp" "$secs" "$ncpu" "$(uname -r)" "${pin[*]:-}" "$rounds" <<'PY'
import re, sys, pathlib, datetime
tmp, secs, ncpu, kernel, pin, rounds = (pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3],
                                        sys.argv[4], sys.argv[5], int(sys.argv[6]))
PERIOD_US = 1000


def cpu(name):
    b_tot, b_st, a_tot, a_st, *load = (tmp / f"{name}.cpu").read_text().split()
    steal = 100.0 * (float(a_st) - float(b_st)) / max(1.0, float(a_tot) - float(b_tot))
    return steal, load


def quantile(hist, q):
    """The q-quantile of {value: count} (values in us): the smallest value with rank >= q n."""
    n = sum(hist.values())
    if n == 0:
        return float("nan")
    rank, seen = max(1, -int(-q * n // 1)), 0
    for v in sorted(hist):
        seen += hist[v]
        if seen >= rank:
            return v
    return max(hist)


def loop_round(i):
    out = (tmp / f"loop{i}.out").read_text()
    miss = re.search(r"deadline misses (\d+) \(longest run (\d+)\)", out)
    lost = re.search(r"lost periods (\d+)", out)
    ticks = re.search(r": (\d+) ticks, end", out)
    hist = {}
    path = tmp / f"loop{i}.hist"
    if path.exists():
        for line in path.read_text().split("\n"):
            if line.strip():
                ns, c = line.split()
                hist[int(ns) / 1e3] = hist.get(int(ns) / 1e3, 0) + int(c)
    if not (miss and ticks and hist):
        err = (tmp / f"loop{i}.err").read_text()
        sys.exit(f"loop round {i} failed: {(err or out).strip()[-400:]}")
    return dict(ticks=int(ticks.group(1)), misses=int(miss.group(1)),
                lost=int(lost.group(1)) if lost else 0, hist=hist)


def ct_round(i):
    text = (tmp / f"ct{i}.out").read_text()
    hist, over = {}, 0
    for line in text.split("\n"):
        m = re.match(r"^(\d+) (\d+)$", line.strip())
        if m and int(m.group(2)):
            hist[int(m.group(1))] = int(m.group(2))
        o = re.match(r"# Histogram Overflows: (\d+)", line)
        if o:
            over = int(o.group(1))
    mx = re.search(r"# Max Latencies: (\d+)", text)
    if not hist or mx is None:
        err = (tmp / f"ct{i}.err").read_text()
        sys.exit(f"cyclictest round {i} failed: {(err or text).strip()[-400:]}")
    late = over + sum(c for v, c in hist.items() if v >= PERIOD_US)
    # cyclictest skips the periods a late wake-up overran (as the loop now does).
    lost = sum(c * (v // PERIOD_US) for v, c in hist.items() if v >= PERIOD_US)
    if over:
        lost += over * (int(mx.group(1)) // PERIOD_US)  # an upper bound for the overflows
        hist[int(mx.group(1))] = hist.get(int(mx.group(1)), 0) + over
    return dict(cycles=sum(hist.values()), late=late, lost=lost, hist=hist)


def lat(hist):
    return "/".join(f"{quantile(hist, q):.0f}" for q in (0.5, 0.99, 0.999))


def pct(a, n):
    return f"{a} ({100.0 * a / max(1, n):.3f} %)"


rows, tot_l, tot_c = [], {}, {}
sums = dict(ticks=0, misses=0, lost=0, cycles=0, late=0, ct_lost=0)
for i in range(1, rounds + 1):
    lr, cr = loop_round(i), ct_round(i)
    _, load_l = cpu(f"loop{i}")
    _, load_c = cpu(f"ct{i}")
    for k, v in lr["hist"].items():
        tot_l[k] = tot_l.get(k, 0) + v
    for k, v in cr["hist"].items():
        tot_c[k] = tot_c.get(k, 0) + v
    for k in ("ticks", "misses", "lost"):
        sums[k] += lr[k]
    sums["cycles"] += cr["cycles"]
    sums["late"] += cr["late"]
    sums["ct_lost"] += cr["lost"]
    rows.append(f"| {i} | {pct(lr['misses'], lr['ticks'])} | {pct(cr['late'], cr['cycles'])} | "
                f"{lr['lost']} / {cr['lost']} | {lat(lr['hist'])} | {lat(cr['hist'])} | "
                f"{load_l[0]} / {load_c[0]} |")
ratio_m = sums["misses"] / max(1, sums["late"])
p99_l, p99_c = quantile(tot_l, 0.99), quantile(tot_c, 0.99)
rows.append(f"| all | {pct(sums['misses'], sums['ticks'])} | {pct(sums['late'], sums['cycles'])} | "
            f"{sums['lost']} / {sums['ct_lost']} | {lat(tot_l)} | {lat(tot_c)} | |")
split = (f"the load on CPU 0 (`taskset -c 0`), the loop with `{pin}`, cyclictest with "
         f"`-a {int(ncpu) - 1}`" if pin else "no CPU split (one CPU)")
anchor = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/realtime_load.sh {secs} {rounds}`: {rounds} alternating rounds of {secs} s "
    f"each of the loop and of `cyclictest -m -p80 -i1000 -t1 -h 100000`, {ncpu} CPUs, Linux "
    f"{kernel}; {split}; two CPU-bound processes throughout; the machine shared with other "
    "users' builds (the load average column).",
    "",
    "| round | loop: deadline misses | cyclictest: wake-ups later than 1000 us | periods lost, "
    "loop / cyclictest | loop wake-up latency p50/p99/p99.9, us | cyclictest latency "
    "p50/p99/p99.9, us | load average at the end, loop / cyclictest |",
    "|---|---|---|---|---|---|---|",
    *rows,
    "",
    f"Over all rounds: the loop's misses are {ratio_m:.2f} times cyclictest's late wake-ups "
    f"(goal at most 1.5), its wake-up p99 {p99_l / max(1e-9, p99_c):.2f} times cyclictest's "
    "(goal at most 1.2).",
])

rows = []
for name, label in [("idle", "host clock, best effort, no load"),
                    ("off", "host clock, policy off"), ("best_effort", "host clock, best effort"),
                    ("pty", "pty, emulator free-running")]:
    out = (tmp / f"{name}.out").read_text()
    err = (tmp / f"{name}.err").read_text()
    steal, load = cpu(name)
    ticks = re.search(r": (\d+) ticks, end: (.*)", out)
    miss = re.search(r"deadline misses (\d+) \(longest run (\d+)\)", out)
    lost = re.search(r"lost periods (\d+) .*late commands (\d+)", out)
    jit = re.search(r"period jitter p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    comp = re.search(r"compute p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    wake = re.search(r"wake-up latency p50/p99/p99.9/max ([\d.]+)/([\d.]+)/([\d.]+)/([\d.]+) us "
                     r"over (\d+) sleeps, (\d+) later than the (\d+) us spin", out)
    thr = re.search(r"(\d+) minor and (\d+) major page faults, (\d+) voluntary and (\d+) "
                    r"involuntary context switches", out)
    pol = re.search(r"^(realtime .*)$", out, re.M)
    if not (ticks and miss and comp):
        rows.append(f"| {label} | run failed: {(err or out).strip().splitlines()[-1:]} "
                    "| | | | | | | | | | |")
        continue
    n = int(ticks.group(1))
    m = int(miss.group(1))
    j = "/".join(jit.groups()) if jit else "-"
    w = (f"{'/'.join(wake.groups()[:4])} ({wake.group(6)} after {wake.group(7)})"
         if wake else "-")
    t = f"{int(thr.group(1)) + int(thr.group(2))} / {thr.group(4)}" if thr else "-"
    lc = f"{lost.group(1)} / {lost.group(2)}" if lost else "-"
    rows.append(f"| {label} | {n} | {m} ({100.0 * m / max(1, n):.2f} %) | {miss.group(2)} | {lc} | "
                f"{j} | {'/'.join(comp.groups())} | {w} | {t} | {steal:.1f} % | {load[0]} | "
                f"{pol.group(1) if pol else '?'} |")
split = (f"the load on CPU 0 (`taskset -c 0`), best-effort loops with `{pin}`" if pin
         else "no CPU split (one CPU)")
table = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/realtime_load.sh {secs} {rounds}`: {secs} s per run at 1 kHz, {ncpu} CPUs, "
    f"Linux {kernel}; {split}. Rows 2-4 ran with two CPU-bound processes throughout.",
    "",
    "| run | ticks | deadline misses | longest run | lost periods / late commands | "
    "period jitter p50/p99/max, us | "
    "compute p50/p99/max, us | wake-up latency p50/p99/p99.9/max, us (sleeps later than the "
    "spin, us) | page faults / involuntary switches | steal | load average | policy in force |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|",
    *rows,
])
sim_peak = float(re.search(r"peak force ([\d.]+)", (tmp / "sim.out").read_text()).group(1))
EDGES_US = [50, 100, 200, 400, 600, 800, 1000, 2000, 5000, 10000]


def buckets(name):
    counts = [0] * (len(EDGES_US) + 1)
    path = tmp / f"{name}.delay"
    for line in (path.read_text().split("\n") if path.exists() else []):
        if line.strip():
            ns, c = (int(x) for x in line.split())
            counts[sum(ns / 1e3 > e for e in EDGES_US)] += c
    return counts


pty_rows, hist = [], {}
for name, label in (("pty_quiet", "no load"), ("pty", "two CPU-bound processes")):
    out = (tmp / f"{name}.out").read_text()
    emu_err = (tmp / f"{name}.emu").read_text()
    _, load = cpu(name)
    peak = re.search(r"peak force ([\d.]+)", out)
    ticks = re.search(r": (\d+) ticks, end: (.*)", out)
    miss = re.search(r"deadline misses (\d+)", out)
    host_late = re.search(r"late commands (\d+)", out)
    dev = re.search(r"(\d+) of (\d+) periods ran without their own command \(late\), (\d+) "
                    r"commands arrived after their (\d+) us window", emu_err)
    if not (peak and ticks and miss and dev):
        pty_rows.append(f"| {label} | run failed: {(emu_err + out).strip()[-200:]!r} | | | | | |")
        continue
    hist[label] = buckets(name)
    dev_p = float(peak.group(1))
    pty_rows.append(
        f"| {label} | {ticks.group(1)} ({ticks.group(2)}) | {dev.group(1)} / {dev.group(3)} | "
        f"{host_late.group(1) if host_late else 0} / {miss.group(1)} | {dev_p:.3f} N | "
        f"{100.0 * (dev_p - sim_peak) / sim_peak:+.1f} % | {load[0]} |")
edges = ["0"] + [str(e) for e in EDGES_US]
labels = [f"{a}-{b} us" for a, b in zip(edges, edges[1:])] + [f"> {EDGES_US[-1]} us"]
hist_rows = [f"| {lab} | " + " | ".join(str(h[i]) for h in hist.values()) + " |"
             for i, lab in enumerate(labels)]
window = re.search(r"after their (\d+) us window", (tmp / "pty.emu").read_text())
pty_block = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/realtime_load.sh {secs} {rounds}`: `contact-emulator --free-running` (command "
    f"window {window.group(1) if window else '?'} us) and `record_run --serial` over a "
    f"pseudo-terminal, {secs} s each, {ncpu} CPUs, Linux {kernel}, the host loop with `{pin}`; the "
    f"simulated run's peak force is {sim_peak:.3f} N.",
    "",
    "| load | host ticks (end) | device: late periods / late commands | host: late commands counted / "
    "deadline misses | peak force | against the simulation | load average |",
    "|---|---|---|---|---|---|---|",
    *pty_rows,
    "",
    "Frame written to command read, at the device (commands per bin):",
    "",
    "| delay | " + " | ".join(hist) + " |",
    "|---|" + "---|" * len(hist),
    *hist_rows,
])
sys.path.insert(0, "scripts")
import docblocks
for path, blocks in (("docs/realtime.md", (("realtime-anchor", anchor), ("realtime-load", table))),
                     ("docs/wire-protocol.md", (("pty-delay", pty_block),))):
    for name, body in blocks:
        docblocks.replace(path, name, body + "\n")
print(anchor)
print()
print(table)
print()
print(pty_block)
PY
