"""Docs and examples run, and the type stubs name what the module has."""

from __future__ import annotations

import ast
import doctest
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dsr
from conftest import REPO, decode_png

STUB = Path(dsr.__file__).with_name("_dsr.pyi")


def test_package_docstring_examples_run():
    result = doctest.testmod(dsr, verbose=False)
    assert result.attempted > 0 and result.failed == 0


def test_stub_and_module_agree():
    tree = ast.parse(STUB.read_text())
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    names |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)}
    public = {n for n in names if not n.startswith("_")} | {"__version__"}
    # the pure-Python helpers (dsr._animate) carry their own type hints
    from dsr import _animate

    assert public | set(_animate.__all__) == set(dsr.__all__)
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        runtime = getattr(dsr._dsr, cls.name)
        for member in cls.body:
            if isinstance(member, ast.FunctionDef) and member.name != "__init__":
                assert hasattr(runtime, member.name), f"{cls.name}.{member.name}"
    # every public runtime method and property is in the stub
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef) and not issubclass(getattr(dsr._dsr, n.name), BaseException)):
        stubbed = {m.name for m in cls.body if isinstance(m, ast.FunctionDef)}
        runtime = {m for m in dir(getattr(dsr._dsr, cls.name)) if not m.startswith("__")}
        assert runtime <= stubbed, f"{cls.name}: {runtime - stubbed} missing from the stub"


def test_stubtest_finds_no_mismatch(tmp_path):
    pytest.importorskip("mypy", reason="mypy is in the test extras")
    p = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "dsr._dsr", "--mypy-config-file", str(tmp_path / "none.ini")],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert p.returncode == 0, p.stdout + p.stderr


def test_docstrings_are_present():
    for name in ["Volume", "Camera", "Scene", "RenderResult", "render", "load_volume", "FormatError", "SceneError"]:
        assert getattr(dsr, name).__doc__, name


def test_render_numpy_example(tmp_path):
    out = tmp_path / "blobs.png"
    subprocess.run(
        [sys.executable, str(REPO / "examples/python/render_numpy.py"), "-o", str(out), "--size", "48", "--grid", "24"],
        check=True, capture_output=True, timeout=120,
    )
    img = decode_png(out.read_bytes())
    assert img.shape == (48, 48, 3) and len(np.unique(img.reshape(-1, 3), axis=0)) > 10


def test_nibabel_example_runs_or_skips_cleanly(tmp_path):
    out = tmp_path / "n.png"
    p = subprocess.run(
        [sys.executable, str(REPO / "examples/python/nibabel_example.py"), "-o", str(out), "--size", "32"],
        capture_output=True, text=True, timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert "skipping" in p.stdout or out.is_file()


def test_hydrogen_example_scene_renders_small():
    r = dsr.Scene.load(REPO / "examples/hydrogen.toml").render(width=64, height=64)
    assert r.image.shape == (64, 64, 3) and r.stats["primary_hits"] > 100
