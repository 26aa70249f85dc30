"""Check a Foxglove layout's panel configs offline against foxglove-sdk's layout schema.

The exported layout format (configById + mosaic) keeps each panel's config as a JSON object;
foxglove-sdk's `foxglove.layouts` module types the same configs as dataclasses (PlotConfig,
PlotSeries, ThreeDeeConfig, the 3D topic and layer settings), each serialised with camelCase
keys. Every key of our configs must be a field of the matching class (or the app's panel-title
key `foxglovePanelTitle`), and every value of a Literal-typed field one of its literals.
Usage: foxglove_layout_check.py LAYOUT.json; prints one line per problem, exits 1 if any.
"""
import dataclasses
import json
import sys
import typing

import foxglove.layouts as fl

TITLE_KEY = "foxglovePanelTitle"


def camel(name):
    head, *rest = name.split("_")
    return head + "".join(w[:1].upper() + w[1:] for w in rest)


def fields_of(cls):
    hints = typing.get_type_hints(cls, vars(fl))
    return {camel(f.name): hints[f.name] for f in dataclasses.fields(cls)}


def literals(tp):
    """The allowed literal values of a (possibly optional) Literal type, else None."""
    if typing.get_origin(tp) is typing.Literal:
        return set(typing.get_args(tp))
    out = set()
    for a in typing.get_args(tp):
        lit = literals(a)
        if lit:
            out |= lit
    return out or None


problems = []


def check(obj, cls, where, extra=()):
    if not isinstance(obj, dict):
        problems.append(f"{where}: expected an object for {cls.__name__}")
        return
    known = fields_of(cls)
    for key, value in obj.items():
        if key in extra:
            continue
        if key not in known:
            problems.append(f"{where}.{key}: not a field of foxglove.layouts.{cls.__name__}")
            continue
        lit = literals(known[key])
        if lit and value not in lit:
            problems.append(f"{where}.{key} = {value!r}: not one of {sorted(map(str, lit))}")


def main(path):
    # The camelCase rule is the SDK's own: compare it with _to_dict on default instances.
    for cls in (fl.PlotConfig, fl.ThreeDeeConfig, fl.BaseRendererPointCloudTopicSettings,
                fl.BaseRendererSceneUpdateTopicSettings, fl.BaseRendererSceneSettings):
        want = set(cls()._to_dict())
        got = set(fields_of(cls))
        assert want == got, f"{cls.__name__}: camelCase rule gives {sorted(got ^ want)} differently"
    doc = json.load(open(path))
    for key in ("configById", "layout"):
        if key not in doc:
            problems.append(f"layout: no {key}")
    panels = doc.get("configById", {})
    for pid, cfg in panels.items():
        kind = pid.split("!")[0]
        if TITLE_KEY not in cfg:
            problems.append(f"{pid}: no {TITLE_KEY} (the title Foxglove shows)")
        if kind == "Plot":
            check(cfg, fl.PlotConfig, pid, extra=(TITLE_KEY,))
            for i, s in enumerate(cfg.get("paths", [])):
                check(s, fl.PlotSeries, f"{pid}.paths[{i}]")
        elif kind == "3D":
            check(cfg, fl.ThreeDeeConfig, pid, extra=(TITLE_KEY,))
            check(cfg.get("cameraState", {}), fl.ThreeDeeCameraState, f"{pid}.cameraState")
            check(cfg.get("scene", {}), fl.BaseRendererSceneSettings, f"{pid}.scene")
            topics = {"/tyre/surface": fl.BaseRendererPointCloudTopicSettings,
                      "/tyre/scene": fl.BaseRendererSceneUpdateTopicSettings}
            for t, s in cfg.get("topics", {}).items():
                if t not in topics:
                    problems.append(f"{pid}.topics: {t} is not a topic the log's 3D panel draws")
                    continue
                check(s, topics[t], f"{pid}.topics[{t}]")
            for name, s in cfg.get("layers", {}).items():
                cls = fl.BaseRendererGridLayerSettings if s.get("layerId") == "foxglove.Grid" else None
                if cls is None:
                    problems.append(f"{pid}.layers[{name}]: unknown layerId {s.get('layerId')!r}")
                else:
                    check(s, cls, f"{pid}.layers[{name}]")
        else:
            problems.append(f"{pid}: panel type {kind!r} is not checked")

    # Every panel in the mosaic exists, and every configured panel is placed.
    placed = []

    def walk(node):
        if isinstance(node, str):
            placed.append(node)
        elif isinstance(node, dict):
            if node.get("direction") not in ("row", "column"):
                problems.append(f"layout: direction {node.get('direction')!r}")
            walk(node.get("first"))
            walk(node.get("second"))
        else:
            problems.append(f"layout: unexpected node {node!r}")

    walk(doc.get("layout"))
    for p in placed:
        if p not in panels:
            problems.append(f"layout: panel {p} has no config")
    for p in panels:
        if p not in placed:
            problems.append(f"layout: panel {p} is configured but not placed")
    for p in problems:
        print(p)
    print(f"checked {len(panels)} panels against foxglove-sdk layouts "
          f"({fl.__name__}); {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
