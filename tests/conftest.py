"""Fixtures shared by the bench, backend and render tests."""

import pytest

# A small room: the robot crosses 2.7 m while a person walks alongside (3-6 s episodes).
SMALL = """\
time_limit: {limit}
world:
  bounds: [0.0, 0.0, 4.0, 3.0]
  boxes:
    - {{center: [2.0, 0.4], size: [0.4, 0.4]}}
robot:
  start: [0.6, 1.5, 0.0]
  goal: [3.3, 1.5]
pedestrians:
  - waypoints: [[1.2, 2.5], [3.6, 2.5]]
    speed: 0.6
    start_time_jitter: 1.0
"""


@pytest.fixture
def small(tmp_path):
    """The small room's scenario file (10 s limit) in the test's directory."""
    path = tmp_path / "small.yaml"
    path.write_text(SMALL.format(limit=10.0))
    return path
