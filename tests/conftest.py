"""Setup of the whole test suite.

The slow parts (each lesson's one nbmake run, the site build that shows its
outputs, the editions' autograde passes, and the browser tests of the lessons in
a pytest of their own, ``_relay``) start in the background as soon as the tests
are collected, if a collected test needs them, so that they run while the other
tests do; the tests that read them wait for them, and run last.
"""

from pathlib import Path

import pytest

import suspension


def pytest_configure(config):
    # One BLAS thread, as every lesson asks in its first cell: importing the
    # library leaves the thread count alone (tests/test_package.py checks that).
    suspension.limit_blas_threads()
    import _relay

    _relay.watch_parent()  # in the browser tests' own pytest only


# Tests that wait for background work run after the others, those that wait longest last:
# the site (built from the lessons' runs), then its browser tests while its PDF prints (in the
# build's thread, _site), then the PDF's tests, and last the editions' autograde passes,
# which run at a lower CPU priority (_editions) and are the session's filler work.
BACKGROUND = (({"lesson_runs"}, 2), ({"built"}, 3), ({"site"}, 4), ({"site_url"}, 5),
              ({"course_pdf"}, 6), ({"runs"}, 7))


def _rank(item) -> int:
    names = set(getattr(item, "fixturenames", ()))
    ranks = [rank for needs, rank in BACKGROUND if names & needs]
    if ranks:
        return max(ranks)
    return 1 if item.get_closest_marker("browser") else 0


def pytest_collection_modifyitems(session, config, items):
    items.sort(key=_rank)  # stable: the order within each group stays


def _lessons_of(item, lessons) -> set:
    """The lessons a test of one lesson is parametrized with (empty: not such a test)."""
    params = getattr(getattr(item, "callspec", None), "params", {})
    return {value for value in params.values() if isinstance(value, Path) and value in lessons}


def pytest_collection_finish(session):
    if session.config.option.collectonly:
        return
    from _executed import LESSONS, RUNNER

    needed, lessons = set(), set()
    for item in session.items:
        names = set(getattr(item, "fixturenames", ())) & {"lesson_runs", "site", "site_url", "runs"}
        needed |= names
        if "lesson_runs" in names:
            lessons |= _lessons_of(item, LESSONS) or set(LESSONS)
    if needed & {"site", "site_url"}:
        lessons = set(LESSONS)
    if lessons:
        RUNNER.timeout = session.config.getoption("nbmake_timeout")
        RUNNER.start(lessons)
    if needed & {"site", "site_url"}:
        from _site import start_build

        start_build()
    if "runs" in needed:
        from _editions import start

        start()
    import _relay

    if _relay.wanted(session.config, session.items):
        session.config.stash[CHILD] = _relay.relay(session)


CHILD = pytest.StashKey()


def pytest_runtest_logreport(report):
    import _relay

    _relay.write_report(report)  # in the browser tests' own pytest only


def pytest_terminal_summary(terminalreporter, config):
    child = config.stash.get(CHILD, None)
    if child is not None and child.timings():
        terminalreporter.section("browser test timings (their own pytest)")
        for line in child.timings():
            terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def site():
    """The session's one site build (``_site``, started at collection); a failed build
    fails every test that reads it, with the command's output."""
    from _site import built_site

    build = built_site()
    if build.returncode != 0:
        pytest.fail(f"the README's site command `{build.command}` failed "
                    f"({build.returncode}):\n{build.output[-4000:]}", pytrace=False)
    return build


@pytest.fixture(scope="session")
def lesson_runs():
    """The lessons' one nbmake run each (``_executed``), started at collection."""
    from _executed import RUNNER

    return RUNNER


def pytest_sessionfinish(session):
    from _executed import RUNNER

    RUNNER.shutdown()
    child = session.config.stash.get(CHILD, None)
    if child is not None:
        child.stop()
