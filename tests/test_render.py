"""Rendering a plan headless: images of the requested size, not blank, with each part drawn in
its colour where its centre of mass projects, and videos with the expected number of frames."""

import imageio.v2 as imageio
import numpy as np
import pytest

from dualasm.cli import main
from dualasm.plan import read_bundle
from dualasm.viz import PALETTE, Scene, key_waypoints
from dualasm.viz._poses import waypoints
from dualasm.viz._render import frames_at


@pytest.fixture(scope="module")
def rings_folder(built_bundle):
    return built_bundle("rings")[1]


@pytest.fixture(scope="module")
def rings(rings_folder):
    return read_bundle(rings_folder)


def test_each_part_is_drawn_in_its_colour_where_it_is(rings):
    scene = Scene(rings, 320, 240)
    start = next(iter(waypoints(rings)))  # every part on the table, the robot at home
    image = scene.render(start)
    assert image.shape == (240, 320, 3) and image.std() > 10
    for i, p in enumerate(rings.task.parts):
        T = start.parts[p.name]
        col, row = scene.project(T[:3, :3] @ p.part.com + T[:3, 3])
        assert 0 <= col < 320 and 0 <= row < 240, p.name
        pixel = image[int(row), int(col)].astype(float)
        assert np.argmax(pixel) == np.argmax(PALETTE[i][:3]), (p.name, pixel)  # its colour, not the table's
    # a later waypoint draws the parts elsewhere: the image changes
    assert np.abs(scene.render(key_waypoints(rings)[-1]).astype(int) - image).mean() > 1


def test_render_writes_a_contact_sheet_and_videos(rings_folder, rings, tmp_path, capsys):
    png = tmp_path / "keys.png"
    assert main(["render", str(rings_folder), "--out", str(png), "--width", "200", "--height", "150"]) == 0
    sheet = imageio.imread(png)
    keys = len(key_waypoints(rings))  # each step's assembly pose and the product: 3 for rings
    assert keys == len(rings.task.steps) + 1 and sheet.shape[:2] == (150, 200 * keys) and sheet.std() > 10
    gif = tmp_path / "plan.gif"
    assert (
        main(
            [
                "render",
                str(rings_folder),
                "--out",
                str(gif),
                "--width",
                "96",
                "--height",
                "72",
                "--speed",
                "40",
            ]
        )
        == 0
    )
    expected = len(frames_at(rings, 15.0, 40.0))
    assert len(imageio.mimread(gif)) == expected
    mp4 = tmp_path / "plan.mp4"
    args = ["--width", "96", "--height", "72", "--speed", "40", "--fps", "10"]
    assert main(["render", str(rings_folder), "--out", str(mp4), *args]) == 0
    assert len(imageio.mimread(mp4, memtest=False)) == len(frames_at(rings, 10.0, 40.0))
    assert main(["render", str(rings_folder), "--out", str(tmp_path / "plan.avi")]) == 2
    assert "expected a .png" in capsys.readouterr().err
