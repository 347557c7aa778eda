"""Suite-wide rules: in CI (``CI=true``) a skipped test fails the run.

Every dependency the tests use is required or in the ``dev`` extra, so a skip means a broken
install: CI must not turn it into a green run with fewer tests.
"""

import os

import pytest


def skips_fail() -> bool:
    """True in CI, where a skipped test or module counts as a failure."""
    return os.environ.get("CI", "").lower() == "true"


def _fail_a_skip(report) -> None:
    if report.skipped and not hasattr(report, "wasxfail") and skips_fail():
        reason = report.longrepr[-1] if isinstance(report.longrepr, tuple) else report.longrepr
        report.outcome = "failed"
        report.longrepr = f"skipped in CI (CI=true), which counts as a failure: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_a_skip(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_a_skip(outcome.get_result())


@pytest.fixture(scope="session")
def viewer_url():
    """The URL of a rerun gRPC server on 127.0.0.1 that takes streams, as a viewer does."""
    import socket

    import rerun as rr

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = rr.RecordingStream("aemrs-test-viewer")
    yield server.serve_grpc(grpc_port=port)
    server.disconnect()
