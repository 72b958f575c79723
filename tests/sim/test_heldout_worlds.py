"""The frozen held-out worlds of benchmarks/heldout, benchmarks/heldout2, benchmarks/heldout3
and benchmarks/heldout4 (each later set is the blind check once the sets before it have
been looked at): they load, their starts are free and next to the followed wall, each later
set's names are new, and their files stay byte-identical (no controller is run)."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import pytest

from wallfollow.side import side_sign
from wallfollow.sim.geometry import min_distance_to_walls
from wallfollow.sim.robot import side_wall_distance
from wallfollow.sim.simulation import validate_start
from wallfollow.sim.world_loader import list_worlds, load_world

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
D_WALL_M = 0.8  # the paper's d_w: every start is this far from the followed wall
BODY_RADIUS_M = 0.2

# SHA-256 of every world file as frozen: a held-out world that changes is no longer held out.
FROZEN_1 = {
    "atrium_ellipse.yaml": "fdae743c037330348f1df1ddb9fefb538b8bcbbe256f077279e26255f711f905",
    "column_hall.yaml": "0c64140c19aec25d2cf3ad5eb20ff91039a6895fe13d08f46292da336a537fa1",
    "left_hall.yaml": "0433bcdd07853580f5e022a468c0317e1b463a53155f3e0cdc2ad692c70addfa",
    "narrow_loop.yaml": "a8e2d906d4c2479c2ca1bb798b468cdc3e144f9e3de5f1910ab92eeedc460b79",
    "office_doors.yaml": "2266c59eefebc6ca0e50a0b3b7091eebcff1112c33dd6e89b8eedebab2c731a8",
    "storeroom_clutter.yaml": "242e0dfeb666262e404614112604b349f0d60f67c9b2aaa7ad3160dc76e6ed58",
    "warehouse_racks.yaml": "caa9fc3464d04ad77d014c92ad50c64371a477136be53f7059bff8e53642211a",
    "zigzag_loop.yaml": "1a47cbfdff081abfd94836480dfce6bb6fc9d802a13954b4f0d5e9135eae3494",
}

FROZEN_2 = {
    "curved_gallery.yaml": "a2b027554acfc8b516acf38f3534ec11581814033e7d9b8343286eb2fb743ee7",
    "hospital_ward.yaml": "42ed35f9a8f62e9ebc9de67c3048438ade06cab214f1609d2445fec53b964dd1",
    "lab_benches.yaml": "d41399ea7df925473d727ad3aec875d171e67026df6cd1a4e7a3bc8cad57e91a",
    "octagon_hall.yaml": "ea63eed710a34472c91029863bc540ae1ae5c9f14f49c1ed0e58152a46f58fd5",
    "parking_garage.yaml": "57e84897f285d7ffdc0348796bc5184ec67a7242d2aff64d1e47af3f2010bd80",
    "retail_store.yaml": "e82d2bf673f22cb39eb975aa280aaea90a82ff3b6b8ec8dfc2476095e443b9d8",
    "school_corridor.yaml": "ddf325123b702645fe2d537c95fc559fff5c416d2a6f0d59a59ccd8eddb6f02a",
    "service_corridor.yaml": "de39e91cbde5a535de898a735ecab7d44f018457e4340fcaf3eea969168b4dd6",
}

FROZEN_3 = {
    "airport_gate.yaml": "af8161581e1710f4bbb168459c47a513c3060a731837cf0b19bf6b3ff3d1b056",
    "apartment.yaml": "9ae3dde537e4ebed3b75e72f48a9ebfeacb7f8900bd6accddf22091da11770cb",
    "bay_lounge.yaml": "83a3f52e10e403002e42603edb968bb76011fda04b342671c8187247c4393d0c",
    "cloister.yaml": "54cb76c90ded3c1ad03783e77c5e8baf16f06c519d742cfa1e4de960cee9acd0",
    "hotel_floor.yaml": "8e6e12cd1905601d8b04ece626efc001bbc2f6075cb3e1bcb82c4928b2654f26",
    "library_stacks.yaml": "27676935463c67e24655ad8b4b454a3e6f6fccbfcc642f84b4e589bab0166349",
    "plant_room.yaml": "4c1e34eb761f5d802136f4dcef3541162fc4cff0c3d99ce0ff58c121e254db93",
    "station_concourse.yaml": "bfbc4f22a9bed040aec128112171b6a941a85f97979ab003b05cb5bb73a11689",
}

FROZEN_4 = {
    "alcove_corridor.yaml": "af8744668cc9e4290309540c19fd642d076c948fccd898535a5e8401cccb33bc",
    "clinic_waiting.yaml": "fe7f2a0503c2a813e9ef0cc0599a5c142d77e27a549a4de7c043cc0bf3148ac8",
    "gym_machines.yaml": "8744c044d41467d14278f73da9678d46e5c71b6347e3c64bf90664ae26142447",
    "kitchen_island.yaml": "934d2bfeb73c8b5abd396f2a7520feec968b0b4d7566e9030f9a05752f43b4f7",
    "museum_gallery.yaml": "ab7d0bd5d18c549ebfb0c1c4bb7db42a9cbd424b5f8763761b3a66cea7d373f0",
    "rotunda_chapel.yaml": "023b9088af668b10c068b7da6fb2aa21ef21c28a58dc5d171f4b1cb9206a2d46",
    "server_hall.yaml": "3ffc6518bd428acf4872dcc289318426d886c2e8241ea9393f64dd7cec72fd27",
    "workshop_pallets.yaml": "51be2c3529ac8246d8dc7f508dea2e986e4204ce23c3089f19a2e3ff5ed77185",
}

#: Each set's folder and its frozen files, in the order they were frozen.
SETS = {"heldout": FROZEN_1, "heldout2": FROZEN_2, "heldout3": FROZEN_3, "heldout4": FROZEN_4}
WORLDS = [(folder, name) for folder, frozen in SETS.items() for name in sorted(frozen)]


@pytest.mark.parametrize("folder", sorted(SETS))
def test_the_set_is_the_frozen_one(folder: str) -> None:
    frozen = SETS[folder]
    files = sorted(p.name for p in (BENCHMARKS / folder).glob("*.yaml"))
    assert files == sorted(frozen)
    assert len(files) >= 6
    for name in files:
        digest = hashlib.sha256((BENCHMARKS / folder / name).read_bytes()).hexdigest()
        assert digest == frozen[name], f"{folder}/{name} changed after it was frozen"


@pytest.mark.parametrize("folder", sorted(SETS))
def test_readme_lists_every_world(folder: str) -> None:
    readme = (BENCHMARKS / folder / "README.md").read_text(encoding="utf-8")
    for name in SETS[folder]:
        assert f"`{name}`" in readme, name


@pytest.mark.parametrize("later", list(SETS)[1:])
def test_no_later_set_world_shares_a_name_with_an_earlier_set_or_a_builtin(later: str) -> None:
    names = {name.removesuffix(".yaml") for name in SETS[later]}
    earlier = list(SETS)[: list(SETS).index(later)]
    before = {p.stem for folder in earlier for p in (BENCHMARKS / folder).glob("*.yaml")}
    builtin = {name for name, _ in list_worlds()}
    assert before and builtin
    assert not names & (before | builtin)


@pytest.mark.parametrize(("folder", "name"), WORLDS)
def test_loads_with_a_free_start_next_to_the_followed_wall(folder: str, name: str) -> None:
    w = load_world(BENCHMARKS / folder / name)
    assert w.name == name.removesuffix(".yaml")
    assert w.description and w.start is not None and w.side in ("right", "left")
    # free for the robot's body, as the simulator requires
    start = validate_start(w, None, BODY_RADIUS_M, w.segments, w.circles)
    # nothing is nearer than the followed wall (a curved wall's chords pass within 1 mm)
    assert min_distance_to_walls(start.x, start.y, w.segments, w.circles) >= D_WALL_M - 1e-3
    # d_w from the wall on the followed side, here and 0.4 m ahead and behind: the
    # heading runs along that wall
    sign = side_sign(w.side)
    for ahead_m in (-0.4, 0.0, 0.4):
        x = start.x + ahead_m * math.cos(start.yaw)
        y = start.y + ahead_m * math.sin(start.yaw)
        d = side_wall_distance(x, y, start.yaw, sign, w.segments, w.circles)
        assert d == pytest.approx(D_WALL_M, abs=0.01), (name, ahead_m)


def test_the_first_set_follows_both_sides() -> None:
    sides = {load_world(BENCHMARKS / "heldout" / name).side for name in FROZEN_1}
    assert sides == {"right", "left"}


def test_two_second_set_worlds_follow_the_left_wall() -> None:
    sides = [load_world(BENCHMARKS / "heldout2" / name).side for name in sorted(FROZEN_2)]
    assert sides.count("left") == 2 and sides.count("right") == len(FROZEN_2) - 2


def test_four_third_set_worlds_follow_the_left_wall() -> None:
    sides = [load_world(BENCHMARKS / "heldout3" / name).side for name in sorted(FROZEN_3)]
    assert sides.count("left") == 4 and sides.count("right") == len(FROZEN_3) - 4


def test_four_fourth_set_worlds_follow_the_left_wall() -> None:
    sides = [load_world(BENCHMARKS / "heldout4" / name).side for name in sorted(FROZEN_4)]
    assert sides.count("left") == 4 and sides.count("right") == len(FROZEN_4) - 4
