"""The repository speaks of the project only, and the README stays short.

Tracked text files under README.md, docs/, zoo_configs/, sb3_rsm/, envs/, benchmarks/ and tests/ must not talk
about how the work was done (numbered work sittings, "throwaway" or "prototype" code, "the lead", "this machine",
dates of work, issue numbers): they say what was measured and by which command. The README has at most
README_MAX_LINES lines, the zoo configs' entries at most three comment lines each, and the Markdown pages link
only files inside the repository.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("README.md", "docs", "zoo_configs", "sb3_rsm", "envs", "benchmarks", "research", "tests")
README_MAX_LINES = 250
YAML_COMMENT_LINES_PER_ENTRY = 3

PROCESS_TALK: dict[str, re.Pattern[str]] = {
    "a numbered work sitting": re.compile(r"\bsessions?[ -]?\d+", re.IGNORECASE),
    "throwaway code": re.compile(r"\bthrow-?away\b", re.IGNORECASE),
    "prototype code": re.compile(r"\bprototyp", re.IGNORECASE),
    "the lead": re.compile(r"\bthe lead\b", re.IGNORECASE),
    "this machine": re.compile(r"\bthis (?:[\w-]+ )?machine\b", re.IGNORECASE),
    "a loaded machine": re.compile(r"\bloaded machine\b", re.IGNORECASE),
    "an issue number": re.compile(r"\bissues? #?\d+", re.IGNORECASE),
    # "#14" after a space, a bracket or the start of a line; not a colour ("#333" is quoted), a Markdown anchor
    # (".md#section") or a comment ("# 14" has a space)
    "an issue reference": re.compile(r"(?:^|(?<=[\s(\[,;/]))#\d{1,4}\b"),
    "a date of work": re.compile(r"\b202[56]-(?:0[1-9]|1[0-2])-(?:0[1-9]|[12]\d|3[01])\b"),
}


# Matched texts tolerated per file (none: every tracked file is clean).
TOLERATED: dict[str, frozenset[str]] = {}


def _tracked_files() -> list[Path]:
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-z", "--", *SCANNED], cwd=ROOT, capture_output=True, check=True, text=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: no tracked files to scan")
    files = [ROOT / name for name in listed.split("\0") if name]
    return [path for path in files if path.is_file() and path != Path(__file__).resolve()]


def _text(path: Path) -> str | None:
    """The file's text, or None for a binary file (a NUL byte or no UTF-8 decoding)."""
    data = path.read_bytes()
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def process_talk(text: str) -> list[tuple[int, str, str]]:
    """(line number, what, the matched text) of every process-talk match in ``text``."""
    hits = []
    for number, line in enumerate(text.splitlines(), start=1):
        for what, pattern in PROCESS_TALK.items():
            hits += [(number, what, match.group(0)) for match in pattern.finditer(line)]
    return hits


@pytest.mark.parametrize(
    "text",
    [
        "measured in session 17",
        "Session-3 screens",
        "a throwaway patch",
        "a prototype of the model",
        "tuned by the lead",
        "on this machine",
        "on this 2-core machine",
        "13 min on a loaded machine",
        "see issue #18",
        "issue 38",
        "the options of issues #12/#14",
        "(#14)",
        "#16: the fix",
        "run on 2026-12-21",
        "2025-01-31",
    ],
)
def test_each_kind_of_process_talk_is_caught(text):
    assert process_talk(text), text


@pytest.mark.parametrize(
    "text",
    [
        'color="#333"',
        "facecolor='#1f77b4'",
        "[docs](docs/estimators.md#extensions-beyond-the-thesis-off-by-default)",
        "# 5 trials x 30 steps",
        "the leading coefficient; a lead of 4 % over ARS",
        "other tenants of a shared machine slow whole rounds",
        "seeds 2000-2399",
        "torch==2.13.0",
        "a session-scoped fixture",
    ],
)
def test_project_text_is_not_mistaken_for_process_talk(text):
    assert not process_talk(text), process_talk(text)


def test_no_tracked_file_talks_about_the_process():
    offenders = []
    for path in _tracked_files():
        text = _text(path)
        if text is None:
            continue
        name = path.relative_to(ROOT).as_posix()
        for number, what, matched in process_talk(text):
            if matched not in TOLERATED.get(name, frozenset()):
                offenders.append(f"{name}:{number}: {what} ({matched!r})")
    assert not offenders, "process talk in tracked files:\n" + "\n".join(offenders)


def test_the_readme_is_short():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines (at most {README_MAX_LINES})"


def yaml_comment_lines_per_entry(text: str) -> dict[str, int]:
    """Full-line comments of each top-level entry of a zoo config: those above it (after the previous entry) and
    those inside it. The file's opening comment block (up to its first blank line) belongs to no entry."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if not line.strip()), len(lines))
    counts: dict[str, int] = {}
    pending = 0
    current: str | None = None
    for line in lines[start:]:
        if line.lstrip().startswith("#"):
            if line.startswith("#"):
                pending += 1  # at column 0: a note on the next entry
            elif current is not None:
                counts[current] += 1
        elif line and not line[0].isspace():
            current = line.split(":", 1)[0]
            counts[current] = pending
            pending = 0
    return counts


def test_yaml_comment_counting():
    text = "# header\n# more header\n\n# note\n# note\nA:\n  # inside\n  x: 1  # inline\nB: {x: 1}\n"
    assert yaml_comment_lines_per_entry(text) == {"A": 3, "B": 0}


def test_zoo_config_entries_keep_their_notes_short():
    files = sorted((ROOT / "zoo_configs").rglob("*.yml"))
    assert files
    long = []
    for path in files:
        text = path.read_text()
        assert "docs/" in text, f"{path.relative_to(ROOT)} points to no docs page"
        for entry, count in yaml_comment_lines_per_entry(text).items():
            if count > YAML_COMMENT_LINES_PER_ENTRY:
                long.append(f"{path.relative_to(ROOT)}: {entry} has {count} comment lines")
    assert not long, "\n".join(long)


LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_the_pages_link_only_files_inside_the_repository():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    outside = []
    for page in pages:
        for target in LINK.findall(page.read_text()):
            if re.match(r"[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):  # a URL or an anchor on the page
                continue
            path = (page.parent / target.split("#", 1)[0]).resolve()
            if not path.is_relative_to(ROOT) or target.startswith("/"):
                outside.append(f"{page.relative_to(ROOT)}: {target}")
    assert not outside, "links outside the repository:\n" + "\n".join(outside)


RESULTS = ROOT / "docs" / "results"
PRODUCER = re.compile(r"`python -m ((?:benchmarks|research|sb3_rsm|envs)\.[\w.]+)[^`]*`")


@pytest.mark.parametrize(
    ("head", "module"),
    [
        ("`python -m benchmarks.untuned --tasks Dart0-v0`; seeds", "benchmarks.untuned"),
        ("`python -m envs.dart.calibration`; 2000 trials", "envs.dart.calibration"),
        ("`python -m pytest tests/test_dart_env.py`", None),
        ("`python -m numpy.f2py x`", None),
        ("python -m envs.dart.calibration (not quoted)", None),
    ],
)
def test_a_producer_is_a_quoted_command_of_a_project_module(head, module):
    found = PRODUCER.search(head)
    assert (found.group(1) if found else None) == module


def test_results_pages_are_written_by_a_command_that_exists():
    """Every page under docs/results/ is a command's Markdown output, included verbatim by a guide page: it names its
    command at its top, and that command's module is in the repository."""
    pages = sorted(RESULTS.glob("*.md"))
    assert pages, "docs/results/ holds the generated results pages"
    including = "\n".join(p.read_text() for p in (ROOT / "docs").glob("*.md"))
    for page in pages:
        head = "\n".join(page.read_text().splitlines()[:4])
        found = PRODUCER.search(head)
        assert found, f"{page.relative_to(ROOT)}: no `python -m ...` command at its top"
        module = ROOT / Path(*found.group(1).split("."))
        assert module.with_suffix(".py").is_file() or (module / "__main__.py").is_file(), found.group(1)
        assert f"results/{page.name}" in including, f"{page.relative_to(ROOT)} is included by no page of docs/"


def _section(text: str, heading: str) -> str:
    """The lines from ``heading`` up to the next heading of the same level (``## ``)."""
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start : end if end >= 0 else len(text)]


def _table_rows(text: str) -> list[str]:
    """The body rows of the Markdown tables in ``text`` (header and separator rows left out)."""
    lines = text.splitlines()
    return [
        line
        for i, line in enumerate(lines)
        if line.startswith("| ") and not set(line) <= set("|-: ") and i + 1 < len(lines) and not lines[i + 1].startswith("|--")
    ]


def test_table_rows_are_told_from_headers():
    rows = _table_rows("| a | b |\n|---|---|\n| 1 | 2 |\n| 3 | 4 |\n\ntext\n")
    assert rows == ["| 1 | 2 |", "| 3 | 4 |"]


def test_the_readme_results_tables_are_quoted_from_the_generated_pages():
    """Every row of a table in the README's results section is a line of a page under docs/results/ (written by the
    command at that page's top), so the README's figures are the benchmarks' own output, not typed."""
    section = _section((ROOT / "README.md").read_text(), "## Results against peers")
    generated = {line for page in RESULTS.glob("*.md") for line in page.read_text().splitlines()}
    rows = _table_rows(section)
    assert rows, "the README's results section has tables"
    typed = [row for row in rows if row not in generated]
    assert not typed, "README rows found in no docs/results page:\n" + "\n".join(typed)
