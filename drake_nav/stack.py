"""Wiring of the navigation stack's systems into a diagram (one function per layer)."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from drake_nav.systems.lidar import Lidar2D
from drake_nav.systems.odometry import Odometry
from drake_nav.systems.perception import KalmanTracker, LidarClusterer
from drake_nav.world import World

__all__ = ["add_perception"]


def add_perception(
    builder: DiagramBuilder, world: World, lidar: Lidar2D, odometry: Odometry
) -> tuple[LidarClusterer, KalmanTracker]:
    """Add the LidarClusterer and KalmanTracker, fed by the lidar's ``scan`` and odometry.

    Perception reads only ``scan`` and ``robot_pose``; the map covers the scenario's bounds.
    """
    params = world.scenario.params
    clusterer = builder.AddNamedSystem(
        "lidar_clusterer",
        LidarClusterer(
            params.clusterer,
            bounds=world.scenario.world.bounds,
            num_beams=params.lidar.num_beams,
            period=params.lidar.period,
            noise_std=params.lidar.noise_std,
            tracker_params=params.tracker,
            pose_std=(params.odometry.position_noise_std, params.odometry.yaw_noise_std),
        ),
    )
    tracker = builder.AddNamedSystem(
        "kalman_tracker",
        KalmanTracker(
            params.tracker,
            period=params.lidar.period,
            radius_prior=(params.clusterer.person_radius, params.clusterer.person_radius_std),
            fov=np.deg2rad(params.lidar.fov_deg),
            range_max=params.lidar.range_max,
        ),
    )
    builder.Connect(lidar.GetOutputPort("scan"), clusterer.GetInputPort("scan"))
    builder.Connect(odometry.GetOutputPort("robot_pose"), clusterer.GetInputPort("robot_pose"))
    builder.Connect(tracker.GetOutputPort("tracks"), clusterer.GetInputPort("tracks"))
    builder.Connect(clusterer.GetOutputPort("clusters"), tracker.GetInputPort("clusters"))
    builder.Connect(odometry.GetOutputPort("robot_pose"), tracker.GetInputPort("robot_pose"))
    builder.Connect(lidar.GetOutputPort("scan"), tracker.GetInputPort("scan"))
    return clusterer, tracker
