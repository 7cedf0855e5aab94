"""The update schedule of the navigation diagram: one home for every periodic event's offset.

Every navigation system is a periodic event at its real rate. The scan-rate systems run in
order within one instant, each a few milliseconds after the scan, so that one scan flows
through perception, planning, following and the GVO before the next plant step that matters,
without direct feedthrough evaluated at plant steps and without algebraic loops.
"""

from __future__ import annotations

__all__ = [
    "CLUSTERER",
    "CROWD",
    "DIFF_DRIVE",
    "DWA",
    "FOLLOWER",
    "GOAL_REFERENCE",
    "GVO",
    "LIDAR",
    "MONITOR",
    "ODOMETRY",
    "OFFSETS",
    "PLANNER",
    "TRACKER",
    "VISUALIZER_CLASSES",
    "VISUALIZER_TRUTH",
]

LIDAR = 0.0  # s: the scan (the instant every later offset refers to)
ODOMETRY = 0.0  # s: robot_pose and robot_velocity, sampled with the scan
CLUSTERER = 1e-3  # s after the scan
TRACKER = 2e-3  # s after the scan (after the clusterer)
PLANNER = 3e-3  # s after the scan (after clusterer and tracker)
FOLLOWER = 4e-3  # s after the scan (after the planner)
GOAL_REFERENCE = 4e-3  # s: the GVO-only method's reference, in the follower's place
GVO = 5e-3  # s after the scan (after the follower)
DWA = 5e-3  # s: the DWA baseline, in the GVO's place
DIFF_DRIVE = 0.0  # s: the command's rate limiter (50 Hz)
CROWD = 0.0  # s: reactive people (crowd_model.rate_hz)
MONITOR = 0.0  # s: the EpisodeMonitor (100 Hz, ground truth)
VISUALIZER_TRUTH = 1e-3  # s: Meshcat's scan points coloured by truth labels
VISUALIZER_CLASSES = 3e-3  # s: Meshcat's scan points coloured by the clusterer's classes

#: Every offset by the system it schedules, in the order they run within one scan instant.
OFFSETS: dict[str, float] = {
    "Lidar2D": LIDAR,
    "Odometry": ODOMETRY,
    "LidarClusterer": CLUSTERER,
    "KalmanTracker": TRACKER,
    "RRTStarPlanner": PLANNER,
    "KlancarFollower": FOLLOWER,
    "GoalReference": GOAL_REFERENCE,
    "GVOSelector": GVO,
    "DWAPlanner": DWA,
    "DiffDriveController": DIFF_DRIVE,
    "CrowdSimulator": CROWD,
    "EpisodeMonitor": MONITOR,
}
