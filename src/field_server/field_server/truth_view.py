"""What the simulator shows a viewer of the truth: markers and the field as a grid, at modest rates.

Per simulated step the simulator also publishes /tf and the swarm's
PoseArray (swarm_agent.viz_messages, from the truth odometry). Every
MARKER_PERIOD_S of simulated time it publishes a MarkerArray: the source
(where the field is largest, moving with it), the psi_ref level curve of the
true field while a level-curve phase is active, the obstacles with their
radii and each agent's trail; every METRICS_PERIOD_S the swarm's distance
to the source, formation error and level error (swarm_msgs/SwarmMetrics, for
plots); every FIELD_PERIOD_S the field itself as an OccupancyGrid (latched). The rates are per simulated time, so a lockstep run
publishes the same messages at the same steps every time. A filament plume
(field_server.filament_plume) adds its filaments (namespace ``filaments``,
at most MAX_DRAWN_FILAMENTS, the youngest) and the wind at its sources (``wind``)
to the markers, and its concentration to the grid.
"""

from __future__ import annotations

import contourpy
import numpy as np
from nav_msgs.msg import OccupancyGrid
from visualization_msgs.msg import MarkerArray

from field_server.fields import ScalarField
from field_server.filament_plume import FilamentPlume
from field_server.metrics import swarm_metrics
from swarm_agent import conversions
from swarm_agent import viz_messages as viz
from swarm_agent.core.scenario import Scenario
from swarm_agent.topics import WORLD_FRAME
from swarm_msgs.msg import SwarmMetrics

MARKER_PERIOD_S = 0.5
METRICS_PERIOD_S = 0.1
FIELD_PERIOD_S = 1.0
TRAIL_SAMPLES = 120  # a minute of trail at MARKER_PERIOD_S
GRID_CELLS = 150  # along the longer side of the field's extent
MARGIN_M = 15.0  # around the agents' start, the source's track and the obstacles
SOURCE_DIAMETER_M = 2.0
OBSTACLE_HEIGHT_M = 1.0
TRAIL_WIDTH_M = 0.15
LEVEL_WIDTH_M = 0.3
SOURCE_RGBA = (0.9, 0.1, 0.1, 1.0)
LEVEL_RGBA = (0.1, 0.7, 0.2, 1.0)
OBSTACLE_RGBA = (0.5, 0.5, 0.5, 0.6)
FILAMENT_RGBA = (0.55, 0.2, 0.75, 0.35)
WIND_RGBA = (0.1, 0.4, 0.9, 1.0)
MAX_DRAWN_FILAMENTS = 2000
FILAMENT_DIAMETER_M = 0.5
WIND_ARROW_S = 3.0  # the wind arrow is the distance the wind carries a filament in this time
# Agent i's trail takes colour (i - 1) mod 10 (matplotlib's tab10, as the PNG figures).
TAB10 = (
    (0.12, 0.47, 0.71), (1.0, 0.5, 0.05), (0.17, 0.63, 0.17), (0.84, 0.15, 0.16), (0.58, 0.4, 0.74),
    (0.55, 0.34, 0.29), (0.89, 0.47, 0.76), (0.5, 0.5, 0.5), (0.74, 0.74, 0.13), (0.09, 0.75, 0.81),
)  # fmt: skip


def every(period_s: float, control_period_s: float) -> int:
    """The number of control steps between two publications of a view published every ``period_s``."""
    return max(1, round(period_s / control_period_s))


def publications(period_s: float, control_period_s: float, steps: int) -> int:
    """How many of steps 0..steps publish a view published every ``period_s``."""
    return steps // every(period_s, control_period_s) + 1


class TruthView:
    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.field = ScalarField(scenario.world.field)
        period = scenario.mission.control_period_s
        self.marker_every = every(MARKER_PERIOD_S, period)
        self.field_every = every(FIELD_PERIOD_S, period)
        self.metrics_every = every(METRICS_PERIOD_S, period)
        self._trails: list[np.ndarray] = []  # per marker publication, the positions (N, p)
        times = np.linspace(0.0, scenario.world.duration_s, 21)
        points = [np.asarray(scenario.world.initial_positions, dtype=float)[:, :2]]
        if self.field.has_source:
            points.append(np.array([self.field.source_position(t) for t in times]))
        points += [np.array([o.center]) for o in scenario.mission.obstacles]
        everything = np.vstack(points)
        self.origin = everything.min(axis=0) - MARGIN_M
        extent = everything.max(axis=0) + MARGIN_M - self.origin
        self.resolution = float(extent.max() / GRID_CELLS)
        cols, rows = np.maximum(1, np.ceil(extent / self.resolution).astype(int))
        # Cell centres.
        self._x = self.origin[0] + (np.arange(cols) + 0.5) * self.resolution
        self._y = self.origin[1] + (np.arange(rows) + 0.5) * self.resolution
        self._grid: tuple[float, np.ndarray] | None = None  # (time, values) of the last grid computed

    def _grid_values(self, t: float, plume: FilamentPlume | None = None) -> np.ndarray:
        """The field (with ``plume``'s filaments now) on the grid's cell centres at time t: computed once per
        time, once at all for a static field (a noisy field has thousands of terms)."""
        key = 0.0 if self.field.is_static else t
        if self._grid is None or self._grid[0] != key:
            gx, gy = np.meshgrid(self._x, self._y)
            cells = np.stack([gx, gy], axis=-1)
            values = self.field.value(cells, t)
            self._grid = (key, values if plume is None else values + plume.value(cells))
        return self._grid[1]

    def field_grid(self, step: int, stamp_ns: int, t: float, plume: FilamentPlume | None = None) -> OccupancyGrid | None:
        """The field as a grid at this step, if it is one that publishes it (and the field has a source)."""
        if step % self.field_every or not self.field.has_source:
            return None
        return viz.occupancy_grid(stamp_ns, self.origin, self.resolution, self._grid_values(t, plume))

    def metrics(self, step: int, stamp_ns: int, t: float, positions: np.ndarray) -> SwarmMetrics | None:
        """The swarm's metrics at this step (field_server.metrics.swarm_metrics), if it is one that publishes them."""
        if step % self.metrics_every:
            return None
        m = SwarmMetrics()
        m.header.stamp, m.header.frame_id = conversions.stamp_from_ns(stamp_ns), WORLD_FRAME
        m.distance_to_source, m.formation_error, m.level_error = swarm_metrics(self.scenario, self.field, t, positions)
        return m

    def markers(
        self, step: int, stamp_ns: int, t: float, positions: np.ndarray, plume: FilamentPlume | None = None
    ) -> MarkerArray | None:
        """The markers at this step (true ``positions`` (N, p); ``plume``'s filaments and wind), if it is one that
        publishes them."""
        if step % self.marker_every:
            return None
        self._trails = [*self._trails[-(TRAIL_SAMPLES - 1) :], np.array(positions, dtype=float)]
        out = []
        if self.field.has_source:
            source = self.field.source_position(t)
            out.append(viz.sphere(stamp_ns, "source", 0, source, SOURCE_DIAMETER_M, viz.colour(*SOURCE_RGBA)))
        if plume is not None:
            youngest = plume.positions[np.argsort(plume.ages)[:MAX_DRAWN_FILAMENTS]]
            out.append(viz.spheres(stamp_ns, "filaments", 0, youngest, FILAMENT_DIAMETER_M, viz.colour(*FILAMENT_RGBA)))
            gust = WIND_ARROW_S * plume.wind.velocity(t)
            blue = viz.colour(*WIND_RGBA)
            out += [viz.arrow(stamp_ns, "wind", k, p, p + gust, TRAIL_WIDTH_M, blue) for k, p in enumerate(plume.sources)]
        psi_ref = self.scenario.mission.mode.phase_at(t).psi_ref
        if psi_ref is not None and self.field.has_source:
            lines = contourpy.contour_generator(self._x, self._y, self._grid_values(t, plume)).lines(psi_ref)
            level = viz.colour(*LEVEL_RGBA)
            out += [viz.line_strip(stamp_ns, "level_curve", k, line, LEVEL_WIDTH_M, level) for k, line in enumerate(lines)]  # type: ignore[arg-type]
        grey = viz.colour(*OBSTACLE_RGBA)
        for k, o in enumerate(self.scenario.mission.obstacles):
            out.append(viz.cylinder(stamp_ns, "obstacles", k, o.center, o.radius, OBSTACLE_HEIGHT_M, grey))
        trail = np.array(self._trails)  # (K, N, p)
        for i in range(trail.shape[1] if len(trail) > 1 else 0):  # a line needs two points
            out.append(viz.line_strip(stamp_ns, "trails", i + 1, trail[:, i], TRAIL_WIDTH_M, viz.colour(*TAB10[i % 10], 0.8)))
        return viz.marker_array(stamp_ns, out)
