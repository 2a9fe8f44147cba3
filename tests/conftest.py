"""pytest fixtures of tests/ (fixtures only: shared scenes are in scenes.py, comparisons in compare.py)."""

import pytest

from compare import compare_to_reference


@pytest.fixture
def assert_matches_reference():
    """compare_to_reference(frame, ref): the engine's Frame against reference.render's, pixel for pixel."""
    return compare_to_reference
