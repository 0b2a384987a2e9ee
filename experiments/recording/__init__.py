"""MCAP recordings of evaluation episodes, for Foxglove and for ``experiments.replay``.

``Recorder`` owns the file; ``record(env, recorder)`` wraps an env so that it records itself;
``read_recording`` loads one back. Topics and their schemas: ``schemas.py``; the README lists them.
"""

from experiments.recording.reader import Recording, RecordingError, read_recording
from experiments.recording.wrappers import record
from experiments.recording.writer import Recorder

__all__ = ["Recorder", "Recording", "RecordingError", "read_recording", "record"]
