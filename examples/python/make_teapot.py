"""Writes the Utah teapot (Martin Newell, 1975) as a FORMAT.md document of
32 bicubic ``bezier_surface`` patches: python/bezclip/data/teapot.json.

The control points are Newell's data as three.js ships them in
examples/jsm/geometries/TeapotGeometry.js (three.js is MIT licensed; the
teapot data is Newell's, long circulated freely). They are taken as given:
z up, the usual height 3.15, no Blinn rescaling, no lid fitting. Usage:

    npm pack three && tar xzf three-*.tgz
    python examples/python/make_teapot.py package/examples/jsm/geometries/TeapotGeometry.js
"""

import json
import re
import sys
from pathlib import Path

NAMES = ["rim"] * 4 + ["body"] * 8 + ["handle"] * 4 + ["spout"] * 4 + ["lid"] * 8 + ["bottom"] * 4


def js_array(src: str, name: str) -> list:
    body = re.search(r"const " + name + r" = \[(.*?)\];", src, re.S).group(1)
    body = re.sub(r"/\*.*?\*/", "", body)
    return [float(x.replace(" ", "")) for x in body.replace("\n", " ").split(",") if x.strip()]


def main(path: str) -> None:
    src = Path(path).read_text()
    patches = [int(i) for i in js_array(src, "teapotPatches")]
    verts = js_array(src, "teapotVertices")
    assert len(patches) == 32 * 16, len(patches)
    shapes = {}
    for p in range(32):
        idx = patches[16 * p : 16 * p + 16]
        pts = [[verts[3 * idx[4 * i + j] : 3 * idx[4 * i + j] + 3] for j in range(4)] for i in range(4)]
        shapes[f"{NAMES[p]}_{p:02d}"] = {"type": "bezier_surface", "points": pts}
    shapes["probe"] = {"type": "point", "at": [0.0, 0.0, 4.0]}
    queries = [{"id": f"d_{n}", "op": "distance", "a": n, "b": "probe"} for n in shapes if n.startswith("lid")]
    source = (
        "Utah teapot, Martin Newell (1975): 32 bicubic Bezier patches; control points as three.js "
        "(MIT License) ships them in examples/jsm/geometries/TeapotGeometry.js; z up, height 3.15"
    )
    doc = {"version": 1, "source": source, "tolerance": 1e-9, "shapes": shapes, "queries": queries}
    out = Path(__file__).resolve().parents[2] / "python" / "bezclip" / "data" / "teapot.json"
    out.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {out} ({len(shapes) - 1} patches)")


if __name__ == "__main__":
    main(sys.argv[1])
