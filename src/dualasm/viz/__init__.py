"""Seeing a plan (a leaf): the browser viewer (viser), and still images and videos of a bundle
rendered headless with MuJoCo."""

from ._render import PALETTE as PALETTE
from ._render import Scene as Scene
from ._render import key_waypoints as key_waypoints
from ._render import render_file as render_file
from ._render import render_replay as render_replay
from ._view import HEADLESS_CHROMIUM as HEADLESS_CHROMIUM
from ._view import Source as Source
from ._view import Viewer as Viewer
from ._view import serve as serve
