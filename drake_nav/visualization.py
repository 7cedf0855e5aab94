"""Meshcat views of the world (Drake's built-in Meshcat and MeshcatVisualizer)."""

from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import DiagramBuilder

from drake_nav.world import World

__all__ = ["add_world_visualization"]


def add_world_visualization(
    builder: DiagramBuilder, world: World, meshcat: Meshcat, *, publish_period: float = 1 / 30
) -> MeshcatVisualizer:
    """Draw the plant's illustration geometry (robot, people, obstacles) in ``meshcat``."""
    params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=publish_period)
    return MeshcatVisualizer.AddToBuilder(builder, world.scene_graph, meshcat, params)
