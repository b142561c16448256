"""A soak of the 1 kHz loop under load: `record_run` paced from the host clock for MINUTES
minutes (steel, accel_velocity; the control thread on the last CPU, the recorder's writer on
CPU 0), recorded, with a live Foxglove WebSocket client subscribed to every channel and a
sweep running beside it (one thread, pinned to CPU 0, run after run). It checks that no record
was dropped, that the file reads back complete with every tick and replays bit for bit
(`simulate` of its scenario over the same ticks), and that the loop's resident memory is flat
between minute 1 and the end once the one thing that must grow is taken out: the MCAP
writer keeps each chunk's summary index entry until the file is finished (the summary needs
it), a fixed number of heap bytes per chunk that `record_run` reports. The script counts the
chunks in the file as it grows, so the index's growth over the same span is computed, not
guessed. The figures go into docs/realtime.md, its generated block `soak`. Not a test: it runs
for half an hour, and its timing figures are this machine's.

Usage: python scripts/soak.py [--minutes 30] [--port 8799] [--no-doc]
(from the repository root, with contact_rs installed in the running interpreter; it builds
`record_run` with the `live` feature).
"""

from __future__ import annotations

import argparse
import base64
import datetime
import json
import os
import platform
import re
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "realtime.md"
#: The command that writes the soak block of docs/realtime.md (named in its marker).
COMMAND = ".venv/bin/python scripts/soak.py"
#: Resident memory may move by this much between minute 1 and the end, the summary index's
#: computed growth taken out (allocator noise: rounding, headers, the index vector's doubling).
RSS_TOLERANCE = 1 << 20
#: Seconds between two samples of the loop's resident memory.
SAMPLE_EVERY = 10.0


class FoxgloveClient(threading.Thread):
    """A minimal Foxglove WebSocket client (RFC 6455 over a plain socket, subprotocol
    `foxglove.sdk.v1`): subscribes to every advertised channel and counts the messages of each
    topic, keeping the ticks of `/contact/state` to find gaps."""

    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        self.port = port
        self.counts: dict[str, int] = {}
        self.ticks_seen = 0
        self.gaps = 0
        self.last_tick: int | None = None
        self.out_of_order = 0
        self.error: str | None = None
        self.connected = threading.Event()
        self.stop = threading.Event()
        self.sock: socket.socket | None = None

    def _connect(self) -> socket.socket:
        deadline = time.monotonic() + 30
        while True:
            try:
                s = socket.create_connection(("127.0.0.1", self.port), timeout=5)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        key = base64.b64encode(os.urandom(16)).decode()
        s.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{self.port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = s.recv(4096)
            if not chunk:
                raise ConnectionError("closed during the handshake")
            head += chunk
        status = head.split(b"\r\n", 1)[0]
        if b" 101 " not in status:
            raise ConnectionError(f"handshake refused: {status!r}")
        self._buffer = head.split(b"\r\n\r\n", 1)[1]
        s.settimeout(None)
        return s

    def _read(self, n: int) -> bytes:
        while len(self._buffer) < n:
            assert self.sock is not None
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("the server closed the connection")
            self._buffer += chunk
        out, self._buffer = self._buffer[:n], self._buffer[n:]
        return out

    def _frame(self) -> tuple[int, bytes]:
        b0, b1 = self._read(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack(">H", self._read(2))[0]
        elif n == 127:
            n = struct.unpack(">Q", self._read(8))[0]
        mask = self._read(4) if b1 & 0x80 else None
        data = self._read(n)
        if mask:
            data = bytes(c ^ mask[i % 4] for i, c in enumerate(data))
        return b0 & 0x0F, data

    def _send(self, opcode: int, data: bytes) -> None:
        mask = os.urandom(4)
        n = len(data)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 1 << 16:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        assert self.sock is not None
        self.sock.sendall(head + mask + bytes(c ^ mask[i % 4] for i, c in enumerate(data)))

    def run(self) -> None:
        try:
            self.sock = self._connect()
            self.connected.set()
            topics: dict[int, str] = {}
            while not self.stop.is_set():
                opcode, data = self._frame()
                if opcode == 0x1:
                    msg = json.loads(data)
                    if msg.get("op") == "advertise":
                        subs = []
                        for ch in msg["channels"]:
                            sub = len(topics) + 1
                            topics[sub] = ch["topic"]
                            subs.append({"id": sub, "channelId": ch["id"]})
                        self._send(
                            0x1, json.dumps({"op": "subscribe", "subscriptions": subs}).encode()
                        )
                elif opcode == 0x2 and data[:1] == b"\x01":
                    sub = struct.unpack("<I", data[1:5])[0]
                    topic = topics.get(sub, "?")
                    self.counts[topic] = self.counts.get(topic, 0) + 1
                    if topic == "/contact/state":
                        tick = json.loads(data[13:])["tick"]
                        self.ticks_seen += 1
                        if self.last_tick is not None:
                            if tick <= self.last_tick:
                                self.out_of_order += 1
                            elif tick > self.last_tick + 1:
                                self.gaps += tick - self.last_tick - 1
                        self.last_tick = tick
                elif opcode == 0x9:
                    self._send(0xA, data)
                elif opcode == 0x8:
                    return
        except Exception as e:  # reported in the figures, not raised from a thread
            if not self.stop.is_set():
                self.error = f"{type(e).__name__}: {e}"
        finally:
            self.connected.set()


#: The section of docs/realtime.md the figures go in (added on the first run).
SECTION = """## A soak under load

`python scripts/soak.py` runs the paced loop for half an hour, recorded, with a live Foxglove
client connected and a sweep running beside it, then checks that no record was dropped, that
the file is complete and replays bit for bit, and that the loop's resident memory stayed flat
between minute 1 and the end, once the summary index is taken out: the MCAP writer keeps one
entry per chunk until the file is finished, 236 heap bytes (`INDEX_HEAP_BYTES_PER_CHUNK`, pinned
by the recorder's tests), and the recorder ends a chunk every second, so the index grows by
about 14 KiB a minute and nothing else may grow. The block below is its output on this machine.

"""

SWEEP = """
import os, sys, time, contact_rs as cr
os.sched_setaffinity(0, {0})
end = time.monotonic() + float(sys.argv[1])
s = cr.Scenario.paper("steel", "accel_velocity", duration=0.5)
runs = 0
while time.monotonic() < end:
    runs += len(cr.sweep(s, {"seed": range(runs, runs + 8)}, threads=1))
print(runs)
"""


def rss_bytes(pid: int) -> tuple[int, int] | None:
    """Resident memory of `pid`, bytes: (all, anonymous). The anonymous part is the heap and
    the stacks; the rest is the program's file pages."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    rss = re.search(r"^VmRSS:\s+(\d+) kB", text, re.M)
    anon = re.search(r"^RssAnon:\s+(\d+) kB", text, re.M)
    if not (rss and anon):
        return None
    return int(rss.group(1)) * 1024, int(anon.group(1)) * 1024


class ChunkCounter:
    """Counts the chunk records of an MCAP file while it is written, reading each new byte once:
    the records after the 8-byte magic, opcode (1 byte) and length (8 bytes, little-endian)
    then the body; a record not yet all written is read again next time."""

    CHUNK = 0x06

    def __init__(self, path: Path) -> None:
        self.path = path
        self.offset = 8
        self.chunks = 0

    def count(self) -> int:
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                data = f.read()
        except OSError:
            return self.chunks
        i = 0
        while i + 9 <= len(data):
            op = data[i]
            length = struct.unpack_from("<Q", data, i + 1)[0]
            if i + 9 + length > len(data):
                break
            self.chunks += op == self.CHUNK
            i += 9 + length
        self.offset += i
        return self.chunks


def replays(path: Path) -> tuple[bool, int, str]:
    """Reads the recording; `simulate` of its scenario over the same ticks must give every
    recorded channel bit for bit. Returns (complete, ticks, what differs or "")."""
    import contact_rs as cr

    rec = cr.read_run(path)
    n = len(rec)
    assert rec.scenario is not None
    sim = cr.simulate(rec.scenario.replace(duration=n * rec.scenario.dt))
    if len(sim) != n:
        return bool(rec.info["complete"]), n, f"the replay has {len(sim)} ticks"
    truth = ("f_e", "theta", "omega")
    differ = [
        ch
        for ch in cr.Run.channels()
        if (rec.info.get("has_truth") or ch not in truth)
        and getattr(rec, ch).tobytes() != getattr(sim, ch).tobytes()
    ]
    return bool(rec.info["complete"]), n, ", ".join(differ)


def minutes(text: str) -> float:
    """A positive, finite number of minutes (at most a day)."""
    try:
        m = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0 < m <= 24 * 60:
        raise argparse.ArgumentTypeError(f"must be in (0, 1440] minutes, got {text}")
    return m


def port(text: str) -> int:
    """A TCP port number."""
    try:
        p = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 1 <= p <= 65535:
        raise argparse.ArgumentTypeError(f"must be in 1..65535, got {text}")
    return p


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=minutes, default=30.0)
    ap.add_argument("--port", type=port, default=8799)
    ap.add_argument("--no-doc", action="store_true", help="print the figures only")
    args = ap.parse_args()
    seconds = args.minutes * 60.0
    subprocess.run(
        [
            "cargo",
            "build",
            "--release",
            "-q",
            "-p",
            "contact-io",
            "--features",
            "live",
            "--example",
            "record_run",
        ],
        cwd=ROOT,
        check=True,
    )
    ncpu = os.cpu_count() or 1
    pin = ["--cpu", str(ncpu - 1), "--writer-cpu", "0"] if ncpu >= 2 else []
    tmp = Path(tempfile.mkdtemp(prefix="soak-"))
    path = tmp / "soak.mcap"
    load_start = Path("/proc/loadavg").read_text().split()[:3]
    started = datetime.datetime.now(datetime.UTC)
    loop = subprocess.Popen(
        [
            str(ROOT / "target/release/examples/record_run"),
            "steel",
            "accel_velocity",
            str(path),
            "--realtime",
            "--no-miss-limit",
            "--seconds",
            str(seconds),
            "--live",
            "--live-port",
            str(args.port),
            *pin,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    client = FoxgloveClient(args.port)
    client.start()
    client.connected.wait(35)
    sweep = subprocess.Popen(
        [sys.executable, "-c", SWEEP, str(seconds)], stdout=subprocess.PIPE, text=True
    )
    t0 = time.monotonic()
    # (seconds, resident bytes, anonymous bytes, chunks in the file)
    samples: list[tuple[float, int, int, int]] = []
    chunks = ChunkCounter(path)
    try:
        while loop.poll() is None:
            rss = rss_bytes(loop.pid)
            if rss is not None:
                samples.append((time.monotonic() - t0, *rss, chunks.count()))
            time.sleep(SAMPLE_EVERY)
        out, err = loop.communicate()
    finally:
        if loop.poll() is None:
            loop.kill()
        client.stop.set()
        if client.sock is not None:
            client.sock.close()
        try:
            sweep_out = sweep.communicate(timeout=600)[0]
        finally:
            if sweep.poll() is None:
                sweep.kill()
    load_end = Path("/proc/loadavg").read_text().split()[:3]
    complete, ticks, differ = replays(path)
    summary = re.search(r"recorded .* \((\d+) messages, .*?(\d+) dropped\)", out)
    misses = re.search(r"deadline misses (\d+) \(longest run (\d+)\)", out)
    jitter = re.search(r"period jitter p50/p99/max ([\d.]+)/([\d.]+)/([\d.]+) us", out)
    index = re.search(r"(\d+) chunks; .* \((\d+) per chunk\)", out)
    dropped = int(summary.group(2)) if summary else None
    minute1 = min(samples, key=lambda s: abs(s[0] - 60.0)) if samples else (0.0, 0, 0, 0)
    last = samples[-1] if samples else (0.0, 0, 0, 0)
    after1 = [s[1] for s in samples if s[0] >= minute1[0]]
    growth = last[1] - minute1[1]
    # The summary index's growth over the same span: the chunks the file gained, each kept by
    # the writer at its heap size (the allocator's rounding is within the tolerance).
    per_chunk = int(index.group(2)) if index else None
    new_chunks = last[3] - minute1[3]
    index_growth = new_chunks * per_chunk if per_chunk is not None else None
    span_min = (last[0] - minute1[0]) / 60.0
    residual = growth - index_growth if index_growth is not None else None
    expected = round(seconds * 1000)
    checks = {
        "no dropped record": dropped == 0,
        f"the file complete with all {expected} ticks": complete and ticks == expected,
        "the recording replays bit for bit": complete and not differ,
        "resident memory flat from minute 1 to the end, the summary index's computed growth "
        "taken out (within 1 MiB)": residual is not None and abs(residual) <= RSS_TOLERANCE,
        "the live client connected throughout": client.error is None and client.ticks_seen > 0,
    }
    mib = 1 / (1 << 20)
    lines = [
        f"Measured {started:%Y-%m-%d %H:%M} UTC with `python scripts/soak.py --minutes "
        f"{args.minutes:g}`: `record_run steel accel_velocity --realtime --no-miss-limit "
        f"--seconds {seconds:g} --live {' '.join(pin)}`, a Foxglove WebSocket client subscribed "
        "to every channel, and a one-thread sweep pinned to CPU 0 running beside it. "
        f"{ncpu} CPUs, Linux {platform.release()}; load average {' '.join(load_start)} at the "
        f"start, {' '.join(load_end)} at the end.",
        "",
        "| figure | value |",
        "|---|---|",
        f"| ticks recorded / expected | {ticks} / {expected} |",
        f"| dropped records | {dropped if dropped is not None else 'unknown: ' + err[-200:]} |",
        f"| file complete (every CRC checked) | {complete} |",
        f"| replay bit for bit | {'yes' if complete and not differ else 'no: ' + differ} |",
        f"| deadline misses (longest run) | "
        f"{misses.group(1) + ' (' + misses.group(2) + ')' if misses else '?'} |",
        f"| period jitter p50/p99/max, us | {'/'.join(jitter.groups()) if jitter else '?'} |",
        f"| resident memory at minute 1 / at the end / max after minute 1, MiB | "
        f"{minute1[1] * mib:.2f} / {last[1] * mib:.2f} / {max(after1, default=0) * mib:.2f} "
        f"({len(samples)} samples, every {SAMPLE_EVERY:g} s) |",
        f"| of it anonymous (heap, stacks) at minute 1 / at the end, MiB | "
        f"{minute1[2] * mib:.2f} / {last[2] * mib:.2f} |",
        f"| chunks in the file at minute 1 / at the end | {minute1[3]} / {last[3]} "
        f"({new_chunks / span_min if span_min > 0 else 0:.1f} a minute) |",
        f"| growth from minute 1 to the end: resident / summary index (chunks x "
        f"{per_chunk if per_chunk is not None else '?'} B) / the rest, KiB | {growth / 1024:.1f} / "
        f"{index_growth / 1024 if index_growth is not None else float('nan'):.1f} / "
        f"{residual / 1024 if residual is not None else float('nan'):.1f} |",
        f"| live client: state messages received (gaps, out of order) | {client.ticks_seen} "
        f"({client.gaps}, {client.out_of_order}); all topics {client.counts}"
        f"{'; error: ' + client.error if client.error else ''} |",
        f"| sweep runs beside it | {sweep_out.strip() or '?'} |",
        "",
        *[f"- {'PASS' if ok else 'FAIL'}: {name}" for name, ok in checks.items()],
    ]
    block = "\n".join(lines)
    print(block)
    if not args.no_doc:
        from contact_rs import _docblocks

        text = DOC.read_text()
        if "soak" not in {b.name for b in _docblocks.parse(text, DOC)}:
            markers = _docblocks.begin_marker("soak", COMMAND), _docblocks.end_marker("soak")
            DOC.write_text(text.rstrip("\n") + "\n\n" + SECTION + "\n".join(markers) + "\n")
        _docblocks.replace(DOC, "soak", block + "\n")
    path.unlink(missing_ok=True)
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
