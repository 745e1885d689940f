"""Results on disk: one small JSON file per finished job, written atomically.

Layout under the output folder::

    runs/<cell id>/cell.json         what the cell is (task, estimator, protocol, hyperparameters)
    runs/<cell id>/run_00042.json    one hill-climbing run: scores per step, theta per step, wall time
    gradient/<job id>.json           one gradient-quality job (a task at one fixed policy)
    failed/<same relative path>      a job that failed twice: its last traceback

Every write goes to a temporary file in the destination folder and is moved into place with
``os.replace`` (atomic on POSIX), so a killed sweep never leaves a half-written result: a file is either
complete or absent. A file that does not parse (or fails the job's own check) counts as missing and is
recomputed. Nothing is kept in memory: readers stream over the files.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Protocol

__all__ = ["Job", "ResultStore", "read_json", "write_json_atomic"]


class Job(Protocol):
    """What the backends run: a picklable description whose result is a JSON-able dict."""

    @property
    def key(self) -> str:
        """Relative path (without ``.json``) of the job's result file."""
        ...

    def execute(self) -> dict[str, Any]:
        """Run the job (in a worker process) and return its result."""
        ...

    def is_valid(self, result: dict[str, Any]) -> bool:
        """Whether a stored result is complete for this job."""
        ...


def write_json_atomic(path: Path, payload: Any) -> None:
    """Write ``payload`` as JSON to ``path`` via a temporary file in the same folder and ``os.replace``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as handle:
            json.dump(payload, handle, separators=(",", ":"), allow_nan=True)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_json(path: Path) -> Any | None:
    """The parsed file, or ``None`` if it is missing or corrupt."""
    try:
        with open(path) as handle:
            return json.load(handle)
    except (OSError, ValueError):
        return None


class ResultStore:
    """The output folder's results.

    :param root: the output folder (``--out``)
    """

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def path(self, job: Job) -> Path:
        return self.root / f"{job.key}.json"

    def failure_path(self, job: Job) -> Path:
        return self.root / "failed" / f"{job.key}.json"

    def load(self, job: Job) -> dict[str, Any] | None:
        """The job's stored result if it is complete, else ``None``."""
        result = read_json(self.path(job))
        if isinstance(result, dict) and job.is_valid(result):
            return result
        return None

    def is_done(self, job: Job) -> bool:
        return self.load(job) is not None

    def save(self, job: Job, result: dict[str, Any]) -> None:
        write_json_atomic(self.path(job), result)
        self.failure_path(job).unlink(missing_ok=True)  # an earlier failure is superseded

    def save_failure(self, job: Job, error: str, attempts: int) -> None:
        write_json_atomic(self.failure_path(job), {"key": job.key, "attempts": attempts, "error": error})

    def failures(self) -> Iterator[dict[str, Any]]:
        """Every recorded failure (jobs that failed twice and have not succeeded since)."""
        folder = self.root / "failed"
        if not folder.is_dir():
            return
        for path in sorted(folder.rglob("*.json")):
            record = read_json(path)
            if isinstance(record, dict):
                yield record

    def write(self, relative: str, payload: Any) -> Path:
        """Write a side file (manifests, timings) atomically; returns its path."""
        path = self.root / relative
        write_json_atomic(path, payload)
        return path
