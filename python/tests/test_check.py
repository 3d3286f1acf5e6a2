"""Clearance reports through Python equal the command line, against closed forms."""

import json
import math
import subprocess
from pathlib import Path

import pytest

import bezclip

from test_queries import ROOT, _cli

SCENE = ROOT / "examples" / "scenes" / "assembly.json"


def test_check_equals_the_command_line():
    py = bezclip.check(SCENE)
    out = subprocess.run([str(_cli()), "check", "--json", str(SCENE)], capture_output=True)
    assert out.returncode == 0
    assert json.loads(out.stdout) == py.data
    table = subprocess.run([str(_cli()), "check", str(SCENE)], capture_output=True).stdout.decode()
    assert table == py.table


def test_check_against_closed_forms_and_clearance():
    scene = json.loads(SCENE.read_text())
    r = bezclip.check(scene)
    by = {(p["a"], p["b"]): p for p in r.pairs}
    # The plate is z = 0.5·B1(u)·B1(v)·... with its top (1, 1, 0.125) right under the bolt.
    assert by[("bolt", "plate")]["distance"] == pytest.approx(0.9 - 0.3 - 0.125, abs=1e-9)
    assert by[("cable", "sensor")]["distance"] == pytest.approx(math.hypot(1.75, 0.5), abs=1e-9)
    assert r.passed and r.data["counts"]["pairs"] == 15
    tight = bezclip.check(scene, clearance=0.5)
    assert not tight.passed and tight.data["counts"]["failed"] == 1
    assert [p for p in tight.pairs if p["status"] == "fail"][0]["a"] == "bolt"
    out = subprocess.run([str(_cli()), "check", "--clearance", "0.5", str(SCENE)], capture_output=True)
    assert out.returncode == 1


def test_check_bad_scene():
    with pytest.raises(ValueError, match=r"clearance: must be a finite number >= 0"):
        bezclip.check({"version": 1, "clearance": "wide", "shapes": {}})
