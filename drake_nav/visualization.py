"""Meshcat views of the world (Drake's built-in Meshcat and MeshcatVisualizer).

- :func:`make_meshcat` starts a Meshcat server listening on localhost only.
- :func:`add_world_visualization` draws the plant's illustration geometry (robot, people,
  obstacles) and, given a lidar, the scan points coloured by their truth label.
- :func:`start_recording` / :func:`save_recording` write a self-contained HTML replay
  (``Meshcat.StaticHtml``) that opens in a browser without a server.

Meshcat recordings animate only transforms and properties, never new geometry, so the scan
overlay is pre-allocated: two small spheres per drawn beam (one per colour), moved to the beam's
hit point or parked out of sight below the floor at each scan. That way the replay shows the
scan moving, not only its last frame.
"""

import os
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Meshcat,
    MeshcatParams,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Rgba,
    Role,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context, DiagramBuilder, EventStatus, LeafSystem

from drake_nav import schedule
from drake_nav.messages import ScanTruth

__all__ = [
    "RECORDING_FPS",
    "NavigationOverlay",
    "ScanPointsVisualizer",
    "add_world_visualization",
    "look_at_room",
    "make_meshcat",
    "save_recording",
    "start_recording",
]

#: Frames per second of recorded replays.
RECORDING_FPS = 30.0
#: Where unused overlay objects are parked (m below the floor).
_PARKED = RigidTransform([0.0, 0.0, -50.0])
STATIC_RGBA = Rgba(0.15, 0.45, 0.95, 1.0)
PEDESTRIAN_RGBA = Rgba(0.95, 0.15, 0.2, 1.0)


def make_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on localhost only (port: None picks the first free from 7000)."""
    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    return Meshcat(params)


class ScanPointsVisualizer(LeafSystem):
    """Draws the lidar's hit points in Meshcat, coloured static / pedestrian by truth label.

    Publishes periodically (the lidar's period, offset by ``offset`` s so it draws the scan of
    the same instant). Every ``stride``-th beam is drawn, as pre-allocated spheres whose
    transforms are set at each publish (and recorded when the Meshcat is recording).

    .. pydrake_system::

        name: ScanPointsVisualizer
        input_ports:
        - scan_truth

    Args:
        meshcat: where to draw.
        num_beams: beams per scan.
        period: s, publish period (the lidar's).
        stride: draw every stride-th beam (>= 1).
        height: m, z at which points are drawn (the scan plane's).
        offset: s, publish offset after the lidar's update.
        path: Meshcat path of the overlay.
    """

    def __init__(
        self,
        meshcat: Meshcat,
        num_beams: int,
        period: float,
        *,
        stride: int = 5,
        height: float = 0.30,
        offset: float = schedule.VISUALIZER_TRUTH,
        path: str = "/drake_nav/scan",
        by_classes: bool = False,
    ):
        super().__init__()
        self._by_classes = by_classes
        if stride < 1:
            raise ValueError(f"stride = {stride!r}: must be >= 1")
        self._meshcat = meshcat
        self._beams = np.arange(0, num_beams, stride)
        self._height = height
        self._period = period
        self._path = path
        empty = ScanTruth(np.full((num_beams, 2), np.nan), np.full(num_beams, -1))
        self.DeclareAbstractInputPort("scan_truth", AbstractValue.Make(empty))
        # With by_classes, colours come from the clusterer's beam classes (0 static,
        # 1 dynamic) instead of the truth labels; positions are the truth hit points.
        self.DeclareAbstractInputPort(
            "beam_classes", AbstractValue.Make(np.full(num_beams, -1, np.int64))
        )
        # Which colour each drawn beam showed at the last publish (-1: none), so a publish
        # only moves the spheres that show something or must be parked.
        self._drawn = self.DeclareAbstractState(
            AbstractValue.Make(np.full(len(self._beams), -1, np.int64))
        )
        # At one instant publishes run before updates: publish, then remember what was drawn.
        self.DeclarePeriodicPublishEvent(period, offset, self._publish)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, offset, self._remember)
        for kind, rgba in self._KINDS:
            for i in self._beams:
                meshcat.SetObject(f"{path}/{kind}/{i}", Sphere(0.03), rgba)
                meshcat.SetTransform(f"{path}/{kind}/{i}", _PARKED)

    _KINDS = (("static", STATIC_RGBA), ("pedestrian", PEDESTRIAN_RGBA))

    def _classes(self, context: Context, truth: ScanTruth) -> np.ndarray:
        labels = truth.labels[self._beams]
        if self._by_classes:
            classes = np.asarray(self.GetInputPort("beam_classes").Eval(context))
            if len(classes) == len(truth.labels):
                return np.where(labels < 0, -1, classes[self._beams])
        return np.where(labels < 0, -1, np.where(labels == ScanTruth.STATIC, 0, 1))

    def _publish(self, context: Context) -> EventStatus:
        truth: ScanTruth = self.GetInputPort("scan_truth").Eval(context)
        before = context.get_abstract_state(int(self._drawn)).get_value()
        now = self._classes(context, truth)
        t = context.get_time()
        for k, i in enumerate(self._beams):
            for c, (kind, _) in enumerate(self._KINDS):
                obj = f"{self._path}/{kind}/{i}"
                if now[k] == c:
                    X = RigidTransform([truth.p_W[i, 0], truth.p_W[i, 1], self._height])
                    if before[k] != c:
                        # Appearing: hold it parked until the previous frame, so a replay
                        # does not interpolate it up from below the floor.
                        self._meshcat.SetTransform(obj, _PARKED, max(t - self._period, 0.0))
                    self._meshcat.SetTransform(obj, X, t)
                elif before[k] == c:
                    self._meshcat.SetTransform(obj, _PARKED, t)
        return EventStatus.Succeeded()

    def _remember(self, context: Context, state) -> None:
        truth: ScanTruth = self.GetInputPort("scan_truth").Eval(context)
        state.get_mutable_abstract_state(int(self._drawn)).set_value(self._classes(context, truth))


class NavigationOverlay(LeafSystem):
    """Draws the planner's spline, the tracks' 68% ellipses and the GVO's chosen arc.

    Publishes at the control rate after the GVO (offset ``offset``). Every layer is a pool of
    pre-allocated small spheres moved (or parked below the floor) at each publish, so recorded
    replays animate them: ``path_points`` along the spline, ``ellipse_points`` on each of up to
    ``max_tracks`` confirmed tracks' 68% ellipse (Mahalanobis d^2 = 2.30), ``arc_points`` along
    the commanded arc over ``arc_time`` seconds (paper eq. 7-8).

    .. pydrake_system::

        name: NavigationOverlay
        input_ports:
        - path
        - tracks
        - robot_pose
        - command
    """

    def __init__(
        self,
        meshcat: Meshcat,
        period: float,
        *,
        offset: float = 6e-3,
        height: float = 0.05,
        path_points: int = 120,
        max_tracks: int = 8,
        ellipse_points: int = 24,
        arc_points: int = 16,
        arc_time: float = 2.0,
        root: str = "/drake_nav/overlay",
    ):
        super().__init__()
        from drake_nav.messages import Path as PathMsg
        from drake_nav.messages import Tracks

        self._meshcat, self._z, self._root = meshcat, height, root
        self._n_path, self._n_tracks, self._n_ell = path_points, max_tracks, ellipse_points
        self._n_arc, self._arc_time = arc_points, arc_time
        self.DeclareAbstractInputPort("path", AbstractValue.Make(PathMsg.failed("none")))
        self.DeclareAbstractInputPort("tracks", AbstractValue.Make(Tracks.empty()))
        self.DeclareVectorInputPort("robot_pose", 3)
        self.DeclareVectorInputPort("command", 2)
        self.DeclarePeriodicPublishEvent(period, offset, self._publish)
        for name, n, radius, rgba in (
            ("path", path_points, 0.025, Rgba(0.9, 0.1, 0.1, 1.0)),
            ("ellipse", max_tracks * ellipse_points, 0.02, Rgba(0.95, 0.8, 0.1, 1.0)),
            ("arc", arc_points, 0.03, Rgba(0.1, 0.8, 0.2, 1.0)),
        ):
            for i in range(n):
                meshcat.SetObject(f"{root}/{name}/{i}", Sphere(radius), rgba)
                meshcat.SetTransform(f"{root}/{name}/{i}", _PARKED)

    def _place(self, layer: str, xy: np.ndarray, capacity: int, t: float) -> None:
        for i in range(capacity):
            X = RigidTransform([xy[i, 0], xy[i, 1], self._z]) if i < len(xy) else _PARKED
            self._meshcat.SetTransform(f"{self._root}/{layer}/{i}", X, t)

    def _publish(self, context: Context) -> EventStatus:
        from drake_nav.algorithms.kinematics import arc_poses

        t = context.get_time()
        path = self.GetInputPort("path").Eval(context)
        xy = np.zeros((0, 2))
        if path.status == "ok" and len(path.x) >= 2:
            s = np.linspace(0.0, path.s[-1], self._n_path)
            xy = np.column_stack([np.interp(s, path.s, path.x), np.interp(s, path.s, path.y)])
        self._place("path", xy, self._n_path, t)
        tracks = self.GetInputPort("tracks").Eval(context)
        ring = np.sqrt(2.30) * np.column_stack(
            [
                np.cos(np.linspace(0, 2 * np.pi, self._n_ell, endpoint=False)),
                np.sin(np.linspace(0, 2 * np.pi, self._n_ell, endpoint=False)),
            ]
        )
        points = []
        for i in np.flatnonzero(tracks.confirmed)[: self._n_tracks]:
            cov = tracks.covs[i][:2, :2]
            L = np.linalg.cholesky(cov + 1e-12 * np.eye(2))
            points.append(tracks.means[i, :2] + ring @ L.T)
        ell = np.vstack(points) if points else np.zeros((0, 2))
        self._place("ellipse", ell, self._n_tracks * self._n_ell, t)
        pose = self.GetInputPort("robot_pose").Eval(context)
        v, w = self.GetInputPort("command").Eval(context)
        arc = np.zeros((0, 2))
        if np.all(np.isfinite(pose)) and np.isfinite(v) and np.isfinite(w):
            times = np.linspace(0.0, self._arc_time, self._n_arc)
            arc = arc_poses(np.asarray(pose, float), v, w, times)[:, :2]
        self._place("arc", arc, self._n_arc, t)
        return EventStatus.Succeeded()


def look_at_room(meshcat: Meshcat, bounds: list[float]) -> None:
    """Point the camera at the room's centre from above its south side, the whole room in view."""
    x0, y0, x1, y1 = bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    size = max(x1 - x0, y1 - y0)
    meshcat.SetCameraPose(
        camera_in_world=np.array([cx, y0 - 0.55 * size, 0.85 * size]),
        target_in_world=np.array([cx, cy, 0.0]),
    )


def add_world_visualization(
    builder: DiagramBuilder,
    world,
    meshcat: Meshcat,
    *,
    lidar=None,
    scan_stride: int = 5,
    publish_period: float = 1.0 / RECORDING_FPS,
    beam_classes=None,
) -> MeshcatVisualizer:
    """Draw the world's illustration geometry, and the lidar's scan points if given.

    Args:
        builder: the diagram builder.
        world: a :class:`drake_nav.world.World`.
        meshcat: where to draw.
        lidar: a :class:`drake_nav.systems.lidar.Lidar2D` whose ``scan_truth`` to draw.
        scan_stride: draw every scan_stride-th beam.
        publish_period: s, the geometry's publish period.
        beam_classes: an output port of per-beam classes (the clusterer's): the points are
            then coloured static / dynamic as perception sees them, not by truth label.
    """
    params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=publish_period)
    visualizer = MeshcatVisualizer.AddToBuilder(builder, world.scene_graph, meshcat, params)
    look_at_room(meshcat, world.scenario.world.bounds)
    if lidar is not None:
        lidar_params = world.scenario.params.lidar
        points = builder.AddNamedSystem(
            "scan_points_visualizer",
            ScanPointsVisualizer(
                meshcat,
                lidar_params.num_beams,
                lidar_params.period,
                stride=scan_stride,
                height=lidar_params.mount_height,
                offset=(
                    schedule.VISUALIZER_CLASSES
                    if beam_classes is not None
                    else schedule.VISUALIZER_TRUTH
                ),
                by_classes=beam_classes is not None,
            ),
        )
        builder.Connect(lidar.GetOutputPort("scan_truth"), points.GetInputPort("scan_truth"))
        if beam_classes is not None:
            builder.Connect(beam_classes, points.GetInputPort("beam_classes"))
    return visualizer


def start_recording(meshcat: Meshcat, fps: float = RECORDING_FPS) -> None:
    """Start recording every transform and property set with a time into an animation."""
    meshcat.StartRecording(frames_per_second=fps, set_visualizations_while_recording=True)


def save_recording(meshcat: Meshcat, path: "str | Path") -> Path:
    """Stop recording, publish the animation and write a self-contained HTML replay.

    The file is written atomically (to a temporary name, then renamed).
    """
    path = Path(path)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    html = meshcat.StaticHtml()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(html, encoding="utf-8")
    os.replace(tmp, path)
    return path
