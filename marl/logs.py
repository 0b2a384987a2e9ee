"""Training logs through TorchRL's loggers: CSV and TensorBoard side by side."""

from __future__ import annotations

from pathlib import Path

from torchrl.record.loggers.csv import CSVLogger
from torchrl.record.loggers.tensorboard import TensorboardLogger


class TrainingLog:
    """A callback writing every scalar of every batch, against frames, to CSV and TensorBoard."""

    def __init__(self, folder: Path, name: str) -> None:
        self.loggers = [CSVLogger(name, log_dir=str(folder)), TensorboardLogger(name, log_dir=str(folder))]

    def log(self, stats: dict[str, float], step: int, prefix: str = "train") -> None:
        for key, value in stats.items():
            for logger in self.loggers:
                logger.log_scalar(f"{prefix}/{key}", float(value), step=step)

    def __call__(self, learner, stats: dict[str, float]) -> None:
        self.log(stats, learner.frames_done)
