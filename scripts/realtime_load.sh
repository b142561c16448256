#!/usr/bin/env bash
# Measures the 1 kHz loop under load and writes the table into docs/realtime.md (between the
# realtime-load markers). Four runs of 60 s each, one after the other:
#   1. `record_run` host-paced, best effort, without load (the reference: the machine's own
#      wake-up latency);
# then, under the same load, two CPU-bound processes that this script starts after run 1 and
# stops after the last run:
#   2. the real-time policy off (`record_run`'s defaults otherwise: no CPU chosen),
#   3. best effort,
#   4. over a pseudo-terminal with `contact-emulator` free-running at 1 kHz (best effort on
#      both sides).
# The CPUs are split as a lab engineer isolates a core: on a machine with two CPUs or more,
# the load runs on CPU 0 (`taskset -c 0`, both processes), and the best-effort loops pin the
# control thread to the last CPU (`--cpu`) and the recorder's writer thread to CPU 0
# (`--writer-cpu`). Steal time (the hypervisor running other guests on our CPUs) is read from
# /proc/stat around each run, the load average at its end. Not a test: timing depends on the
# machine; the figures are this machine's.
# Usage: bash scripts/realtime_load.sh [seconds]       (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
# Refused before the build: a positive whole number of seconds (record_run's --seconds).
if ! [[ "$secs" =~ ^[0-9]+$ ]] || [ "$secs" -eq 0 ] || [ "$#" -gt 1 ]; then
  echo "realtime_load.sh: seconds must be a positive whole number, got '$*' (usage: bash scripts/realtime_load.sh [seconds])" >&2
  exit 2
fi
cargo build --release -p contact-io --example record_run --bin contact-emulator >/dev/null 2>&1 \
  || cargo build --release -p contact-io --example record_run --bin contact-emulator
rr=target/release/examples/record_run
emu=target/release/contact-emulator
tmp="$(mktemp -d)"
hogs=()
cleanup() {
  for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -n "${emu_pid:-}" ] && kill "$emu_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

cpu_line() { awk '/^cpu /{print $2+$3+$4+$5+$6+$7+$8+$9, $9}' /proc/stat; }
run_phase() { # name, command...
  local name="$1"; shift
  local before after
  before="$(cpu_line)"
  "$@" >"$tmp/$name.out" 2>"$tmp/$name.err" || true
  after="$(cpu_line)"
  echo "$before $after $(cut -d' ' -f1 /proc/loadavg)" >"$tmp/$name.cpu"
}

ncpu="$(nproc)"
pin=() load_cpu=()
if [ "$ncpu" -ge 2 ]; then
  pin=(--cpu "$((ncpu - 1))" --writer-cpu 0)
  load_cpu=(taskset -c 0)
fi

run_phase idle "$rr" steel accel_velocity "$tmp/idle.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy best_effort "${pin[@]}"

for _ in 1 2; do "${load_cpu[@]}" bash -c 'while :; do :; done' & hogs+=("$!"); done
sleep 1

run_phase off "$rr" steel accel_velocity "$tmp/off.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy off
run_phase best_effort "$rr" steel accel_velocity "$tmp/be.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy best_effort "${pin[@]}"
# Over the pty: the emulator free-running at 1 kHz (best effort by default), the host paced by
# its frames.
"$emu" --surface steel --feedback accel_velocity --free-running --idle-ms 5000 \
  >"$tmp/emu.path" 2>"$tmp/emu.err" &
emu_pid=$!
for _ in $(seq 50); do [ -s "$tmp/emu.path" ] && break; sleep 0.1; done
pty="$(head -n1 "$tmp/emu.path")"
run_phase pty "$rr" steel accel_velocity "$tmp/pty.mcap" --serial "$pty" --no-miss-limit \
  --seconds "$secs" --policy best_effort "${pin[@]}"
wait "$emu_pid" 2>/dev/null || true
emu_pid=
for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
hogs=()

python3 - "$tmp" "$secs" "$ncpu" "$(uname -r)" "${pin[*]:-}" <<'PY'
import re, sys, pathlib, datetime
tmp, secs, ncpu, kernel, pin = (pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4],
                                sys.argv[5])
rows = []
for name, label in [("idle", "host clock, best effort, no load"),
                    ("off", "host clock, policy off"), ("best_effort", "host clock, best effort"),
                    ("pty", "pty, emulator free-running")]:
    out = (tmp / f"{name}.out").read_text()
    err = (tmp / f"{name}.err").read_text()
    b_tot, b_st, a_tot, a_st, load = (tmp / f"{name}.cpu").read_text().split()
    steal = 100.0 * (float(a_st) - float(b_st)) / max(1.0, float(a_tot) - float(b_tot))
    ticks = re.search(r": (\d+) ticks, end: (.*)", out)
    miss = re.search(r"deadline misses (\d+) \(longest run (\d+)\)", out)
    jit = re.search(r"period jitter p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    comp = re.search(r"compute p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    wake = re.search(r"wake-up latency p50/p99/p99.9/max ([\d.]+)/([\d.]+)/([\d.]+)/([\d.]+) us "
                     r"over (\d+) sleeps, (\d+) later than the (\d+) us spin", out)
    thr = re.search(r"(\d+) minor and (\d+) major page faults, (\d+) voluntary and (\d+) "
                    r"involuntary context switches", out)
    pol = re.search(r"^(realtime .*)$", out, re.M)
    if not (ticks and miss and comp):
        rows.append(f"| {label} | run failed: {(err or out).strip().splitlines()[-1:]} "
                    "| | | | | | | | | |")
        continue
    n = int(ticks.group(1))
    m = int(miss.group(1))
    j = "/".join(jit.groups()) if jit else "-"
    w = (f"{'/'.join(wake.groups()[:4])} ({wake.group(6)} after {wake.group(7)})"
         if wake else "-")
    t = f"{int(thr.group(1)) + int(thr.group(2))} / {thr.group(4)}" if thr else "-"
    rows.append(f"| {label} | {n} | {m} ({100.0 * m / max(1, n):.2f} %) | {miss.group(2)} | {j} | "
                f"{'/'.join(comp.groups())} | {w} | {t} | {steal:.1f} % | {load} | "
                f"{pol.group(1) if pol else '?'} |")
split = (f"the load on CPU 0 (`taskset -c 0`), best-effort loops with `{pin}`" if pin
         else "no CPU split (one CPU)")
table = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/realtime_load.sh {secs}`: {secs} s per run at 1 kHz, {ncpu} CPUs, Linux "
    f"{kernel}; {split}. Rows 2-4 ran with two CPU-bound processes throughout.",
    "",
    "| run | ticks | deadline misses | longest run | period jitter p50/p99/max, us | "
    "compute p50/p99/max, us | wake-up latency p50/p99/p99.9/max, us (sleeps later than the "
    "spin, us) | page faults / involuntary switches | steal | load average | policy in force |",
    "|---|---|---|---|---|---|---|---|---|---|---|",
    *rows,
])
doc = pathlib.Path("docs/realtime.md")
text = doc.read_text()
begin, end = "<!-- realtime-load:begin -->", "<!-- realtime-load:end -->"
i, k = text.index(begin) + len(begin), text.index(end)
doc.write_text(text[:i] + "\n" + table + "\n" + text[k:])
print(table)
PY
