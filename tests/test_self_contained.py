"""The repository is self-contained: no tracked file points at anything outside it.

A clone has no folder of notes beside it: the definitions the model cites are in
``docs/domain.md`` and the bench's numpy yardstick is ``bench/yardstick.py``.
"""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

OUTSIDE = re.compile(
    rb"\.\./shared|shared/peers|/work/shared|domain[- _]notes|step_numpy", re.IGNORECASE
)
"""References to the files beside the repository that a clone does not have."""


def tracked_files() -> list[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, check=True, capture_output=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git work tree (an sdist or an installed copy)")
    return [name for name in out.decode().split("\0") if name]


def test_no_tracked_file_refers_outside_the_repository():
    this = Path(__file__).resolve().relative_to(ROOT).as_posix()
    offenders = []
    for name in tracked_files():
        path = ROOT / name
        if name == this or not path.is_file():
            continue
        for number, line in enumerate(path.read_bytes().splitlines(), 1):
            if OUTSIDE.search(line):
                offenders.append(f"{name}:{number}: {line.decode(errors='replace').strip()}")
    assert not offenders, "references outside the repository:\n" + "\n".join(offenders)


def test_the_pattern_catches_what_a_clone_lacks():
    for text in (
        b"see .." + b"/shared/domain-notes.md",  # spelt in parts: this file names no such path
        b"(domain notes \xc2\xa73)",
        b"(Domain-notes s4)",
        b'Path(...) / "shared" / "peers" / "step_numpy.py"',
    ):
        assert OUTSIDE.search(text), text
    assert not OUTSIDE.search(b"see docs/domain.md \xc2\xa73, a shared file system")
