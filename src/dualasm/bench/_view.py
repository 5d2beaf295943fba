"""The viewer's speed: a plan served in this process, its page loaded in headless Chromium,
the plan played; how many scene updates the server sends per second, and how many frames per
second the page draws meanwhile (``requestAnimationFrame`` callbacks)."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import NamedTuple

from ..errors import DualasmError
from ..extras import require
from ..plan import Plan

_COUNT_FRAMES = """() => { window.__frames = 0;
  const tick = () => { window.__frames += 1; requestAnimationFrame(tick); };
  requestAnimationFrame(tick); }"""


class ViewResult(NamedTuple):
    waypoints: int
    parts: int
    served_s: float
    """[s] to serve the plan ..."""
    loaded_s: float
    """... and for the page to show it."""
    idle_fps: float
    """Frames the page draws per second while the plan stands still ..."""
    playing_fps: float
    """... and while it plays."""
    updates_per_s: float
    """Scene updates the server sends per second while it plays."""


def bench_view(plan: Plan, seconds: float, speed: float, browser: str) -> ViewResult:
    sync_playwright = require("playwright.sync_api", "bench view").sync_playwright
    if not Path(browser).is_file():
        raise DualasmError(f"--browser {browser}: no such file (Debian: apt-get install -y chromium)")
    from ..viz import HEADLESS_CHROMIUM, Source, serve

    t0 = time.perf_counter()
    source = Source.of_plan(plan)
    server, viewer = serve(source, port=0)
    served_s = time.perf_counter() - t0
    stop = threading.Event()
    player = threading.Thread(target=viewer.play, args=(stop,), daemon=True)
    player.start()
    try:
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=browser, args=list(HEADLESS_CHROMIUM))
            page = b.new_page(viewport={"width": 1280, "height": 800})
            t1 = time.perf_counter()
            page.goto(f"http://127.0.0.1:{server.get_port()}")
            page.get_by_text(f"{plan.task.name} · seed").wait_for(timeout=120_000)
            loaded_s = time.perf_counter() - t1
            page.evaluate(_COUNT_FRAMES)
            time.sleep(2.0)
            idle = page.evaluate("() => window.__frames") / 2.0
            viewer.speed.value = speed
            before = viewer.updates
            page.evaluate("() => { window.__frames = 0; }")
            viewer.playing.value = True
            time.sleep(seconds)
            frames = page.evaluate("() => window.__frames")
            played = viewer.updates - before
            viewer.playing.value = False
            b.close()
    finally:
        stop.set()
        server.stop()
    return ViewResult(
        len(source.frames), len(plan.task.parts), served_s, loaded_s, idle, frames / seconds, played / seconds
    )
