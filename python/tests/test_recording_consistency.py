"""Recordings that lie: a file whose CRCs all check but whose content contradicts itself
(rewritten by another program with ticks reordered, dropped or doubled, a second state
channel, times that are not their ticks', metadata repeated or contradictory, counts of the
wrong type or at odds with the summary) never reads as complete: `read_run` gives
`complete=False` with a `damage` naming what and where, or raises `RecordingError`. And a
recording rewritten by the `mcap` library with any compression the MCAP specification defines
reads whole, bit for bit.

Each hostile file is read in a child process of its own process group, killed whole past its
time limit."""

from __future__ import annotations

import json
import pathlib
import random
import struct
import textwrap
import zlib
from collections.abc import Callable
from typing import Any

import contact_rs as cr
import numpy as np
import pytest
from hostile_child import ok_json

mcap_reader = pytest.importorskip("mcap.reader")
mcap_writer = pytest.importorskip("mcap.writer")

STATE = "/contact/state"
EVENTS = "/contact/events"
DIAGNOSTICS = "/contact/diagnostics"
LIMIT_S = 60.0

READ = textwrap.dedent(
    """
    import json, sys
    import contact_rs as cr
    try:
        r = cr.read_run(sys.argv[1])
    except cr.RecordingError as e:
        print(json.dumps({"error": "RecordingError", "message": str(e)}))
    else:
        info = r.info
        print(json.dumps({"complete": info["complete"], "damage": info["damage"], "n": len(r),
                          "force": r.force.tobytes().hex()}))
    """
)


def read_in_child(path: pathlib.Path) -> dict[str, Any]:
    """`read_run(path)` in a child process (own process group, killed whole past the limit)."""
    return ok_json(READ, str(path), timeout=LIMIT_S)


class Msg:
    """One message of a recording, its payload decoded."""

    def __init__(self, topic: str, body: Any, log_time: int, sequence: int) -> None:
        self.topic, self.body, self.log_time, self.sequence = topic, body, log_time, sequence


class Recording:
    """A recording's schemas, messages (in file order) and metadata, to edit and write again."""

    def __init__(self, path: pathlib.Path) -> None:
        with open(path, "rb") as f:
            reader = mcap_reader.make_reader(f)
            self.schemas: dict[str, tuple[str, str, bytes]] = {}
            self.messages: list[Msg] = []
            self.extra_channels: list[str] = []
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                self.schemas[channel.topic] = (schema.name, schema.encoding, schema.data)
                self.messages.append(
                    Msg(
                        channel.topic,
                        json.loads(message.data),
                        message.log_time,
                        message.sequence,
                    )
                )
            self.metadata: list[tuple[str, dict[str, str]]] = [
                (m.name, dict(m.metadata)) for m in reader.iter_metadata()
            ]

    def of(self, topic: str) -> list[int]:
        """Indices of the messages on `topic`."""
        return [i for i, m in enumerate(self.messages) if m.topic == topic]

    def write(
        self,
        path: pathlib.Path,
        compression: Any = None,
        chunk_size: int = 1 << 16,
    ) -> None:
        kind = compression if compression is not None else mcap_writer.CompressionType.NONE
        with open(path, "wb") as f:
            w = mcap_writer.Writer(f, compression=kind, chunk_size=chunk_size)
            w.start(profile="", library="a rewrite by the mcap package")
            channels: dict[str, int] = {}
            for topic, (name, encoding, data) in self.schemas.items():
                sid = w.register_schema(name=name, encoding=encoding, data=data)
                channels[topic] = w.register_channel(
                    topic=topic, message_encoding="json", schema_id=sid
                )
            extra = {}
            for topic in self.extra_channels:
                name, encoding, data = self.schemas[topic]
                sid = w.register_schema(name=name, encoding=encoding, data=data)
                extra[topic] = w.register_channel(
                    topic=topic, message_encoding="json", schema_id=sid
                )
            for name, entries in self.metadata:
                w.add_metadata(name, entries)
            for m in self.messages:
                channel = extra.get(m.topic[1:]) if m.topic.startswith("+") else None
                w.add_message(
                    channel_id=channel if channel is not None else channels[m.topic],
                    log_time=m.log_time,
                    data=json.dumps(m.body).encode(),
                    publish_time=m.log_time,
                    sequence=m.sequence,
                )
            w.finish()


def signed(entries: dict[str, str]) -> dict[str, str]:
    """`entries` with the CRC-32 the recorder keeps over its metadata (key NUL value NUL, in
    key order), as a careful forger would write it."""
    body = {k: v for k, v in entries.items() if k != "crc32"}
    data = b"".join(k.encode() + b"\0" + v.encode() + b"\0" for k, v in sorted(body.items()))
    return {**body, "crc32": f"{zlib.crc32(data):08x}"}


@pytest.fixture(scope="module")
def original(tmp_path_factory: pytest.TempPathFactory) -> tuple[pathlib.Path, cr.Run]:
    path = tmp_path_factory.mktemp("lie") / "run.mcap"
    run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity", duration=1.0), record=path)
    assert cr.read_run(path).info["complete"]
    return path, run


def reverse(r: Recording) -> None:
    idx = r.of(STATE)
    states = [r.messages[i] for i in idx]
    for i, m in zip(idx, reversed(states)):
        r.messages[i] = m


def shuffle(r: Recording) -> None:
    idx = r.of(STATE)
    states = [r.messages[i] for i in idx]
    random.Random(7).shuffle(states)
    for i, m in zip(idx, states):
        r.messages[i] = m


def duplicate(r: Recording) -> None:
    i = r.of(STATE)[100]
    r.messages.insert(i + 1, r.messages[i])


def drop_one(r: Recording) -> None:
    del r.messages[r.of(STATE)[100]]


def drop_last(r: Recording) -> None:
    del r.messages[r.of(STATE)[-1]]


def second_channel(r: Recording) -> None:
    r.extra_channels.append(STATE)
    for i in r.of(STATE)[:5]:
        m = r.messages[i]
        r.messages.append(Msg("+" + STATE, m.body, m.log_time, m.sequence))


def shifted_time(r: Recording) -> None:
    m = r.messages[r.of(STATE)[200]]
    m.body["t"] = m.body["t"] + 0.01


def repeated_config(r: Recording) -> None:
    r.metadata.append(next(m for m in r.metadata if m[0] == "contact_rs.config"))


def contradictory_dt(r: Recording) -> None:
    for k, (name, entries) in enumerate(r.metadata):
        if name == "contact_rs.run":
            r.metadata[k] = (name, signed({**entries, "dt": "0.002"}))


def final(r: Recording) -> dict[str, Any]:
    body: dict[str, Any] = r.messages[r.of(DIAGNOSTICS)[-1]].body
    assert body["kind"] == "final"
    return body


def dropped_as(value: Any) -> Callable[[Recording], None]:
    def edit(r: Recording) -> None:
        final(r)["dropped_records"] = value

    return edit


def dropped_unsaid(r: Recording) -> None:
    del final(r)["dropped_records"]


def dropped_decreasing(r: Recording) -> None:
    r.messages[r.of(DIAGNOSTICS)[0]].body["dropped_records"] = 5


def final_twice(r: Recording) -> None:
    i = r.of(DIAGNOSTICS)[-1]
    r.messages.insert(i, r.messages[i])


def no_events(r: Recording) -> None:
    assert r.of(EVENTS), "the run has mode events"
    r.messages = [m for m in r.messages if m.topic != EVENTS]


def event_late(r: Recording) -> None:
    r.messages[r.of(EVENTS)[0]].body["tick"] += 1


def truth_gone_once(r: Recording) -> None:
    body = r.messages[r.of(STATE)[50]].body
    for k in [k for k in body if k.startswith("truth_")]:
        del body[k]


def mode_changed(r: Recording) -> None:
    r.messages[r.of(STATE)[10]].body["mode"] = 3


def mode_name_contradicts(r: Recording) -> None:
    body = r.messages[r.of(STATE)[10]].body
    body["mode_name"] = "fault"


LIES: dict[str, tuple[Callable[[Recording], None], str]] = {
    "reversed": (reverse, "tick"),
    "shuffled": (shuffle, "tick"),
    "duplicated": (duplicate, "after tick"),
    "missing": (drop_one, "missing"),
    "missing at the end": (drop_last, "final diagnostics"),
    "second state channel": (second_channel, "second channel"),
    "t off its tick": (shifted_time, "t ="),
    "repeated configuration": (repeated_config, "repeated"),
    "contradictory dt": (contradictory_dt, "contradicts"),
    "dropped_records a string": (dropped_as("0"), "dropped_records"),
    "dropped_records negative": (dropped_as(-1), "dropped_records"),
    "dropped_records fractional": (dropped_as(0.5), "dropped_records"),
    "dropped_records missing": (dropped_unsaid, "dropped_records"),
    "dropped_records decreasing": (dropped_decreasing, "never decreases"),
    "two final diagnostics": (final_twice, "final"),
    "mode events removed": (no_events, "without a mode event"),
    "mode event a tick late": (event_late, "mode event"),
    "ground truth in some ticks only": (truth_gone_once, "ground truth"),
    "mode changed without its event": (mode_changed, "mode"),
    "mode name contradicting its code": (mode_name_contradicts, "mode_name"),
}


@pytest.mark.parametrize("name", list(LIES))
def test_a_recording_that_contradicts_itself_is_never_complete(
    name: str, original: tuple[pathlib.Path, cr.Run], tmp_path: pathlib.Path
) -> None:
    source, run = original
    edit, says = LIES[name]
    r = Recording(source)
    edit(r)
    path = tmp_path / "lie.mcap"
    r.write(path, mcap_writer.CompressionType.ZSTD)
    got = read_in_child(path)
    if "error" in got:
        assert says in got["message"], got
        return
    assert got["complete"] is False, f"{name}: read as complete"
    assert got["damage"] and says in got["damage"], got
    # What is read is a prefix of the recorded run, its values unchanged.
    n = got["n"]
    assert n <= len(run)
    assert bytes.fromhex(got["force"]) == run.force[:n].tobytes()


def test_counts_at_odds_with_the_summary_statistics_are_damage(
    original: tuple[pathlib.Path, cr.Run], tmp_path: pathlib.Path
) -> None:
    """The Statistics record edited (one message fewer than the file holds) and the summary's
    CRC cleared (zero: "not computed", which the specification allows)."""
    data = bytearray(original[0].read_bytes())
    o = 8
    stats = footer = None
    while o < len(data) - 8:
        op, length = data[o], struct.unpack_from("<Q", data, o + 1)[0]
        if op == 0x0B:
            stats = o + 9
        if op == 0x02:
            footer = o + 9
        o += 9 + length
    assert stats is not None and footer is not None
    count = struct.unpack_from("<Q", data, stats)[0]
    struct.pack_into("<Q", data, stats, count - 1)
    struct.pack_into("<I", data, footer + 16, 0)
    path = tmp_path / "stats.mcap"
    path.write_bytes(bytes(data))
    got = read_in_child(path)
    assert got.get("complete") is False, got
    assert "statistics" in got["damage"], got


COMPRESSIONS = ["NONE", "LZ4", "ZSTD"]


@pytest.mark.parametrize("compression", COMPRESSIONS)
def test_a_recording_rewritten_with_any_compression_reads_whole(
    compression: str, original: tuple[pathlib.Path, cr.Run], tmp_path: pathlib.Path
) -> None:
    source, run = original
    path = tmp_path / f"{compression.lower()}.mcap"
    # Small chunks: many of them, each compressed on its own.
    Recording(source).write(path, getattr(mcap_writer.CompressionType, compression), 1 << 14)
    got = read_in_child(path)
    assert got.get("complete") is True, got
    assert got["n"] == len(run)
    back = cr.read_run(path)
    for name in ("t", "force", "command", "position"):
        assert getattr(back, name).tobytes() == getattr(run, name).tobytes(), name
    assert np.array_equal(back.mode, run.mode)


def test_a_compression_mcap_does_not_define_is_an_error_not_an_empty_read(
    original: tuple[pathlib.Path, cr.Run], tmp_path: pathlib.Path
) -> None:
    """Every chunk of an LZ4 rewrite relabelled `lz5` (same length, so the file stays whole)."""
    source, _ = original
    lz4 = tmp_path / "lz4.mcap"
    Recording(source).write(lz4, mcap_writer.CompressionType.LZ4, 1 << 14)
    data = bytearray(lz4.read_bytes())
    o, chunks = 8, 0
    while o < len(data) - 8:
        op, length = data[o], struct.unpack_from("<Q", data, o + 1)[0]
        if op == 0x06:
            # Chunk: start and end times, uncompressed size, CRC, then the compression string.
            at = o + 9 + 8 + 8 + 8 + 4
            assert struct.unpack_from("<I", data, at)[0] == 3 and data[at + 4 : at + 7] == b"lz4"
            data[at + 4 : at + 7] = b"lz5"
            chunks += 1
        o += 9 + length
    assert chunks > 1
    path = tmp_path / "lz5.mcap"
    path.write_bytes(bytes(data))
    got = read_in_child(path)
    assert got.get("error") == "RecordingError", got
    assert "`lz5`, which MCAP does not define" in got["message"], got
