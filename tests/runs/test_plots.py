"""Plots: files are written, are PNG/GIF, what each figure draws is read back from its
artists (the path, the speed and error series, the mean line, the labels), and the
virtual wall lands where it should."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from wallfollow.runs import plots
from wallfollow.runs.episode import run
from wallfollow.runs.spec import resolve_episode


@pytest.fixture(scope="module")
def episode():
    return run(resolve_episode("scene2", "dvw", "paper-sim", seed=0, duration_s=4.0))


def test_write_plots(episode, tmp_path, saved_figures):
    paths = plots.write_plots(episode.world, episode.trace, tmp_path, title="scene2")
    assert set(paths) == {"trajectory.png", "speed.png", "distance_error.png"}
    for path in paths.values():
        with Image.open(path) as im:
            assert im.format == "PNG" and im.size[0] > 300
    assert set(saved_figures) == set(paths)
    assert saved_figures["trajectory.png"].axes[0].get_title() == "scene2: trajectory"
    speed = _line(saved_figures["speed.png"].axes[0], "driven")
    np.testing.assert_array_equal(speed.get_ydata(), np.abs(episode.trace.v_mps))
    err = _line(saved_figures["distance_error.png"].axes[0], "virtual wall")
    np.testing.assert_array_equal(err.get_ydata(), episode.trace.virtual_error_m)


def _line(ax, label_start):
    [line] = [ln for ln in ax.get_lines() if str(ln.get_label()).startswith(label_start)]
    return line


def _path_and_walls(ax):
    from matplotlib.collections import LineCollection

    collections = [c for c in ax.collections if isinstance(c, LineCollection)]
    [path] = [c for c in collections if c.get_array() is not None]  # coloured by speed
    [walls] = [c for c in collections if c.get_array() is None]
    return path, walls


def test_trajectory_draws_the_path_walls_start_and_virtual_walls(episode, tmp_path, saved_figures):
    tr, world = episode.trace, episode.world
    plots.plot_trajectory(world, tr, tmp_path / "t.png")
    ax = saved_figures["t.png"].axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x (m)", "y (m)")
    path, walls = _path_and_walls(ax)
    pieces = np.asarray(path.get_segments())
    x, y = np.asarray(tr.x_m), np.asarray(tr.y_m)
    assert pieces.shape == (len(x), 2, 2) and len(x) > 10
    # Piece k runs from pose k to pose k + 1; the last one ends at the final pose.
    np.testing.assert_array_equal(pieces[:, 0, 0], x)
    np.testing.assert_array_equal(pieces[:, 0, 1], y)
    np.testing.assert_array_equal(pieces[:, 1, 0], [*x[1:], tr.final_pose[0]])
    np.testing.assert_array_equal(pieces[:, 1, 1], [*y[1:], tr.final_pose[1]])
    np.testing.assert_array_equal(path.get_array(), np.abs(tr.v_mps))
    np.testing.assert_array_equal(np.asarray(walls.get_segments()).reshape(-1, 4), world.segments)
    start = _line(ax, "start")
    assert (list(start.get_xdata()), list(start.get_ydata())) == ([tr.start[0]], [tr.start[1]])
    # The dashed virtual walls: each is the fit of some step, drawn from that step's pose.
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    fitted = np.flatnonzero(np.isfinite(tr.wall_a))
    assert 1 <= len(dashed) <= 10 and fitted.size
    for ln in dashed:
        drawn = np.column_stack((ln.get_xdata(), ln.get_ydata()))
        assert any(np.allclose(drawn, plots.virtual_wall_world_xy(x[k], y[k], tr.yaw_rad[k], tr.wall_a[k],
                                                                 tr.wall_b_m[k]), atol=1e-12)
                   for k in fitted)  # fmt: skip


def test_plots_with_a_collision(trace_builder, episode, tmp_path, saved_figures):
    tr = trace_builder(20, v=1.0, collisions=((1.95, 1.9, 0.0),), end_reason="collision")
    path = plots.plot_trajectory(episode.world, tr, tmp_path / "t.png")
    assert path.stat().st_size > 0
    mark = _line(saved_figures["t.png"].axes[0], "collision")
    assert (list(mark.get_xdata()), list(mark.get_ydata())) == ([1.9], [0.0])


def test_speed_draws_driven_commanded_and_the_mean(trace_builder, tmp_path, saved_figures):
    # |v| = 0, 0.5, 1, 0.5, 0.5: mean 0.5 m/s, max 1 m/s (a reverse step counts by size).
    v = [0.0, -0.5, 1.0, 0.5, 0.5]
    v_cmd = [0.6, 0.6, 0.7, 0.8, 0.9]
    tr = trace_builder(5, v=v, v_cmd=v_cmd, collisions=((0.2, 1.0, 0.0),), end_reason="collision")
    plots.plot_speed(tr, tmp_path / "s.png")
    ax = saved_figures["s.png"].axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("time (s)", "speed (m/s)")
    driven, commanded = _line(ax, "driven"), _line(ax, "commanded")
    np.testing.assert_allclose(driven.get_xdata(), [0.0, 0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(driven.get_ydata(), [0.0, 0.5, 1.0, 0.5, 0.5])
    np.testing.assert_array_equal(commanded.get_ydata(), v_cmd)
    assert driven.get_drawstyle() == commanded.get_drawstyle() == "steps-post"
    mean = _line(ax, "mean")
    assert list(mean.get_ydata()) == [0.5, 0.5] and mean.get_label() == "mean 0.50 m/s"
    assert list(_line(ax, "collision").get_xdata()) == [0.2, 0.2]


def test_distance_error_draws_both_errors_with_gaps(trace_builder, tmp_path, saved_figures):
    virtual = [0.1, math.nan, -0.2, 0.3, 0.0]  # no virtual wall at step 1
    true_err = [0.05, 0.1, -0.1, 0.2, 0.0]
    tr = trace_builder(5, virtual_error=virtual, true_wall_error=true_err)
    plots.plot_distance_error(tr, tmp_path / "e.png")
    ax = saved_figures["e.png"].axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("time (s)", "distance error d - d_w (m)")
    v_line, t_line = _line(ax, "virtual wall"), _line(ax, "true wall")
    np.testing.assert_allclose(v_line.get_xdata(), [0.0, 0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(v_line.get_ydata(), virtual)
    np.testing.assert_array_equal(t_line.get_ydata(), true_err)
    # mean |e| over the steps that have a value: (0.1 + 0.2 + 0.3 + 0) / 4, and / 5
    assert v_line.get_label() == "virtual wall (mean |e| 0.15 m)"
    assert t_line.get_label() == "true wall (mean |e| 0.09 m)"
    zero = [ln for ln in ax.get_lines() if list(ln.get_ydata()) == [0.0, 0.0]]
    assert len(zero) == 1 and list(zero[0].get_xdata()) == [0.0, 1.0]  # axhline(0): full width


def test_plot_world(episode, tmp_path):
    path = plots.plot_world(episode.world, tmp_path / "w.png")
    with Image.open(path) as im:
        assert im.format == "PNG"


def test_virtual_wall_world_frame():
    # Robot at (1, 2) facing +y; a wall 0.8 m to its right (robot y = -0.8) runs
    # along world x = 1.8, from robot x = -0.5 to 2.0, i.e. world y = 1.5 .. 4.0.
    line = plots.virtual_wall_world_xy(1.0, 2.0, math.pi / 2, 0.0, -0.8)
    np.testing.assert_allclose(line, [[1.8, 1.5], [1.8, 4.0]], atol=1e-12)
    # A wall at 45 degrees through (0, -1) in the robot frame: the foot of the
    # perpendicular is (0.5, -0.5); drawn 2.5 m long whatever the slope.
    line = plots.virtual_wall_world_xy(0.0, 0.0, 0.0, 1.0, -1.0)
    h = math.sqrt(0.5)
    np.testing.assert_allclose(line, [[0.5 - 0.5 * h, -0.5 - 0.5 * h], [0.5 + 2 * h, -0.5 + 2 * h]], atol=1e-12)


def test_animate_gif(episode, tmp_path):
    paths = plots.animate(episode.world, episode.trace, tmp_path, max_frames=5, mp4=False)
    assert set(paths) == {"run.gif"}
    with Image.open(paths["run.gif"]) as im:
        assert im.format == "GIF" and im.n_frames == 5
