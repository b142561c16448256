#!/usr/bin/env bash
# Measures the recorder hand-off (what a 1 kHz tick pays to give its record to the writer
# thread: the `recorder/` group of benches/io.rs) and writes the table into docs/realtime.md and
# docs/benchmarks.md (between the recorder-bench markers). The benches of one binary, one after
# the other: the push as the runner makes it (warmed up by `Recorder::prepare` in the pacing
# spin) beside the same push without the warm-up, back to back, and the clock correction.
# Not a test: timing depends on the machine; the figures are this machine's.
# Usage: bash scripts/recorder_bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
args=(--bench recorder/ --warm-up-time 1 --measurement-time 4)

# Runs the recorder benches and writes name=median,mean,low,high (ns; low and high bound the
# mean's 95 % interval) lines to $1.
run_bench() {
  local out="$1" exe
  exe="$(cargo bench --bench io --no-run --message-format=json 2>/dev/null | python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "io" and m.get("executable"):
        print(m["executable"])')"
  rm -rf "$root/target/criterion/recorder"
  CONTACT_BENCH_CLOCK=wall "$exe" "${args[@]}" >"$out.log" 2>&1
  python3 - "$root/target/criterion/recorder" >"$out" <<'PY'
import json, pathlib, sys
for d in sorted(pathlib.Path(sys.argv[1]).iterdir()):
    f = d / "new" / "estimates.json"
    if f.exists():
        e = json.loads(f.read_text())
        m = e["mean"]
        print(f"{d.name}={e['median']['point_estimate']},{m['point_estimate']},"
              f"{m['confidence_interval']['lower_bound']},{m['confidence_interval']['upper_bound']}")
PY
  grep -h "recorder benches:" "$out.log" | head -n1 >"$out.policy" || true
}

run_bench "$tmp/after.txt"
load="$(cut -d' ' -f1 /proc/loadavg)"

python3 - "$tmp" "$load" "$(nproc)" <<'PY'
import datetime, pathlib, sys
tmp, load, ncpu = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3]
after = {k: [float(x) for x in v.split(",")] for k, v in
         (l.split("=") for l in (tmp / "after.txt").read_text().split())}
policy = (tmp / "after.txt.policy").read_text().strip().removeprefix("recorder benches: ")
meaning = {
    "record_state": "one push per 1 ms tick, as the runner makes it: `prepare` in the pacing spin, then the push",
    "record_state_cold": "one push per 1 ms tick straight after the sleep, without `prepare`",
    "record_state_burst64": "per push, 64 back to back while the writer drains",
    "clock_only": "the clock correction subtracted from the others (two readings)",
}
def ns(v):
    return f"{v[0]:.1f} ns | {v[1]:.1f} ns [{v[2]:.1f}, {v[3]:.1f}]"
rows = ["| bench | median per push | mean [95 % interval] | meaning |", "|---|---|---|---|"]
for name in ["record_state", "record_state_cold", "record_state_burst64", "clock_only"]:
    if name in after:
        rows.append(f"| `recorder/{name}` | {ns(after[name])} | {meaning[name]} |")
block = "\n".join([
    f"Measured {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC with "
    f"`bash scripts/recorder_bench.sh` (`cargo bench --bench io -- "
    f"recorder/ --warm-up-time 1 --measurement-time 4`, wall clock), {ncpu} CPUs, load average "
    f"{load} at the end; the benchmarking thread under {policy}. Criterion's median and mean per "
    f"push over its samples: the mean also carries the rare stalls of the virtual CPU that fall "
    f"inside a timed push.",
    "",
    *rows,
])
sys.path.insert(0, "scripts")
import docblocks
for doc in ["docs/realtime.md", "docs/benchmarks.md"]:
    docblocks.replace(doc, "recorder-bench", block + "\n")
print(block)
PY
