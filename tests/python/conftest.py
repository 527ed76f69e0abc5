"""Shared fixtures of the pytest suite of the Python module (tests/CMakeLists.txt runs each file
as a ctest of label `python` with PYTHONPATH on the build tree's module)."""

import os
import pathlib

import pytest

import keelson


@pytest.fixture(scope="session")
def remus():
    return keelson.Vehicle("remus100")


@pytest.fixture(scope="session")
def cli():
    """The keelson command of the same build (an independent path to the library's numbers)."""
    path = os.environ.get("KEELSON_CLI", "")
    if not path or not pathlib.Path(path).exists():
        pytest.skip("KEELSON_CLI does not name the built keelson command")
    return path


@pytest.fixture(scope="session")
def source_dir():
    return pathlib.Path(os.environ.get("KEELSON_SOURCE_DIR",
                                       pathlib.Path(__file__).resolve().parents[2]))
