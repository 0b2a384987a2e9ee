"""JSON schemas of every recorded topic: Foxglove's published ones, and this project's own.

Foxglove recognises a channel by its schema *name* (``foxglove.SceneUpdate`` ...); the JSON
schema body only has to describe the fields. Only the fields this project writes are spelled
out in full; the rest of each Foxglove schema is listed so the body matches its documentation
(https://docs.foxglove.dev/docs/visualization/message-schemas/).
"""

from __future__ import annotations

import json
from typing import Any

Schema = dict[str, Any]


def _obj(properties: dict[str, Any], title: str | None = None) -> Schema:
    schema: Schema = {"type": "object", "properties": properties}
    if title:
        schema["title"] = title
    return schema


NUMBER = {"type": "number"}
INTEGER = {"type": "integer"}
STRING = {"type": "string"}
BOOLEAN = {"type": "boolean"}

TIME = _obj({"sec": INTEGER, "nsec": INTEGER})
VECTOR3 = _obj({"x": NUMBER, "y": NUMBER, "z": NUMBER})
QUATERNION = _obj({"x": NUMBER, "y": NUMBER, "z": NUMBER, "w": NUMBER})
POSE = _obj({"position": VECTOR3, "orientation": QUATERNION})
COLOR = _obj({"r": NUMBER, "g": NUMBER, "b": NUMBER, "a": NUMBER})
POINT3 = _obj({"x": NUMBER, "y": NUMBER, "z": NUMBER})


def _array(items: Schema) -> Schema:
    return {"type": "array", "items": items}


CUBE = _obj({"pose": POSE, "size": VECTOR3, "color": COLOR})
LINE = _obj(
    {
        "type": {"type": "integer", "description": "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"},
        "pose": POSE,
        "thickness": NUMBER,
        "scale_invariant": BOOLEAN,
        "points": _array(POINT3),
        "color": COLOR,
        "colors": _array(COLOR),
        "indices": _array(INTEGER),
    }
)
SCENE_ENTITY = _obj(
    {
        "timestamp": TIME,
        "frame_id": STRING,
        "id": STRING,
        "lifetime": TIME,
        "frame_locked": BOOLEAN,
        "metadata": _array(_obj({"key": STRING, "value": STRING})),
        "arrows": _array({"type": "object"}),
        "cubes": _array(CUBE),
        "spheres": _array({"type": "object"}),
        "cylinders": _array({"type": "object"}),
        "lines": _array(LINE),
        "triangles": _array({"type": "object"}),
        "texts": _array({"type": "object"}),
        "models": _array({"type": "object"}),
    }
)
SCENE_UPDATE = _obj(
    {
        "deletions": _array(_obj({"timestamp": TIME, "type": INTEGER, "id": STRING})),
        "entities": _array(SCENE_ENTITY),
    },
    "foxglove.SceneUpdate",
)
LASER_SCAN = _obj(
    {
        "timestamp": TIME,
        "frame_id": STRING,
        "pose": POSE,
        "start_angle": NUMBER,
        "end_angle": NUMBER,
        "ranges": _array(NUMBER),
        "intensities": _array(NUMBER),
    },
    "foxglove.LaserScan",
)
RAW_IMAGE = _obj(
    {
        "timestamp": TIME,
        "frame_id": STRING,
        "width": INTEGER,
        "height": INTEGER,
        "encoding": STRING,
        "step": INTEGER,
        "data": {"type": "string", "contentEncoding": "base64"},
    },
    "foxglove.RawImage",
)

# This project's own topics: physical quantities as the envs' info reports them.
VEHICLES = _obj(
    {
        "episode": INTEGER,
        "time": {"type": "number", "description": "s since the episode began (the channel's log time adds episodes)"},
        "controlled": {"type": "boolean", "description": "ring: the policy drives (the IDM override is over)"},
        "collisions": INTEGER,
        "length": {"type": "number", "description": "ring: the ring's length, m"},
        # One list per quantity, index k being one vehicle throughout (named by id[k]).
        "id": _array(STRING),
        "x": {**_array(NUMBER), "description": "network x, m"},
        "y": {**_array(NUMBER), "description": "network y, m"},
        "position": {**_array(NUMBER), "description": "m along the route (the ring: mod its length)"},
        "lane": {**_array(INTEGER), "description": "1 is the rightmost lane"},
        "speed": {**_array(NUMBER), "description": "m/s"},
        "accel": {**_array(NUMBER), "description": "m/s^2 over the last step"},
        "is_av": _array(BOOLEAN),
        "fuel": {**_array(NUMBER), "description": "ring: mg/s (SUMO's emission model), when the env measures it"},
    },
    "tmarl.Vehicles",
)
ROBOTS = _obj(
    {
        "episode": INTEGER,
        "time": NUMBER,
        "robots": _array(
            _obj(
                {
                    "id": STRING,
                    "x": {"type": "number", "description": "m"},
                    "y": {"type": "number", "description": "m"},
                    "heading": {"type": "number", "description": "rad, counter-clockwise from +x"},
                }
            )
        ),
    },
    "tmarl.Robots",
)
STEP = _obj(
    {
        "episode": INTEGER,
        "step": INTEGER,
        "time": NUMBER,
        "action": {"description": "the action taken (per agent for multi-agent tasks); null at reset"},
        "reward": {"description": "the step's reward (per agent for multi-agent tasks); null at reset"},
        "terminated": {"description": "bool, or per agent"},
        "truncated": {"description": "bool, or per agent"},
        "info": {"type": "object", "description": "the scalar entries of info (per agent for multi-agent tasks)"},
    },
    "tmarl.Step",
)
METRICS = _obj({"metrics": {"type": "object"}}, "tmarl.Metrics")

SCHEMAS: dict[str, Schema] = {
    s["title"]: s for s in (SCENE_UPDATE, LASER_SCAN, RAW_IMAGE, VEHICLES, ROBOTS, STEP, METRICS)
}


def schema_bytes(name: str) -> bytes:
    return json.dumps(SCHEMAS[name], separators=(",", ":")).encode()
