"""The viewer layout a recording opens with: a fitted top-down map beside named tabs of plots.

``trial_blueprint`` is built when the trial ends, so the plots get explicit axes: x over the
trial's own time span, y over a range set by the metric's physical scale (a speed near
1 m/s shows 0..1.25 m/s, not 0.997..0.998). ``plan_blueprint`` is the layout of a plan-only
recording. Convergence is a static line chart per robot, visible on any timeline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import rerun.blueprint as rrb
import rerun.blueprint.components as rrbc
import rerun.blueprint.encodings as rrbe

from epso.scenario.model import RobotConfig, Scenario
from sim.recording.names import entity_name
from sim.recording.style import CHART_H, chart_width

FOV_Y_DEG = 55.0
"""Vertical field of view of rerun's 3D view camera (measured in the browser test)."""
MIN_VIEW_ASPECT = 0.7
"""The map stays whole in a 3D panel down to this width/height (a 4:3 window with this layout)."""
VIEW_MARGIN = 1.06
"""Room around the walls, as a factor on the fitted camera distance."""
RAY_WINDOW_S = 0.1
"""The 3D view shows rays of the last RAY_WINDOW_S only (one or two control ticks)."""
DEFAULT_TRAIL_SECONDS = 10.0


def metric_scale(metric: str, robot: RobotConfig) -> float:
    """The smallest y span a metric's plot shows: its physical scale, so noise looks small."""
    wheel = robot.max_speed / robot.wheel_radius
    scales = {"speed": robot.max_speed, "wheel_speed_left": wheel, "wheel_speed_right": wheel,
              "clearance": robot.ray_range, "tracking_error": 1.0}  # fmt: skip
    return scales.get(metric, 1.0)


def metric_range(metric: str, low: float, high: float, robot: RobotConfig) -> tuple[float, float]:
    """The y range of a metric's plot: from min(0, low) to at least its physical scale, 5% padded."""
    if not (math.isfinite(low) and math.isfinite(high)):
        low, high = 0.0, 0.0
    lo = min(0.0, low)
    hi = max(high, lo + metric_scale(metric, robot))
    pad = 0.05 * (hi - lo)
    return (lo - pad if lo < 0 else lo, hi + pad)


def camera_height(width: float, height: float, min_aspect: float = MIN_VIEW_ASPECT) -> float:
    """Height above the floor at which a camera looking straight down sees the whole
    ``width`` x ``height`` map in any panel at least ``min_aspect`` as wide as it is tall."""
    t = math.tan(math.radians(FOV_Y_DEG) / 2)
    return VIEW_MARGIN * max(0.5 * height / t, 0.5 * width / (min_aspect * t))


def world_view(scenario: Scenario, trail_seconds: float = DEFAULT_TRAIL_SECONDS) -> rrb.Spatial3DView:
    """Top-down 3D view of /world: the last ``trail_seconds`` of trail, the last rays."""
    w, h = scenario.world.width, scenario.world.height
    eye = rrb.EyeControls3D(
        position=[w / 2, h / 2, camera_height(w, h)], look_target=[w / 2, h / 2, 0.0], eye_up=[0.0, 1.0, 0.0]
    )
    ray_window = rrb.VisibleTimeRanges(
        [rrb.VisibleTimeRange("sim_time", start=rrb.TimeRangeBoundary.cursor_relative(seconds=-RAY_WINDOW_S),
                              end=rrb.TimeRangeBoundary.cursor_relative())]
    )  # fmt: skip
    return rrb.Spatial3DView(
        origin="/world",
        name="map (top-down)",
        eye_controls=eye,
        line_grid=rrb.LineGrid3D(visible=False),
        time_ranges=rrb.VisibleTimeRange(
            "sim_time",
            start=rrb.TimeRangeBoundary.cursor_relative(seconds=-float(trail_seconds)),
            end=rrb.TimeRangeBoundary.cursor_relative(),
        ),
        overrides={f"/world/{entity_name(r.name)}/rays": ray_window for r in scenario.robots},
    )


def convergence_views(robots: Sequence[str]) -> list[rrb.Spatial2DView]:
    """One line chart per robot: the best fitness at each waypoint step of the swarm, first and
    last values labelled (``sim.recording.plan.log_convergence``)."""
    width, h = chart_width(len(robots)), CHART_H
    # y below 0 is room for the end labels, which the viewer draws under their points
    bounds = rrb.VisualBounds2D(x_range=[-0.04 * width, 1.04 * width], y_range=[-1.15 * h, 1.0 * h])
    return [rrb.Spatial2DView(origin=f"/plan/{entity_name(r)}", name=f"{r}: gbest fitness per waypoint step",
                              visual_bounds=bounds) for r in robots]  # fmt: skip


def metric_view(metric: str, time_span: tuple[float, float], y_range: tuple[float, float]) -> rrb.TimeSeriesView:
    """One metric's series for every robot, x over the trial's time span, y over ``y_range``."""
    t0, t1 = time_span
    return rrb.TimeSeriesView(
        origin=f"/metrics/{entity_name(metric)}",
        name=metric,
        axis_x=rrb.TimeAxis(
            link=rrbc.LinkAxis.Independent,
            view_range=rrb.TimeRange(
                start=rrb.TimeRangeBoundary.absolute(seconds=t0), end=rrb.TimeRangeBoundary.absolute(seconds=t1)
            ),
        ),  # fmt: skip
        axis_y=rrb.ScalarAxis(range=y_range),
        plot_legend=rrb.PlotLegend(visible=False),  # it covered the last ~10 % (arrivals); the robots view is the key
    )


def legend_view() -> rrb.Spatial2DView:
    """The colour key of every robot (``/legend``, see ``sim.recording.scene.log_legend``): a
    plot's own legend lists only the robots that fit its height (3 of 16)."""
    return rrb.Spatial2DView(origin="/legend", name="robots")


def events_view() -> rrb.TextLogView:
    """The event log: sim time, level and text (the entity path is always /events, so its
    column only took room from the text)."""
    columns = rrb.TextLogColumns(
        timeline_columns=[rrbe.TimelineColumn("sim_time"), rrbe.TimelineColumn("step", visible=False)],
        text_log_columns=[rrbe.TextLogColumn("LogLevel"), rrbe.TextLogColumn("Body"),
                          rrbe.TextLogColumn("EntityPath", visible=False)],
    )  # fmt: skip
    return rrb.TextLogView(origin="/events", name="events", columns=columns)


def trial_blueprint(
    scenario: Scenario,
    metric_ranges: Mapping[str, tuple[float, float]],
    time_span: tuple[float, float],
    convergence_robots: Sequence[str] = (),
    trail_seconds: float = DEFAULT_TRAIL_SECONDS,
) -> rrb.Blueprint:
    """The map beside two named tabs (trial metrics, planner convergence) over the robots' key;
    under them the event log across the whole width, so an event row is not cut."""
    metrics = rrb.Vertical(*[metric_view(m, time_span, r) for m, r in metric_ranges.items()], name="trial metrics")
    tabs = [metrics]
    if convergence_robots:
        tabs.append(rrb.Vertical(*convergence_views(convergence_robots), name="planner convergence"))
    side = rrb.Vertical(rrb.Tabs(*tabs, active_tab=0, name="plots"), legend_view(), row_shares=[5, 1],
                        name="plots and robots")  # fmt: skip
    top = rrb.Horizontal(world_view(scenario, trail_seconds), side, column_shares=[3, 2], name="map and plots")
    return rrb.Blueprint(rrb.Vertical(top, events_view(), row_shares=[4, 1], name="trial"), *_panels())


def plan_blueprint(scenario: Scenario, convergence_robots: Sequence[str] = ()) -> rrb.Blueprint:
    """A plan-only recording: the map beside the convergence charts."""
    charts = rrb.Vertical(*convergence_views(convergence_robots), name="planner convergence")
    return rrb.Blueprint(rrb.Horizontal(world_view(scenario), charts, column_shares=[3, 2], name="plan"), *_panels())


def _panels() -> list:
    """Side panels folded away so the map and plots get the window; the time panel stays
    (collapsed to its play/time row) on ``sim_time``."""
    return [
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline="sim_time", state="collapsed"),
    ]
