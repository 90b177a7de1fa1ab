"""The field tables (luxel.scene.fields) that the scene format is made from: the committed
docs/scene-format.md is what scripts/scene_format.py writes from them, and each bound in a
table is the one both the file reader and the constructor enforce."""

import importlib.util
import math
from pathlib import Path

import pytest

import luxel as lx
from luxel.scene.lights import LIGHT_TYPES

ROOT = Path(__file__).resolve().parents[1]
TYPES = {"camera perspective": lx.Camera, "camera orthographic": lx.OrthographicCamera,
         **{f"light {name}": cls for name, cls in LIGHT_TYPES.items()}, "material": lx.Material}


def _script():
    spec = importlib.util.spec_from_file_location("scene_format",
                                                  ROOT / "scripts" / "scene_format.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_reference_is_up_to_date():
    committed = (ROOT / "docs" / "scene-format.md").read_text(encoding="utf-8")
    assert committed == _script().document(), \
        "docs/scene-format.md is stale: run python scripts/scene_format.py"


def _entry(what, key, value):
    """A scene file (text) whose camera / light / material sets `key` to `value`."""
    kind, _, name = what.partition(" ")
    camera = "camera: {eye: [0, 0, 5], target: [0, 0, 0]}\n"
    if kind == "camera":
        return f"camera: {{type: {name}, eye: [0, 0, 5], target: [0, 0, 0], {key}: {value}}}\n"
    if kind == "light":
        required = {"position": "[0, 0, 0]", "direction": "[0, -1, 0]"}
        keys = {k: v for k, v in required.items() if LIGHT_TYPES[name].FIELDS.get(k)}
        keys[key] = value
        fields = ", ".join(f"{k}: {v}" for k, v in keys.items())
        return camera + f"lights: [{{type: {name}, {fields}}}]\n"
    return camera + f"materials: {{m: {{{key}: {value}}}}}\n"


BOUNDED = [(what, f) for what, cls in TYPES.items() for f in cls.FIELDS.values() if f.bounds]


@pytest.mark.parametrize("what, field", BOUNDED, ids=[f"{w} {f.key}" for w, f in BOUNDED])
def test_each_bound_is_enforced_by_the_reader_and_the_constructor(tmp_path, what, field):
    cls = TYPES[what]
    step = 1 if field.kind == "count" else 1e-9        # the nearest value beside the bound
    for op, bound in field.bounds.items():
        outside = bound - step if op in ("gt", "ge") else bound + step
        inside = bound + step if op in ("gt", "ge") else bound - step
        if field.kind == "count" and op in ("ge", "le"):
            inside = bound                             # a whole number: the bound itself
        if op in ("gt", "lt"):
            outside = bound                            # an open end refuses the bound itself
        path = tmp_path / "s.yaml"
        path.write_text(_entry(what, field.key, outside))
        with pytest.raises(lx.LuxelError, match=rf"{field.key}: must be "):
            lx.Scene.from_file(path)
        path.write_text(_entry(what, field.key, inside))
        lx.Scene.from_file(path)
        radians = math.radians if field.unit == "degrees" else float
        with pytest.raises(lx.LuxelError, match=rf"{field.attr} must be in"):
            cls(**{field.attr: radians(outside)})
        cls(**{field.attr: radians(inside)})


def test_the_schema_has_each_table_s_keys_in_order():
    from luxel.scene.io import schema

    models = {"camera perspective": schema._CAMERAS["perspective"][0],
              "camera orthographic": schema._CAMERAS["orthographic"][0],
              **{f"light {n}": m for n, m in schema._LIGHT_SPECS.items()},
              "material": schema._MaterialSpec}
    for what, cls in TYPES.items():
        keys = [k for k in models[what].model_fields if k != "type"]
        assert keys == list(cls.FIELDS), what


# Primitives and the checker texture: their tables (primitives.FIELDS, CHECKER_FIELDS)
# are their functions' parameters, in order; each bound is enforced by the function (in its
# own words) and so by the file reader, which names the key's place.
from luxel.geometry import primitives  # noqa: E402
from luxel.shading.textures import CHECKER_FIELDS  # noqa: E402

PRIMITIVE_BOUNDS = [(name, f) for name, fields in primitives.FIELDS.items()
                    for f in fields.values() if f.bounds]
#: What a value at a bound needs beside it to be valid (the torus's tube is the thinner).
_BESIDE = {("torus", "major_radius"): {"minor_radius": 1e-10}}


def test_each_primitive_s_table_is_its_parameters_in_order():
    import inspect

    from luxel.scene.io import schema

    assert list(primitives.FIELDS) == primitives.__all__
    for name, fields in primitives.FIELDS.items():
        params = inspect.signature(getattr(primitives, name)).parameters
        assert list(fields) == list(params), name
        assert [f.default for f in fields.values()] == [p.default for p in params.values()]
        assert [k for k in schema._PRIMITIVES[name].model_fields if k != "primitive"] == \
            list(fields), name
    params = inspect.signature(lx.Texture.checker).parameters
    assert list(CHECKER_FIELDS) == list(params) == list(schema._CheckerArgs.model_fields)


@pytest.mark.parametrize("name, field", PRIMITIVE_BOUNDS,
                         ids=[f"{n} {f.key}" for n, f in PRIMITIVE_BOUNDS])
def test_each_primitive_bound_is_enforced_by_the_function_and_the_reader(tmp_path, name, field):
    function = getattr(primitives, name)
    beside = _BESIDE.get((name, field.key), {})
    for op, bound in field.bounds.items():
        if field.kind == "count":
            outside, inside = (bound - 1, bound) if op == "ge" else (bound + 1, None)
        else:
            outside, inside = bound, bound + 1e-9      # lengths: the open end "> 0"
        with pytest.raises(lx.LuxelError, match=rf"^{name}: {field.key} must be "):
            function(**{field.key: outside})
        path = tmp_path / "s.yaml"
        path.write_text(f"meshes:\n  a: {{primitive: {name}, {field.key}: {outside}}}\n")
        with pytest.raises(lx.LuxelError, match=rf"meshes\.a\.{field.key}: {name}: "
                                                rf"{field.key} must be "):
            lx.Scene.from_file(path)
        if inside is not None:  # (the largest counts make meshes too big for a test)
            function(**{field.key: inside}, **beside)


@pytest.mark.parametrize("key", [k for k, f in CHECKER_FIELDS.items() if f.bounds])
def test_each_checker_bound_is_enforced_by_the_constructor_and_the_reader(tmp_path, key):
    low = CHECKER_FIELDS[key].bounds["ge"]
    with pytest.raises(lx.LuxelError, match=rf"^Texture.checker: {key} must be a whole number "
                                            rf">= {low}, got {low - 1}$"):
        lx.Texture.checker(**{key: low - 1})
    lx.Texture.checker(**{key: low})
    path = tmp_path / "s.yaml"
    path.write_text(f"textures:\n  c: {{checker: {{{key}: {low - 1}}}}}\n")
    with pytest.raises(lx.LuxelError, match=rf"textures\.c\.checker\.{key}: must be >= {low}"):
        lx.Scene.from_file(path)
