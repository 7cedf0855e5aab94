"""drake_nav's Drake systems: thin ``LeafSystem`` wrappers of ``drake_nav.algorithms``.

Each system's docstring lists its ports (a ``.. pydrake_system::`` block) and its arguments with
units; every periodic event's offset comes from :mod:`drake_nav.schedule`.
"""

from drake_nav.systems.crowd import CrowdSimulator
from drake_nav.systems.diff_drive import AccelerationLimiter, DiffDriveController
from drake_nav.systems.dwa import DWAPlanner
from drake_nav.systems.follower import KlancarFollower
from drake_nav.systems.goal_reference import GoalReference
from drake_nav.systems.gvo import GVODiagnostics, GVOSelector
from drake_nav.systems.lidar import Lidar2D
from drake_nav.systems.monitor import EpisodeMonitor
from drake_nav.systems.odometry import Odometry
from drake_nav.systems.perception import KalmanTracker, LidarClusterer
from drake_nav.systems.planner import PlannerStats, RRTStarPlanner
from drake_nav.systems.truth import RobotTruth

__all__ = [
    "AccelerationLimiter",
    "CrowdSimulator",
    "DWAPlanner",
    "DiffDriveController",
    "EpisodeMonitor",
    "GVODiagnostics",
    "GVOSelector",
    "GoalReference",
    "KalmanTracker",
    "KlancarFollower",
    "Lidar2D",
    "LidarClusterer",
    "Odometry",
    "PlannerStats",
    "RRTStarPlanner",
    "RobotTruth",
]
