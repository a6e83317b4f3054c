"""Test-wide settings, and the package under test: the installed one.

pytest puts the repository's root on ``sys.path`` (``tests`` is a package), where the
checkout's ``multiscale/`` would shadow the installed package, and its package data
would never be tested as installed. So the installed ``multiscale`` is imported here,
before any test module, with the checkout taken off the path; every later
``import multiscale...`` resolves through that package. A developer who wants to test
the working tree without reinstalling sets ``MULTISCALE_TEST_CHECKOUT=1``.
"""

import importlib
import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]


def _import_installed():
    def is_checkout(entry):
        try:
            return Path(entry or ".").resolve() == ROOT
        except OSError:
            return False

    saved = list(sys.path)
    sys.path[:] = [p for p in sys.path if not is_checkout(p)]
    try:
        module = importlib.import_module("multiscale")
    except ImportError as exc:
        raise ImportError(
            "the tests run against the installed package; install it first with "
            "'pip install \".[test]\"' (or set MULTISCALE_TEST_CHECKOUT=1 to test the "
            "working tree)"
        ) from exc
    finally:
        sys.path[:] = saved
    return module


if not os.environ.get("MULTISCALE_TEST_CHECKOUT"):
    _import_installed()

# CI runs the property tests with a fixed seed so that a run is reproducible;
# locally they explore new examples each time.
settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture(scope="session", autouse=True)
def session_cache_dir(tmp_path_factory):
    """One cache (FEM calibrations, meshes) per test session, never the user's: every
    calibration is computed once per session, and CI writes nothing into ``~/.cache``."""
    path = tmp_path_factory.mktemp("cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MULTISCALE_CACHE_DIR", str(path))
        yield path
