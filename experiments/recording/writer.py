"""The MCAP file one evaluation writes: JSON channels, simulation-time stamps, metadata.

Every message is stamped with simulation time in ns. Several episodes (the highway's seeds,
the warehouse's start cells) follow one another on one time line: each episode starts
``EPISODE_GAP_S`` after the previous one's last message, and every message also carries its
``episode`` and its episode-local ``time``. Stamps never go back, so message order is time order.

Why a writer process: a ring step takes about 70 us, and encoding plus ``mcap``'s own work for a
step's messages takes about as long again. So by default the evaluating process only hands over
raw data (the arrays a step already made, in batches) and a forked child process encodes and
writes the file, on a second core. ``inline=True`` (or a one-core machine) does it all in-process;
both write the same messages.
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import msgspec
from mcap.writer import CompressionType, Writer

from experiments.recording.schemas import schema_bytes

EPISODE_GAP_S = 1.0
NS = 1_000_000_000
BATCH = 256  # entries handed to the writer process at a time

# An encoder turns raw data into messages: encoder(ns, *args) -> [(topic, schema, message or JSON bytes)].
Encoder = Callable[..., Iterable[tuple[str, str, Any]]]


def stamp(ns: int) -> dict[str, int]:
    """A Foxglove ``time`` ({sec, nsec})."""
    return {"sec": ns // NS, "nsec": ns % NS}


def jsonable(value: Any) -> Any:
    """numpy scalars and arrays to plain JSON; NaN and infinities to null (JSON has neither)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return jsonable(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


class JsonTemplate:
    """A JSON message whose numbers change and whose shape does not, encoded by splicing.

    Built from a sample in which each changing value is the string ``HOLE``; ``fill`` puts the
    encoded values in, in the order the holes appear in the encoded sample.
    """

    HOLE = "@@hole@@"

    def __init__(self, sample: Any) -> None:
        self.fragments = msgspec.json.encode(sample).split(f'"{self.HOLE}"'.encode())
        self.holes = len(self.fragments) - 1
        self._parts: list[bytes] = [b""] * (2 * self.holes + 1)
        self._parts[0::2] = self.fragments

    def fill(self, values: list[bytes]) -> bytes:
        if len(values) != self.holes:
            raise ValueError(f"values: the template has {self.holes} holes, got {len(values)}")
        self._parts[1::2] = values
        return b"".join(self._parts)


def encode_numbers(values: list[float | int]) -> list[bytes]:
    """Each number as JSON text (NaN and infinities as null), in one fast encoder call."""
    text = msgspec.json.encode(values)[1:-1]
    return text.split(b",") if text else []


def _numpy_hook(value: Any) -> Any:
    """What msgspec cannot encode itself: numpy arrays and scalars (NaN and infinities become null)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"record: cannot write a {type(value).__name__} as JSON")


class McapSink:
    """Owns the file: registers a schema and a channel on a topic's first message (zstd chunks)."""

    def __init__(self, path: Path) -> None:
        self._stream = path.open("wb")
        self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="tmarl experiments.recording")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._encode = msgspec.json.Encoder(enc_hook=_numpy_hook).encode
        self._encoders: dict[int, Encoder] = {}

    def message(self, topic: str, schema: str, ns: int, message: Any) -> None:
        if topic not in self._channels:
            if schema not in self._schemas:
                self._schemas[schema] = self._writer.register_schema(schema, "jsonschema", schema_bytes(schema))
            self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[schema])
        data = message if isinstance(message, bytes) else self._encode(message)
        self._writer.add_message(self._channels[topic], log_time=ns, data=data, publish_time=ns)

    def apply(self, entry: tuple) -> None:
        """One entry of the recorder's stream: a message, an encoder call, an encoder, or metadata."""
        kind = entry[0]
        if kind == "message":
            self.message(*entry[1:])
        elif kind == "call":
            _, key, ns, args = entry
            for topic, schema, message in self._encoders[key](ns, *args):
                self.message(topic, schema, ns, message)
        elif kind == "encoder":
            self._encoders[entry[1]] = entry[2]
        else:
            _, name, values = entry
            self._writer.add_metadata(name, values)

    def close(self) -> None:
        self._writer.finish()  # does not close the stream
        self._stream.close()


def _serve(path: Path, conn: Any) -> None:
    """The writer process: apply batches until None, then finish the file; report a failure in one line."""
    sink = McapSink(path)
    try:
        while (batch := conn.recv()) is not None:
            for entry in batch:
                sink.apply(entry)
        sink.close()
        conn.send(None)
    except Exception as error:  # reported to the evaluating process, which raises it
        conn.send(f"{type(error).__name__}: {error}")


class Recorder:
    """The evaluating process's side: the clock, and entries for the sink (here or in the writer process)."""

    def __init__(self, path: Path, inline: bool | None = None) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.inline = self.default_inline() if inline is None else inline
        self._sink: McapSink | None = None
        self._batch: list[tuple] = []
        if self.inline:
            self._sink = McapSink(path)
        else:
            self._conn, child = mp.get_context("fork").Pipe()
            self._process = mp.get_context("fork").Process(target=_serve, args=(path, child), daemon=True)
            self._process.start()
            child.close()
        self._offset_ns = 0
        self._last_ns = 0
        self._started = False  # any message yet
        self._next_key = 0
        self.episode = -1
        self._closed = False

    @staticmethod
    def default_inline() -> bool:
        """In-process writing where a writer process cannot help: one CPU, or no fork."""
        return (os.cpu_count() or 1) < 2 or "fork" not in mp.get_all_start_methods()

    # -- time ------------------------------------------------------------------------------

    def begin_episode(self) -> int:
        """Start the next episode's clock after the last message; returns its index."""
        self.episode += 1
        if self._started:
            self._offset_ns = self._last_ns + round(EPISODE_GAP_S * NS)
        return self.episode

    def time_ns(self, local_s: float) -> int:
        """Log time of an episode-local simulation time; never before the last message."""
        ns = max(self._offset_ns + round(local_s * NS), self._last_ns)
        self._last_ns, self._started = ns, True
        return ns

    # -- entries ---------------------------------------------------------------------------

    def _put(self, entry: tuple) -> None:
        if self._sink is not None:
            self._sink.apply(entry)
            return
        self._batch.append(entry)
        if len(self._batch) >= BATCH:
            self._flush()

    def _flush(self) -> None:
        if self._batch:
            try:
                self._conn.send(self._batch)
            except OSError:
                raise RuntimeError(f"record: the writer process of {self.path} stopped: {self._failure()}") from None
            self._batch = []

    def write(self, topic: str, schema: str, ns: int, message: Any) -> None:
        """A message (JSON-able: numpy values are converted), or its JSON bytes; ``ns`` from ``time_ns``."""
        self._put(("message", topic, schema, ns, message))

    def encoder(self, encoder: Encoder) -> int:
        """Hand over an encoder (picklable) once; ``call`` then sends it only raw data."""
        key = self._next_key
        self._next_key += 1
        self._put(("encoder", key, encoder))
        return key

    def call(self, key: int, ns: int, *args: Any) -> None:
        self._put(("call", key, ns, args))

    def metadata(self, name: str, values: dict[str, Any]) -> None:
        """MCAP metadata: string values, JSON-encoded where they are not strings."""
        record = {str(k): v if isinstance(v, str) else json.dumps(v) for k, v in values.items()}
        self._put(("metadata", name, record))

    def _failure(self, wait_s: float | None = 5.0) -> str:
        """The writer process's last word: "None" when it finished the file, else its error."""
        try:
            return str(self._conn.recv()) if self._conn.poll(wait_s) else "no answer"
        except (EOFError, OSError):
            return f"exit code {self._process.exitcode}"

    def close(self) -> None:
        """Finish the file (after the writer process has written everything)."""
        if self._closed:
            return
        self._closed = True
        if self._sink is not None:
            self._sink.close()
            return
        self._flush()
        self._conn.send(None)
        problem = self._failure(wait_s=None)  # as long as the backlog takes; EOF if the process died
        self._process.join(timeout=60)
        if problem != "None":
            raise RuntimeError(f"record: writing {self.path} failed: {problem}")

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
