#!/usr/bin/env bash
# contact-core on a microcontroller: builds the firmware for a Cortex-M4F (thumbv7em-none-eabihf,
# linked with panic-never, so any reachable panic is a link error), runs it on QEMU's mps2-an386
# board, and checks it against the host:
#   * the self-contained steel run (controller + plant on the target, f32) hashes to the host's;
#   * the hardware-in-the-loop run (controller on the target, the device emulator on the host
#     over UART0) equals the in-process simulation bit for bit and is recorded to MCAP;
#   * bad frames from the emulator (corrupted, cut short, non-finite, repeated, skipped,
#     missing) are counted by kind on the target, never acted on, and end in zero torque
#     after the configured number of lost periods;
#   * instructions per controller update and per plant period (QEMU -icount), flash, RAM and
#     the painted stack's high-water mark of every program, within budget (64 KiB flash,
#     8 KiB stack);
#   * the figures in docs/embedded.md, and the robust preset's in docs/robust-law.md, are the
#     ones measured (EMBEDDED_UPDATE_DOCS=1 rewrites them).
# Installs what is missing (the Rust target, qemu-system-arm with apt-get). The last line it
# prints is the summary:
#   embedded: target_hash=<hex>,<hex> host_hash=<hex>,<hex> hil=<equal|differ> insn_per_tick=<n> flash=<bytes> ram=<bytes> stack=<bytes> elf=<path>
# Usage: bash scripts/embedded.sh          (everything)
#        bash scripts/embedded.sh hil      (only the hardware-in-the-loop run, recorded to MCAP)
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
root=$PWD
only=${1:-all}
case "$only:$#" in
    all:0 | all:1 | hil:1) ;;
    *) echo "embedded.sh: unknown argument '$*' (usage: bash scripts/embedded.sh [hil])" >&2; exit 2 ;;
esac

step() { printf '\n=== embedded: %s ===\n' "$*"; }

step "install (thumbv7em-none-eabihf, qemu-system-arm)"
rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || rustup target add thumbv7em-none-eabihf
if ! command -v qemu-system-arm >/dev/null 2>&1; then
    sudo=""
    [ "$(id -u)" = 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq qemu-system-arm >/dev/null
fi
qemu-system-arm --version | head -n 1

step "codec and core for the target (no_std, no alloc)"
cargo build -q -p contact-core -p contact-wire --release --target thumbv7em-none-eabihf

step "firmware (release, panic-never: a reachable panic fails the link)"
# bench (instruction counts) and hil (the deployable controller) for speed; steel (the
# self-contained run) for size: all three must fit 64 KiB of flash. hil is built without the
# firmware's `sim` feature (controller and codec only); bench and steel need it (the plant runs
# on the target).
# hil as a user builds it with their own lost-period limit, kept as hil-lost3 (the tests check
# that it reports and keeps that limit); then the default build.
release="firmware/target/thumbv7em-none-eabihf/release"
(cd firmware && CONTACT_LOST_PERIODS=3 cargo build -q --release --features panic-never --bin hil)
cp "$release/hil" "$release/hil-lost3"
(cd firmware && cargo build -q --release --features panic-never --bin hil)
(cd firmware && cargo build -q --release --features panic-never,sim --bin bench)
(cd firmware && cargo build -q --profile release-size --features panic-never,sim --bin steel)
(cd firmware && cargo clippy -q --release --features panic-never -- -D warnings)
(cd firmware && cargo clippy -q --release --features panic-never,sim -- -D warnings)
(cd firmware && cargo fmt --check)
elf_hil="$root/firmware/target/thumbv7em-none-eabihf/release/hil"
summary="$root/firmware/target/embedded-summary"
rm -f "$summary".bench "$summary".hil "$summary".table "$summary".mix "$summary".figures \
    "$summary".robust

step "on QEMU, against the host"
filter=()
[ "$only" = hil ] && filter=(hil_run_equals_in_process_simulation)
status=0
cargo test -q --release -p contact-rs --test firmware -- --ignored --test-threads=1 "${filter[@]}" || status=$?

if [ "$only" = hil ]; then
    # One key=value a line; the summary file has no final newline, so add it.
    [ -f "$summary.hil" ] && sed 's/ /\n/g; $a\' "$summary.hil"
    exit "$status"
fi

field() { # field FILE KEY: the value, or nothing
    if [ -f "$1" ]; then tr ' ' '\n' <"$1" | sed -n "s/^$2=//p" | head -n 1; fi
}

if [ -f "$summary.table" ] && [ -f "$summary.mix" ]; then
    step "docs/embedded.md figures"
    { cat "$summary.table"; echo; cat "$summary.mix"; } >"$summary.figures"
    if [ "${EMBEDDED_UPDATE_DOCS:-0}" = 1 ]; then
        python3 scripts/docblocks.py write docs/embedded.md figures <"$summary.figures" || status=1
    elif python3 scripts/docblocks.py check docs/embedded.md figures <"$summary.figures"; then
        echo "docs/embedded.md: figures up to date"
    else
        status=1
    fi
else
    echo "embedded: no figures measured" >&2
    status=1
fi

b="$summary.bench" h="$summary.hil"
if [ -f "$summary.table" ]; then
    # docs/robust-law.md's view of the same figures: the robust preset's rows, the hashes, the
    # HIL verdict and the footprint.
    step "docs/robust-law.md firmware figures"
    {
        echo "The robust preset on QEMU's Cortex-M4F, as \`Laws::robust()\` and \`scenario::robust\` define it (docs/embedded.md has every configuration and how each figure is measured). The self-contained 0.5 s steel runs of \`steel\` (the paper's accel_velocity, then the robust preset), trace hashes on the target: $(field "$b" target_hash); on the host: $(field "$b" host_hash). The HIL run (the robust preset on the target, the rig on the host over the serial line) against the in-process run: $(field "$h" hil) bit for bit."
        echo
        echo "Instructions of \`Controller::update\` (QEMU \`-icount\`; budgets: a mean of 200 in each phase, 300 for the worst single call):"
        echo
        awk '/^\| surface \|/ || /^\|---\|---\|---:/ || /^\| [a-z]+ \| robust/ {print}' "$summary.table"
        echo
        sed -n '/^Footprint/,$p' "$summary.table"
    } >"$summary.robust"
    if [ "${EMBEDDED_UPDATE_DOCS:-0}" = 1 ]; then
        python3 scripts/docblocks.py write docs/robust-law.md firmware <"$summary.robust" || status=1
    elif python3 scripts/docblocks.py check docs/robust-law.md firmware <"$summary.robust"; then
        echo "docs/robust-law.md: firmware figures up to date"
    else
        status=1
    fi
fi
stack_bench=$(field "$b" bench_stack) stack_hil=$(field "$h" hil_stack)
stack=$(( ${stack_bench:-0} > ${stack_hil:-0} ? ${stack_bench:-0} : ${stack_hil:-0} ))
echo "embedded: target_hash=$(field "$b" target_hash) host_hash=$(field "$b" host_hash) hil=$(field "$h" hil) insn_per_tick=$(field "$b" insn_per_tick) flash=$(field "$b" flash) ram=$(field "$b" ram) stack=$stack elf=$elf_hil"
exit "$status"
