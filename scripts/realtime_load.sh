#!/usr/bin/env bash
# Measures the 1 kHz loop under load and writes the table into docs/realtime.md (between the
# realtime-load markers). Three runs of 60 s each, one after the other, under the same load:
# two CPU-bound processes that this script starts before the first run and stops after the
# last. `record_run` host-paced with the real-time policy off, then best effort, then over a
# pseudo-terminal with `contact-emulator` free-running at 1 kHz (best effort on both sides).
# Steal time (the hypervisor running other guests on our CPUs) is read from /proc/stat around
# each run. Not a test: timing depends on the machine; the figures are this machine's.
# Usage: bash scripts/realtime_load.sh [seconds]       (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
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

for _ in 1 2; do (while :; do :; done) & hogs+=("$!"); done
sleep 1

run_phase off "$rr" steel accel_velocity "$tmp/off.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy off
run_phase best_effort "$rr" steel accel_velocity "$tmp/be.mcap" --realtime --no-miss-limit \
  --seconds "$secs" --policy best_effort
# Over the pty: the emulator free-running at 1 kHz (best effort by default), the host paced by
# its frames.
"$emu" --surface steel --feedback accel_velocity --free-running --idle-ms 5000 \
  >"$tmp/emu.path" 2>"$tmp/emu.err" &
emu_pid=$!
for _ in $(seq 50); do [ -s "$tmp/emu.path" ] && break; sleep 0.1; done
pty="$(head -n1 "$tmp/emu.path")"
run_phase pty "$rr" steel accel_velocity "$tmp/pty.mcap" --serial "$pty" --no-miss-limit \
  --seconds "$secs" --policy best_effort
wait "$emu_pid" 2>/dev/null || true
emu_pid=
for p in "${hogs[@]}"; do kill "$p" 2>/dev/null || true; done
hogs=()

python3 - "$tmp" "$secs" "$(nproc)" "$(uname -r)" <<'PY'
import re, sys, pathlib, datetime
tmp, secs, ncpu, kernel = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
rows = []
for name, label in [("off", "host clock, policy off"), ("best_effort", "host clock, best effort"),
                    ("pty", "pty, emulator free-running")]:
    out = (tmp / f"{name}.out").read_text()
    err = (tmp / f"{name}.err").read_text()
    b_tot, b_st, a_tot, a_st, load = (tmp / f"{name}.cpu").read_text().split()
    steal = 100.0 * (float(a_st) - float(b_st)) / max(1.0, float(a_tot) - float(b_tot))
    ticks = re.search(r": (\d+) ticks, end: (.*)", out)
    miss = re.search(r"deadline misses (\d+) \(longest run (\d+)\)", out)
    jit = re.search(r"period jitter p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    comp = re.search(r"compute p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    pol = re.search(r"^(realtime .*)$", out, re.M)
    if not (ticks and miss and comp):
        rows.append(f"| {label} | run failed: {(err or out).strip().splitlines()[-1:]} | | | | | |")
        continue
    n = int(ticks.group(1))
    m = int(miss.group(1))
    j = "/".join(jit.groups()) if jit else "-"
    rows.append(f"| {label} | {n} | {m} ({100.0 * m / max(1, n):.2f} %) | {miss.group(2)} | {j} | "
                f"{'/'.join(comp.groups())} | {steal:.1f} % | {pol.group(1) if pol else '?'} |")
table = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/realtime_load.sh {secs}`: {secs} s per run at 1 kHz, two CPU-bound "
    f"processes running throughout, {ncpu} CPUs, Linux {kernel}, load average "
    f"{load} at the end.",
    "",
    "| run | ticks | deadline misses | longest run | period jitter p50/p99/max, us | "
    "compute p50/p99/max, us | steal | policy in force |",
    "|---|---|---|---|---|---|---|---|",
    *rows,
])
doc = pathlib.Path("docs/realtime.md")
text = doc.read_text()
begin, end = "<!-- realtime-load:begin -->", "<!-- realtime-load:end -->"
i, k = text.index(begin) + len(begin), text.index(end)
doc.write_text(text[:i] + "\n" + table + "\n" + text[k:])
print(table)
PY
