"""dsr scene files: read one (volume paths made absolute) and write a scene dict back as TOML.

The writer knows just enough TOML for dsr's scene format: the tables
`[image]`, `[camera]`, `[render]`, the arrays of tables `[[lights]]`,
`[[surfaces]]`, `[[planes]]`, and `[volumes.NAME]`, with values that are
bools, numbers, strings, arrays and inline tables. The sections build their
variants as dicts (`json` copies of a loaded scene) and write them to the
work folder, so relative paths must be absolute first (`load_scene`).
"""

import json
import tomllib
from pathlib import Path


def toml_value(v):
    """A TOML value: bool, int, float, string, array or inline table (nested)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} as TOML")


def dump_scene(scene):
    """A dsr scene dict as TOML text."""
    lines = []
    for key in ("image", "camera", "render"):
        if key in scene:
            lines.append(f"[{key}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in scene[key].items()]
            lines.append("")
    for key in ("lights", "surfaces", "planes"):
        for item in scene.get(key, []):
            lines.append(f"[[{key}]]")
            lines += [f"{k} = {toml_value(v)}" for k, v in item.items()]
            lines.append("")
    for name, vol in scene.get("volumes", {}).items():
        lines.append(f"[volumes.{name}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in vol.items()]
        lines.append("")
    return "\n".join(lines)


def load_scene(path):
    """Parse a scene file, making volume paths absolute so the dict can be written elsewhere."""
    path = Path(path).resolve()
    with open(path, "rb") as f:
        scene = tomllib.load(f)
    for vol in scene.get("volumes", {}).values():
        for key in ("file", "mesh"):
            if key in vol:
                vol[key] = str((path.parent / vol[key]).resolve())
    return scene


def write_scene(scene, path):
    """Write the scene dict to `path` as TOML; returns the path."""
    Path(path).write_text(dump_scene(scene))
    return Path(path)
