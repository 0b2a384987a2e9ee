"""Reading a recording back: its messages by topic (decoded JSON) and its metadata.

A file that is not a complete MCAP file (truncated, or something else entirely) raises
``RecordingError`` with one line that says so; the mcap library's own exceptions stay inside.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.reader import make_reader

MAGIC = b"\x89MCAP0\r\n"  # an MCAP file begins and ends with these bytes


class RecordingError(Exception):
    """A recording that cannot be read; ``str()`` is one line naming the file."""


@dataclass
class Recording:
    path: Path
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    messages: dict[str, list[tuple[int, dict[str, Any]]]] = field(default_factory=lambda: defaultdict(list))
    schemas: dict[str, str] = field(default_factory=dict)  # topic -> schema name

    def topic(self, name: str) -> list[dict[str, Any]]:
        """The decoded messages of ``name``, in log-time order."""
        return [message for _, message in self.messages.get(name, [])]

    def meta(self, name: str) -> dict[str, Any]:
        """Metadata record ``name``, its values JSON-decoded where they are JSON."""
        out = {}
        for key, value in self.metadata.get(name, {}).items():
            try:
                out[key] = json.loads(value)
            except ValueError:
                out[key] = value
        return out


def read_recording(path: Path) -> Recording:
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    with path.open("rb") as stream:
        head = stream.read(len(MAGIC))
        stream.seek(max(0, path.stat().st_size - len(MAGIC)))
        tail = stream.read(len(MAGIC))
    if head != MAGIC:
        raise RecordingError(f"{path}: not an MCAP file (it does not begin with MCAP's magic bytes)")
    if tail != MAGIC:
        raise RecordingError(f"{path}: a truncated MCAP file (it has no end: was the recording run stopped?)")
    recording = Recording(path)
    try:
        with path.open("rb") as stream:
            reader = make_reader(stream)
            for record in reader.iter_metadata():
                recording.metadata[record.name] = dict(record.metadata)
            for schema, channel, message in reader.iter_messages(log_time_order=True):
                recording.schemas[channel.topic] = schema.name if schema else ""
                recording.messages[channel.topic].append((message.log_time, json.loads(message.data)))
    except Exception as error:  # mcap raises many kinds (bad magic, end of file, bad lengths, CRCs)
        reason = " ".join(str(error).split()) or type(error).__name__
        raise RecordingError(f"{path}: a damaged MCAP file ({reason})") from None
    if not recording.messages:
        raise RecordingError(f"{path}: an MCAP file without messages")
    return recording
