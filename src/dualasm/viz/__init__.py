"""Seeing a plan (a leaf): still images and videos of a bundle rendered headless with MuJoCo."""

from ._render import PALETTE as PALETTE
from ._render import Scene as Scene
from ._render import key_waypoints as key_waypoints
from ._render import render_file as render_file
