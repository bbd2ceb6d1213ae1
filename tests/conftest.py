"""Setup of the whole test suite."""

import suspension


def pytest_configure(config):
    # One BLAS thread, as every lesson asks in its first cell: importing the
    # library leaves the thread count alone (tests/test_package.py checks that).
    suspension.limit_blas_threads()
