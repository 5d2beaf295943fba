"""The browser viewer: `dualasm view` started on a bundle and on a task, its page loaded in a real
headless Chromium (Debian's package, driven by Playwright), and what the canvas shows compared
between screenshots: the robot and the parts are drawn (hiding each changes the canvas, the parts
in their own colours), the timeline moves the scene, the candidates are drawn on request."""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys
import time
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest
from scipy.ndimage import binary_erosion

from dualasm.cli import main
from dualasm.plan import read_bundle
from dualasm.viz import HEADLESS_CHROMIUM, PALETTE, Source, serve
from dualasm.viz._poses import Seated
from dualasm.viz._view import NEAR_DEG, margin_colour

CHROMIUM = Path("/usr/bin/chromium")  # Debian's package; .ci/run installs it


@pytest.fixture(scope="module")
def browser():
    playwright = pytest.importorskip("playwright.sync_api")
    assert CHROMIUM.is_file(), "the viewer's test needs Debian's chromium: apt-get install -y chromium"
    with playwright.sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=list(HEADLESS_CHROMIUM))
        yield b
        b.close()


class Served:
    """`dualasm view SOURCE` in a process of its own, and its URL."""

    def __init__(self, source: str):
        self.process = subprocess.Popen(
            [sys.executable, "-m", "dualasm.cli", "view", source, "--port", "0"],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.url, seen = "", []
        assert self.process.stdout is not None
        deadline = time.monotonic() + 120
        while not self.url and time.monotonic() < deadline:
            line = self.process.stdout.readline()
            if not line:
                break
            seen.append(line)
            found = re.search(r"viewing .* at (http://\S+)", line)
            self.url = found.group(1) if found else ""
        assert self.url, "".join(seen)

    def stop(self) -> None:
        self.process.terminate()
        self.process.wait(timeout=30)


#: Two canvases differing in no more pixels than this show the same scene.
SAME_PX = 10
#: Hidden in screenshots: the panel and the notifications drawn over the canvas.
OVERLAYS = ".mantine-Notifications-root, .mantine-Paper-root { visibility: hidden !important; }"
#: How long one screenshot may wait for the canvas to hold still [ms].
SHOT_TIMEOUT_MS = 90_000


def canvas(page) -> np.ndarray:
    """``(h, w, 3) int`` what the 3D canvas shows."""
    # software rendering on a loaded machine can take seconds a frame: Playwright waits for two
    # frames with the canvas in place before each shot
    shot = page.locator("canvas").first.screenshot(style=OVERLAYS, timeout=SHOT_TIMEOUT_MS)
    return imageio.imread(io.BytesIO(shot)).astype(int)[..., :3]


def changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(h, w) bool``: pixels that differ, with their neighbours, by more than anti-aliasing does
    (edges moved by a pixel do not count)."""
    return binary_erosion(np.abs(a - b).sum(axis=2) > 24, np.ones((3, 3), dtype=bool))


def parts_drawn(shot: np.ndarray) -> np.ndarray:
    """``(h, w) bool``: the pixels in a part's saturated colour (the grey robot, the warm table and
    the white sky are not), leaving out the world axes drawn in the lower-left corner."""
    saturated = (shot.max(axis=2) - shot.min(axis=2)) > 60
    saturated[-100:, :100] = False
    return saturated


def becomes(page, expected: np.ndarray, same: bool, tries: int = 60) -> np.ndarray:
    """The canvas once it differs from ``expected`` (or, ``same``, once it matches it again),
    settled; as it is after ``tries`` half-seconds if that never happens."""
    now = canvas(page)
    for _ in range(tries):
        if (changed(now, expected).sum() <= SAME_PX) == same:
            break
        time.sleep(0.5)
        now = canvas(page)
    return settled(page)


def settled(page, tries: int = 40) -> np.ndarray:
    """The canvas once two screenshots half a second apart agree."""
    last = canvas(page)
    for _ in range(tries):
        time.sleep(0.5)
        now = canvas(page)
        if changed(now, last).sum() <= SAME_PX:
            return now
        last = now
    return last


@contextlib.contextmanager
def opened(browser, source: str, title: str, width: int = 800, height: int = 600):
    """`dualasm view SOURCE` served and open in a page, once ``title`` shows on it."""
    served = Served(source)
    page = browser.new_page(viewport={"width": width, "height": height})
    try:
        page.goto(served.url)
        page.get_by_text(title).wait_for(timeout=60_000)
        yield page
    finally:
        page.close()
        served.stop()


@pytest.fixture(scope="module")
def rings_page(built_bundle, browser):
    with opened(browser, str(built_bundle("rings")[1]), "rings · seed 0 · solved", 1000, 700) as page:
        yield page


def test_the_page_draws_the_robot_and_the_parts_in_their_colours(rings_page):
    page = rings_page
    shown = settled(page)
    assert shown.std() > 10
    page.get_by_label("parts", exact=True).uncheck()
    no_parts = becomes(page, shown, same=False)
    page.get_by_label("parts", exact=True).check()
    parts = changed(shown, no_parts)
    assert parts.sum() > 200  # the three rings parts cover a few thousand pixels at this size
    px = shown[parts]
    saturated = px[(px.max(axis=1) - px.min(axis=1)) > 60]
    for rgba in PALETTE[:3]:  # base, ring1, ring2: each part's colour is on the canvas
        assert (np.argmax(saturated, axis=1) == np.argmax(rgba[:3])).sum() > 20, rgba
    assert changed(becomes(page, shown, same=True), shown).sum() <= SAME_PX
    page.get_by_label("robot", exact=True).uncheck()
    no_robot = becomes(page, shown, same=False)
    page.get_by_label("robot", exact=True).check()
    robot = changed(shown, no_robot)
    assert robot.mean() > 0.02  # the robot fills a good part of the view (5 % of it)
    grey = shown[robot]
    assert np.median(grey.max(axis=1) - grey.min(axis=1)) < 30  # drawn in its own grey, not the parts'
    assert changed(becomes(page, shown, same=True), shown).sum() <= SAME_PX  # both back: the same picture


def test_moving_the_timeline_moves_the_scene(rings_page, built_bundle):
    page = rings_page
    n = len(read_bundle(built_bundle("rings")[1]).segments)
    start = settled(page)
    page.get_by_text(f"segment 1/{n}").wait_for()
    slider = page.locator("[role=slider]").first
    slider.focus()
    page.keyboard.press("End")  # the end of the plan: the product held in the air
    page.get_by_text(f"segment {n}/{n}").wait_for(timeout=30_000)
    end = becomes(page, start, same=False)
    moved = changed(start, end)
    assert moved.mean() > 0.005  # the arms and the parts moved
    # the parts (the saturated pixels, but for the world axes in the lower-left corner) left the
    # table for the hand: hardly a pixel of theirs is where it was, and it changed
    was, now = parts_drawn(start), parts_drawn(end)
    assert was.sum() > 200 and now.sum() > 200
    assert (was & now).sum() < 0.1 * min(was.sum(), now.sum())
    assert (moved & was).sum() > 0.7 * was.sum() and (moved & now).sum() > 0.7 * now.sum()
    page.get_by_text("removal direction to gravity (arrows)").wait_for()  # the gravity table is shown
    assert (
        page.get_by_role("cell", name="ring1").count() == 1
        and page.get_by_role("cell", name="ring2").count() == 1
    )
    slider.focus()
    page.keyboard.press("Home")
    page.get_by_text(f"segment 1/{n}").wait_for(timeout=30_000)
    assert changed(becomes(page, start, same=True), start).sum() <= SAME_PX


def test_candidates_are_drawn_on_request(rings_page):
    page = rings_page
    before = settled(page)
    page.get_by_label("grasp candidates").check()
    grasps = becomes(page, before, same=False, tries=240)  # the grasps are synthesised first
    page.get_by_label("grasp candidates").uncheck()
    drawn = np.argwhere(changed(before, grasps))
    assert len(drawn) > 30  # the base's grasp frames, small at this distance
    lo, hi = np.percentile(drawn, [5, 95], axis=0)
    assert (hi - lo).max() < 120  # around one part (the base), not all over (a few shadow pixels aside)
    becomes(page, before, same=True)
    page.get_by_label("assembly poses (gravity filter)").check()
    poses = becomes(page, before, same=False)
    page.get_by_label("assembly poses (gravity filter)").uncheck()
    assert changed(before, poses).sum() > 100  # frames at the assembly positions in the air
    assert changed(becomes(page, before, same=True), before).sum() <= SAME_PX


def test_a_task_is_shown_at_rest_and_assembled(browser):
    with opened(browser, "rings", "the task: parts at rest, and assembled") as page:
        assert settled(page).std() > 10


def test_the_source_follows_the_bundle(built_bundle):
    bundle = read_bundle(built_bundle("rings")[1])
    source = Source.of_plan(bundle)
    times = np.array([w.t for w in source.frames])
    assert np.all(np.diff(times) >= 0) and source.duration == times[-1]
    mid = source.at(times[len(times) // 2] + 1e-6)
    assert mid.t == times[len(times) // 2]
    assert source.at(-1.0) is source.frames[0] and source.at(1e9) is source.frames[-1]
    # while the product is carried, every seated part is listed with its angle above its threshold
    last = source.frames[-1]
    assert [s.part for s in last.loose] == ["ring1", "ring2"]
    assert all(s.angle_deg > s.threshold_deg for s in last.loose)
    n = len(bundle.segments)
    assert f"{n}/{n}" in source.label(last)


def test_a_failed_plan_shows_its_reason_and_where_it_stopped(tmp_path):
    folder = tmp_path / "failed"
    assert main(["plan", "rings", "--threshold-deg", "180", "--out", str(folder)]) == 1
    bundle = read_bundle(folder)
    source = Source.of_plan(bundle)
    assert len(source.frames) == 1 and "at rest" in source.label(source.frames[0])
    server, viewer = serve(source, port=0)
    try:
        assert bundle.reason and bundle.reason in viewer.header.content
        assert "failed" in viewer.header.content
    finally:
        server.stop()


def test_margin_colours():
    def at(angle: float) -> tuple[int, int, int]:
        return margin_colour(Seated("p", np.zeros(3), angle, 90.0))

    assert at(90.0 + NEAR_DEG / 2)[0] > 200 and at(90.0 + NEAR_DEG / 2)[1] < 60  # red near the threshold
    assert at(90.0 + 3 * NEAR_DEG)[1] > at(90.0 + 3 * NEAR_DEG)[0]  # green far from it


def test_view_refuses_a_folder_without_a_plan(tmp_path, capsys):
    assert main(["view", str(tmp_path)]) == 2
    assert "no plan.json" in capsys.readouterr().err


def test_a_baxter_plan_shows_the_robot_with_its_mounted_grippers(built_bundle, browser):
    with opened(browser, str(built_bundle("rings-baxter")[1]), "rings-baxter · seed 0 · solved") as page:
        shown = settled(page)
        page.get_by_label("robot", exact=True).uncheck()
        robot = changed(shown, becomes(page, shown, same=False))
        assert robot.mean() > 0.02  # Baxter's meshes fill a good part of the view
