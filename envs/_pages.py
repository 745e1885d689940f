"""The command line a generated results page is headed by, and writing the page (``--report PATH``).

Shared by every command that writes a page under ``docs/results/``: the environments' calibration commands here, the
benchmarks, the research scripts and the estimators' demo (``envs`` is the package all of them import).
"""

from __future__ import annotations

import shlex
from collections.abc import Sequence
from pathlib import Path

__all__ = ["publish_page", "recorded_command"]


def recorded_command(module: str, argv: Sequence[str], dropped: Sequence[str] = ("--report",)) -> str:
    """``python -m module argv`` without the options in ``dropped`` and their values (``--flag value`` and
    ``--flag=value``): those that do not change the results. Arguments with spaces or quotes are quoted for the shell
    (``shlex.join``), so the line can be pasted back.

    :param module: the module run with ``python -m``
    :param argv: its arguments
    :param dropped: options left out of the line
    """
    kept: list[str] = []
    skip_value = False
    for arg in argv:
        if skip_value:
            skip_value = False
        elif arg in dropped:
            skip_value = True
        elif not arg.startswith(tuple(f"{flag}=" for flag in dropped)):
            kept.append(arg)
    return shlex.join(["python", "-m", module, *kept])


def publish_page(text: str, report: Path | None) -> str:
    """Print a page, write it to ``report`` when given, and return it."""
    if report is not None:
        report.write_text(text)
    print(text, end="")
    return text
