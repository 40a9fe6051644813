"""Shared pytest fixtures: strict floating point and a seeded generator."""

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _strict_floating_point():
    """Every floating-point warning is an error inside tests."""
    old = np.seterr(all="raise")
    yield
    np.seterr(**old)


@pytest.fixture
def rng():
    """A seeded generator, so every random test is reproducible."""
    return np.random.default_rng(20140101)
