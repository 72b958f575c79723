"""``Lidar.scan_many`` and the pre-drawn noise path: the batch returns what ``scan``
returns call by call, noise and generator state included; ``scan`` builds the same
``LaserScan`` as the checked constructor."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wallfollow.errors import ScanError
from wallfollow.scan import LaserScan
from wallfollow.sim.lidar import (
    SETTINGS_FIELDS,
    Lidar,
    LidarParams,
    draw_scan_noise,
    finish_ranges_drawn,
    finish_ranges_noisy,
    pack_scan,
    scan_ranges_drawn,
    scan_ranges_many,
    scan_ranges_packed,
)
from wallfollow.sim.pose import Pose
from wallfollow.sim.world import World


def _random_world(seed: int, segments: int = 40, circles: int = 4) -> World:
    rng = np.random.default_rng(seed)
    seg = rng.uniform(-4.0, 4.0, (segments, 4))
    circ = np.column_stack((rng.uniform(-4.0, 4.0, (circles, 2)), rng.uniform(0.1, 0.5, circles)))
    return World(segments=seg, circles=circ)


def _poses(seed: int, count: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack((rng.uniform(-3.0, 3.0, (count, 2)), rng.uniform(-4.0, 4.0, count)))


LAYOUTS = [
    LidarParams(),
    LidarParams(mount_x_m=0.1, mount_y_m=-0.05, mount_yaw_rad=0.3, range_max_m=6.0),
    LidarParams.from_fov(
        math.radians(270), math.radians(0.5), no_return="range_max", too_close="no_return"
    ),
    LidarParams(num_beams=90, angle_min_rad=math.pi, angle_increment_rad=-math.radians(4.0)),
]
NOISES = [
    dict(noise_sigma_m=0.03),
    dict(dropout_prob=0.2),
    dict(noise_sigma_m=0.03, dropout_prob=0.2),
]


@pytest.mark.parametrize("params", LAYOUTS)
def test_scan_many_is_scan_row_by_row_without_noise(params: LidarParams) -> None:
    world = _random_world(1)
    poses = _poses(2, 25)
    lidar = Lidar(params)
    rng = np.random.default_rng(0)
    batch = lidar.scan_many(world, poses, rng)
    assert batch.shape == (25, params.num_beams) and batch.dtype == np.float64
    for i, pose in enumerate(poses):
        np.testing.assert_array_equal(batch[i], lidar.scan(world, pose).ranges_m)
    assert rng.random() == np.random.default_rng(0).random()  # a noise-free lidar draws nothing


@pytest.mark.parametrize("noise", NOISES)
@pytest.mark.parametrize("bitgen", [np.random.PCG64, np.random.Philox, np.random.SFC64])
def test_scan_many_is_successive_scans_with_noise(noise: dict, bitgen: type) -> None:
    world = _random_world(3)
    poses = _poses(4, 30)
    lidar = Lidar(LidarParams(mount_x_m=0.1, **noise))
    batch_rng, call_rng = np.random.Generator(bitgen(11)), np.random.Generator(bitgen(11))
    batch = lidar.scan_many(world, poses, batch_rng)
    for i, pose in enumerate(poses):
        np.testing.assert_array_equal(batch[i], lidar.scan(world, pose, call_rng).ranges_m)
    assert batch_rng.random() == call_rng.random()  # both generators advanced alike
    assert not np.array_equal(batch, Lidar(LidarParams(mount_x_m=0.1)).scan_many(world, poses))


@pytest.mark.parametrize("noise", NOISES)
def test_scan_with_numpy_draws_is_the_compiled_noise_step(noise: dict) -> None:
    # Lidar.scan draws with numpy and finishes with finish_ranges_drawn; the compiled
    # episode path draws inside numba (finish_ranges_noisy): the same ranges and state.
    p = LidarParams(**noise)
    lidar = Lidar(p)
    true_m = lidar.true_ranges(_random_world(5), (0.2, -0.1, 0.4))
    true_m[::13] = math.inf
    true_m[7] = 0.05
    ref_rng, rng = np.random.default_rng(21), np.random.default_rng(21)
    expected = np.empty_like(true_m)
    finish_ranges_noisy(
        true_m, p.range_min_m, p.range_max_m, p.noise_sigma_m, p.dropout_prob,
        p.no_return_value, p.too_close_value, ref_rng, expected,
    )  # fmt: skip
    normals = rng.standard_normal(true_m.size) if p.noise_sigma_m > 0 else np.empty(0)
    uniforms = rng.random(true_m.size) if p.dropout_prob > 0 else np.empty(0)
    got = true_m.copy()  # in place
    finish_ranges_drawn(
        got, p.range_min_m, p.range_max_m, p.noise_sigma_m, p.dropout_prob,
        p.no_return_value, p.too_close_value, normals, uniforms, got,
    )  # fmt: skip
    np.testing.assert_array_equal(got, expected)
    assert ref_rng.random() == rng.random()


def test_draw_scan_noise_draws_scan_after_scan() -> None:
    normals, uniforms = np.empty((4, 9)), np.empty((4, 9))
    draw_scan_noise(np.random.default_rng(3), True, True, normals, uniforms)
    rng = np.random.default_rng(3)
    for i in range(4):
        np.testing.assert_array_equal(normals[i], rng.standard_normal(9))
        np.testing.assert_array_equal(uniforms[i], rng.random(9))


def test_compiled_batch_entry_points_agree_with_the_lidar() -> None:
    world = _random_world(6)
    poses = _poses(7, 5)
    p = LidarParams(mount_y_m=0.05, noise_sigma_m=0.02)
    lidar = Lidar(p)
    assert lidar.settings.tolist() == [float(getattr(p, name)) for name in SETTINGS_FIELDS]
    assert not lidar.settings.flags.writeable and not lidar.beam_cos.flags.writeable
    normals = np.random.default_rng(8).standard_normal((5, p.num_beams))
    out = np.empty((5, p.num_beams))
    scan_ranges_many(
        world.segments, world.circles, poses, lidar.settings, lidar.beam_cos, lidar.beam_sin,
        normals, np.empty((5, 0)), out,
    )  # fmt: skip
    np.testing.assert_array_equal(out, lidar.scan_many(world, poses, np.random.default_rng(8)))
    one = np.empty(p.num_beams)
    x, y, yaw = poses[2]
    # grid None as scan_ranges_many passes it: the signature numba has compiled for it.
    scan_ranges_drawn(
        world.segments, world.circles, x, y, yaw, lidar.settings, lidar.beam_cos,
        lidar.beam_sin, normals[2], np.empty(0), one, None,
    )  # fmt: skip
    np.testing.assert_array_equal(one, out[2])


@pytest.mark.parametrize(("noise", "dropout"), [(0.0, 0.0), (0.02, 0.0), (0.0, 0.1), (0.02, 0.1)])
def test_packed_scan_is_the_drawn_scan(noise: float, dropout: float) -> None:
    world = _random_world(11, segments=150)
    p = LidarParams(num_beams=50, angle_increment_rad=0.1, mount_x_m=0.1, noise_sigma_m=noise,
                    dropout_prob=dropout)  # fmt: skip
    lidar = Lidar(p)
    rng = np.random.default_rng(12)
    normals = rng.standard_normal(50) if noise else np.empty(0)
    uniforms = rng.random(50) if dropout else np.empty(0)
    head = [world.num_segments, world.circles.shape[0]]
    packed = np.concatenate((head, world.segments.ravel(), world.circles.ravel(), lidar.settings,
                             lidar.beam_cos, lidar.beam_sin))  # fmt: skip
    np.testing.assert_array_equal(
        pack_scan(world.segments, world.circles, lidar.settings, lidar.beam_cos, lidar.beam_sin),
        packed,
    )
    draws = np.concatenate((normals, uniforms))
    # Writeable copies, as Lidar.scan passes them: numba compiles a kernel per argument
    # type, and these are the types it compiles anyway.
    seg, circ, settings_, bc, bs = (
        np.array(a)
        for a in (world.segments, world.circles, lidar.settings, lidar.beam_cos, lidar.beam_sin)
    )
    for grid in (None, world.lidar_grid):
        want, got = np.empty(50), np.full(50, 7.0)
        drawn_args = (seg, circ, 0.3, -0.2, 1.1, settings_)
        scan_ranges_drawn(*drawn_args, bc, bs, normals, uniforms, want, grid)
        scan_ranges_packed(packed, 0.3, -0.2, 1.1, draws, got, grid)
        np.testing.assert_array_equal(got, want)
    scan = lidar.scan(world, (0.3, -0.2, 1.1), np.random.default_rng(12))
    np.testing.assert_array_equal(scan.ranges_m, want)


def test_scan_many_inputs() -> None:
    world = _random_world(9)
    lidar = Lidar()
    rows = _poses(10, 3)
    expected = lidar.scan_many(world, rows)
    np.testing.assert_array_equal(lidar.scan_many(world, [Pose(*r) for r in rows]), expected)
    np.testing.assert_array_equal(lidar.scan_many(world, rows.tolist()), expected)
    np.testing.assert_array_equal(lidar.scan_many(world, np.asfortranarray(rows)), expected)
    bare = SimpleNamespace(segments=world.segments.copy(), circles=world.circles.copy())
    np.testing.assert_array_equal(lidar.scan_many(bare, rows), expected)
    buf = np.full((3, 360), 7.0)
    assert lidar.scan_many(world, rows, out=buf) is buf
    np.testing.assert_array_equal(buf, expected)
    for bad in (
        np.empty((3, 359)),
        np.empty((3, 360), np.float32),
        np.empty((360, 3)).T,
        buf[:, ::1][::-1],
    ):
        with pytest.raises(ValueError, match="out must be"):
            lidar.scan_many(world, rows, out=bad)
    assert lidar.scan_many(world, np.empty((0, 3))).shape == (0, 360)
    assert lidar.scan_many(world, []).shape == (0, 360)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        lidar.scan_many(world, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="finite"):
        lidar.scan_many(world, [[0.0, math.nan, 0.0]])
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        lidar.scan_many(world, [["a", "b", "c"]])
    noisy = Lidar(LidarParams(noise_sigma_m=0.01))
    with pytest.raises(ValueError, match="rng"):
        noisy.scan_many(world, rows)
    with pytest.raises(TypeError, match="Generator"):
        noisy.scan_many(world, rows, np.random.RandomState(0))  # type: ignore[arg-type]
    rng = np.random.default_rng(4)
    assert noisy.scan_many(world, np.empty((0, 3)), rng).shape == (0, 360)
    assert rng.random() == np.random.default_rng(4).random()  # nothing to draw for no scans


def test_scan_builds_the_checked_laser_scan() -> None:
    world = _random_world(12)
    p = LidarParams(mount_x_m=0.1)
    lidar = Lidar(p)
    pose = (0.5, 0.5, 0.1)
    for stamp in (None, 1.25, np.float64(2.5), 3):
        scan = lidar.scan(world, pose, stamp_s=stamp)
        checked = LaserScan(
            angle_min_rad=p.angle_min_rad,
            angle_increment_rad=p.angle_increment_rad,
            ranges_m=scan.ranges_m.copy(),
            range_min_m=p.range_min_m,
            range_max_m=p.range_max_m,
            stamp_s=stamp,
        )
        assert set(vars(scan)) == set(vars(checked))
        for name, value in vars(checked).items():
            if name != "ranges_m":
                got = getattr(scan, name)
                assert got == value and type(got) is type(value), name
        assert not scan.ranges_m.flags.writeable
    with pytest.raises(ScanError, match="stamp_s"):
        lidar.scan(world, pose, stamp_s=math.nan)
    with pytest.raises(ScanError, match="stamp_s"):
        lidar.scan(world, pose, stamp_s="soon")  # type: ignore[arg-type]


def test_scan_pose_forms_and_errors() -> None:
    world = _random_world(13)
    lidar = Lidar()
    expected = lidar.scan(world, (0.3, -0.4, 0.7)).ranges_m
    for pose in ([0.3, -0.4, 0.7], np.array([0.3, -0.4, 0.7]), Pose(0.3, -0.4, 0.7),
                 SimpleNamespace(x=0.3, y=-0.4, yaw=0.7), (np.float64(0.3), -0.4, 0.7)):  # fmt: skip
        np.testing.assert_array_equal(lidar.scan(world, pose).ranges_m, expected)
    for bad in ((0.0, math.inf, 0.0), (0.0, 0.0), ("a", 0.0, 0.0), None, np.zeros((3, 2))):
        with pytest.raises(ValueError):
            lidar.scan(world, bad)


def test_worlds_scanned_in_turn_each_get_their_own_ranges() -> None:
    # The lidar keeps writeable copies of the last World's arrays; another world
    # replaces them.
    a, b = _random_world(14), _random_world(15)
    lidar = Lidar()
    pose = (0.1, 0.2, 0.3)
    ra, rb = lidar.scan(a, pose).ranges_m, lidar.scan(b, pose).ranges_m
    assert not np.array_equal(ra, rb)
    for _ in range(2):
        np.testing.assert_array_equal(lidar.scan(a, pose).ranges_m, ra)
        np.testing.assert_array_equal(lidar.scan(b, pose).ranges_m, rb)
        np.testing.assert_array_equal(lidar.scan_many(a, [pose])[0], ra)
