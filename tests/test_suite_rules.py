"""The suite's own rules (tests/conftest.py): in CI a skipped test fails the run."""

from pathlib import Path

import pytest

pytest_plugins = ["pytester"]

CONFTEST = (Path(__file__).parent / "conftest.py").read_text()
SKIPPING = """
import pytest

def test_skipped():
    pytest.skip("no such thing")

def test_passes():
    pass
"""
SKIPPED_MODULE = """
import pytest

pytest.importorskip("no_such_module_aemrs")

def test_never_collected():
    pass
"""


@pytest.fixture
def suite(pytester):
    pytester.makeconftest(CONFTEST)
    return pytester


def test_a_skip_fails_the_run_in_ci(suite, monkeypatch):
    monkeypatch.setenv("CI", "true")
    suite.makepyfile(test_skipping=SKIPPING)
    result = suite.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*skipped in CI (CI=true)*no such thing*"])
    suite.makepyfile(test_skipping="def test_passes():\n    pass\n", test_module=SKIPPED_MODULE)
    result = suite.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(errors=1)  # a module skipped whole: a collection error, run stops
    result.stdout.fnmatch_lines(["*skipped in CI (CI=true)*no_such_module_aemrs*"])
    assert result.ret != 0


def test_outside_ci_a_skip_is_a_skip(suite, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    suite.makepyfile(test_skipping=SKIPPING, test_module=SKIPPED_MODULE)
    result = suite.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, skipped=2)
    assert result.ret == 0
