"""Plots: files are written, are PNG/GIF, and the virtual wall lands where it should."""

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


def test_write_plots(episode, tmp_path):
    paths = plots.write_plots(episode.world, episode.trace, tmp_path, title="scene2")
    assert set(paths) == {"trajectory.png", "speed.png", "distance_error.png"}
    for path in paths.values():
        with Image.open(path) as im:
            assert im.format == "PNG" and im.size[0] > 300


def test_plots_with_a_collision(trace_builder, episode, tmp_path):
    tr = trace_builder(20, v=1.0, collisions=((1.95, 1.9, 0.0),), end_reason="collision")
    path = plots.plot_trajectory(episode.world, tr, tmp_path / "t.png")
    assert path.stat().st_size > 0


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
