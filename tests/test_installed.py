"""The tests exercise the installed package (with its package data), not the checkout."""

import os
from importlib.resources import files
from pathlib import Path

import pytest

import multiscale

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(bool(os.environ.get("MULTISCALE_TEST_CHECKOUT")),
                    reason="MULTISCALE_TEST_CHECKOUT=1 tests the working tree")
def test_the_package_under_test_is_the_installed_one():
    package_dir = Path(multiscale.__file__).resolve().parent
    assert package_dir != ROOT / "multiscale", package_dir
    assert "site-packages" in package_dir.parts, package_dir


def test_the_packaged_packings_are_installed():
    for n in ("N6", "N7"):
        assert (files("multiscale") / "data" / "packings" / n / "packings.json").is_file()
