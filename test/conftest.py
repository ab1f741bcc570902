"""Project-wide pytest rules: a skipped test is a failed test here.

A test that cannot run on this machine must say so loudly (the developers' guide): an install step
is missing, or the test is wrong. xfail stays available for documented, expected failures.
"""

import pytest


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped tests count as failures in this project: {reason}"
