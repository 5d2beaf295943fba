"""The JSON Schema of ``plan.json`` (DESIGN §7), and its validation with errors that name the file
and the key."""

from __future__ import annotations

from pathlib import Path

from ..errors import DualasmError
from ._model import Kind

FORMAT = "dualasm.plan/1"

_num = {"type": "number"}
_vec3 = {"type": "array", "items": _num, "minItems": 3, "maxItems": 3}
_row4 = {"type": "array", "items": _num, "minItems": 4, "maxItems": 4}
_pose = {"type": "array", "items": _row4, "minItems": 4, "maxItems": 4}
_side = {"enum": ["left", "right"]}
_hand = {
    "oneOf": [
        {"type": "null"},
        {
            "type": "object",
            "required": ["parts", "T_tcp_part"],
            "properties": {
                "parts": {"type": "array", "items": {"type": "string"}},
                "T_tcp_part": {"type": "object", "additionalProperties": _pose},
            },
        },
    ]
}

SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "dualasm plan",
    "type": "object",
    "required": [
        "format",
        "task",
        "seed",
        "status",
        "robot",
        "table_height",
        "max_joint_step",
        "parts",
        "steps",
        "segments",
        "stats",
    ],
    "properties": {
        "format": {"const": FORMAT},
        "task": {"type": "string"},
        "seed": {"type": "integer"},
        "status": {"enum": ["solved", "failed"]},
        "reason": {"type": "string"},
        "robot": {
            "type": "object",
            "required": ["urdf", "config", "joints", "flange", "T_flange_tcp"],
            "properties": {
                "urdf": {"type": "string"},
                "config": {"type": "string"},
                "joints": {"type": "array", "items": {"type": "string"}, "minItems": 1},
                "flange": {
                    "type": "object",
                    "required": ["left", "right"],
                    "additionalProperties": {"type": "string"},
                },
                "T_flange_tcp": {
                    "type": "object",
                    "required": ["left", "right"],
                    "additionalProperties": _pose,
                },
            },
        },
        "table_height": _num,
        "max_joint_step": {"type": "number", "exclusiveMinimum": 0},
        "parts": {
            "type": "object",
            "minProperties": 2,
            "additionalProperties": {
                "type": "object",
                "required": ["mesh", "mass", "com", "T_world_start", "T_asm_part"],
                "properties": {
                    "mesh": {"type": "string"},
                    "mass": {"type": "number", "exclusiveMinimum": 0},
                    "com": _vec3,
                    "T_world_start": _pose,
                    "T_asm_part": _pose,
                },
            },
        },
        "steps": {
            "type": "array",
            "items": {
                "type": "object",
                "required": [
                    "index",
                    "added",
                    "held",
                    "holding_arm",
                    "assembling_arm",
                    "T_world_asm",
                    "removal",
                    "threshold_deg",
                ],
                "properties": {
                    "index": {"type": "integer", "minimum": 1},
                    "added": {"type": "string"},
                    "held": {"type": "array", "items": {"type": "string"}},
                    "holding_arm": _side,
                    "assembling_arm": _side,
                    "held_by": {"enum": ["table"]},
                    "then": {"enum": ["put down"]},
                    "T_world_asm": _pose,
                    "removal": {"type": "array", "items": _vec3, "minItems": 1},
                    "threshold_deg": {"type": "number", "minimum": 0, "maximum": 180},
                    "choice": {
                        "type": "object",
                        "properties": {
                            k: {"type": "integer", "minimum": 0} for k in ("pose", "hold_grasp", "add_grasp")
                        },
                    },
                    "counts": {"type": "object"},
                },
            },
        },
        "segments": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["name", "step", "kind", "t", "q", "attached"],
                "properties": {
                    "name": {"type": "string"},
                    "step": {"type": "integer", "minimum": 0},
                    "kind": {"enum": [str(k) for k in Kind]},
                    "also": {"enum": [str(k) for k in Kind]},
                    "arm": _side,
                    "t": {"type": "array", "items": _num, "minItems": 1},
                    "q": {"type": "array", "items": {"type": "array", "items": _num}, "minItems": 1},
                    "attached": {
                        "type": "object",
                        "required": ["left", "right"],
                        "properties": {"left": _hand, "right": _hand},
                    },
                    "gripper": {
                        "type": "object",
                        "properties": {
                            "left": {"type": "number", "minimum": 0},
                            "right": {"type": "number", "minimum": 0},
                        },
                        "additionalProperties": False,
                    },
                    "gravity": {
                        "oneOf": [
                            {"type": "null"},
                            {
                                "type": "object",
                                "required": ["frame_part", "removal", "threshold_deg"],
                                "properties": {
                                    "frame_part": {"type": "string"},
                                    "removal": {"type": "array", "items": _vec3},
                                    "parts": {"type": "array", "items": {"type": "string"}},
                                    "threshold_deg": {
                                        "oneOf": [_num, {"type": "array", "items": _num}],
                                    },
                                },
                            },
                        ]
                    },
                },
            },
        },
        "stats": {"type": "object"},
    },
}


def validate(data: dict, path: Path) -> None:
    """Raise :class:`DualasmError` naming ``path`` and the key of the first violation of the
    schema (then of the shapes the schema cannot say: joint vectors as long as ``robot.joints``,
    ``t`` as long as ``q``, parts named in steps and segments)."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(SCHEMA)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        where = e.json_path.removeprefix("$").removeprefix(".")
        raise DualasmError(f"{path}: {where or '(top level)'}: {e.message}")
    dof = len(data["robot"]["joints"])
    parts = set(data["parts"])
    for i, s in enumerate(data["steps"]):
        for name in [s["added"], *s["held"]]:
            if name not in parts:
                raise DualasmError(f"{path}: steps[{i}]: part {name!r} is not in 'parts'")
    for i, seg in enumerate(data["segments"]):
        where = f"{path}: segments[{i}] ({seg['name']})"
        if any(len(q) != dof for q in seg["q"]):
            raise DualasmError(f"{where}.q: every waypoint needs {dof} joint values (robot.joints)")
        if len(seg["t"]) != len(seg["q"]):
            raise DualasmError(f"{where}: t has {len(seg['t'])} entries, q {len(seg['q'])}")
        for side, hand in seg["attached"].items():
            if hand is None:
                continue
            for name in hand["parts"]:
                if name not in parts or name not in hand["T_tcp_part"]:
                    raise DualasmError(
                        f"{where}.attached.{side}: part {name!r} needs an entry in 'parts' and in T_tcp_part"
                    )
