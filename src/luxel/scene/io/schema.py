"""The scene format's schema: a pydantic model per mapping of the file (unknown keys
refused with a did-you-mean), strict types and ranges, and a discriminated union per
choice (camera, light, texture, mesh, transform) that explains a value it cannot place."""

import difflib
from typing import Annotated, Literal, Optional, Union

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Discriminator, Field, Strict,
                      Tag, create_model, model_validator)
from pydantic_core import PydanticCustomError

from ...geometry import primitives
from ...shading import textures as tx
from ..camera import Camera, OrthographicCamera
from ..lights import LIGHT_TYPES
from ..materials import Material
from .errors import _TAG, CHOICE_ERRORS, _got, _suggest

class _Spec(BaseModel):
    """Base of every mapping in the file: unknown keys are refused with a suggestion."""

    model_config = ConfigDict(extra="forbid", defer_build=True)

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data):
        if isinstance(data, dict):
            for key in data:
                if key not in cls.model_fields:
                    raise PydanticCustomError("unknown_key", "unknown key", {
                        "key": key, "allowed": "\n".join(cls.model_fields)})
        return data


def _fail(message):
    return PydanticCustomError("message", "{message}", {"message": message})


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _num(**constraints):
    return Annotated[float, Strict(), Field(allow_inf_nan=False, **constraints)]


_Num = _num()
_Int = Annotated[int, Strict()]
_Bool = Annotated[bool, Strict()]
_Str = Annotated[str, Strict()]


def _choice(loc, v, key, what, choices):
    """(path, message, at_key) for a tag value that selects nothing."""
    if not isinstance(v, str):
        return loc + (key,), f"expected a string naming the {what}, got {_got(v)}", False
    return loc + (key,), f"unknown {what} {v!r}{_suggest(v, choices)}", False


def _one_kind(loc, v, what, kinds):
    """(path, message, at_key) for a mapping that needs exactly one of the keys ``kinds``
    (a mesh's or texture's) and has none or several; None when it has exactly one."""
    if not isinstance(v, dict):
        return loc, f"expected a mapping (a {what}), got {_got(v)}", False
    found = [k for k in kinds if k in v]
    keys = f"{', '.join(repr(k) for k in kinds[:-1])} or {kinds[-1]!r}"
    if not found:
        for k in v:
            if difflib.get_close_matches(str(k), kinds, n=1, cutoff=0.6):
                return loc + (k,), f"unknown key {k!r}{_suggest(k, kinds)}", True
        return loc, f"a {what} needs one of the keys {keys}", False
    if len(found) > 1:
        return (loc + (found[1],), f"a {what} has one of {keys}, "
                f"not both {found[0]!r} and {found[1]!r}", True)
    return None


def _seq(n, element=_Num, scalar=False, what="numbers"):
    """A list of exactly n elements (a tuple after validation); with scalar=True a single
    number stands for n equal ones."""

    def check(v):
        if scalar and _is_number(v):
            return [v] * n
        if not isinstance(v, (list, tuple)):
            alt = "a number or " if scalar else ""
            raise _fail(f"expected {alt}a list of {n} {what}, got {_got(v)}")
        if len(v) != n:
            raise _fail(f"expected {n} {what}, got {len(v)}")
        return v

    return Annotated[tuple[(element,) * n], BeforeValidator(check)]


_Vec3 = _seq(3)
_Colour = _seq(3, _num(ge=0), scalar=True)
_Factors = _seq(3, scalar=True)
_Mat4 = _seq(4, _seq(4), what="rows of 4 numbers")


def _named_choice(what, choices):
    """A string that must be one of `choices` (a registry), with did-you-mean."""

    def check(v):
        if not isinstance(v, str):
            raise _fail(f"expected a {what} ({', '.join(choices)}), got {_got(v)}")
        if v not in choices:
            raise _fail(f"unknown {what} {v!r}{_suggest(v, list(choices))}")
        return v

    return Annotated[str, BeforeValidator(check)]


def _wrap_pair(v):
    if isinstance(v, str):
        return [v, v]
    if isinstance(v, (list, tuple)):
        if len(v) != 2:
            raise _fail(f"expected 2 wrap modes (s, t), got {len(v)}")
        return v
    raise _fail(f"expected a wrap mode ({', '.join(tx.WRAP_MODES)}) or a list of 2 (s, t), "
                f"got {_got(v)}")


_WrapMode = _named_choice("wrap mode", tx.WRAP_MODES)
_WrapModes = Annotated[tuple[_WrapMode, _WrapMode], BeforeValidator(_wrap_pair)]   # (s, t)
_Filter = _named_choice("texture filter", tx.FILTERS)


def _texel(v):
    """A texel or checker colour: 3 (RGB) or 4 (RGBA) numbers, or one grey level."""
    if _is_number(v):
        return [v] * 3
    if not isinstance(v, (list, tuple)):
        raise _fail(f"expected a number (grey) or a list of 3 (RGB) or 4 (RGBA) numbers, "
                    f"got {_got(v)}")
    if len(v) not in (3, 4):
        raise _fail(f"expected 3 (RGB) or 4 (RGBA) numbers, got {len(v)}")
    return v


_Texel = Annotated[tuple[_num(ge=0, le=1), ...], BeforeValidator(_texel)]


_TwoColours = _seq(2, _Texel, what="colours")


#: The pydantic type of each kind of field (`luxel.scene.fields.KINDS`) but "number" and
#: "count", which are typed by their range.
_KINDS = {"vector": _Vec3, "unit": _Vec3, "colour": _Colour, "triple": _seq(3, _num(ge=0)),
          "pair": _seq(2), "pair_or_number": _seq(2, scalar=True), "name": _Str,
          "wrap": _WrapModes, "filter": _Filter, "flag": _Bool, "colours2": _TwoColours}


def _fields_model(title, fields, type_name=None, type_optional=False, tag="type", ranges=True):
    """The model of a scene type's field table (`luxel.scene.fields`): a key per Field, in
    order, typed by its kind and (with ``ranges``) its range; after a ``tag`` key (``type``)
    when ``type_name`` is given (``type_optional``: it may be left out). Without ``ranges``
    the constructor checks them, in its own words."""
    model = {}
    if type_name is not None:
        model[tag] = (Literal[type_name], type_name if type_optional else ...)
    for f in fields.values():
        bounds = f.bounds if ranges else {}
        kind = (_num(**bounds) if f.kind == "number" else
                Annotated[int, Strict(), Field(**bounds)] if f.kind == "count" else
                _KINDS[f.kind])
        model[f.key] = (kind, ...) if f.required else (Optional[kind], None)
    return create_model(title, __base__=_Spec, **model)


def _tagged(members, kind, discriminate, explain):
    """A discriminated union; `discriminate(value)` returns a member's tag or None (which
    becomes a 'choice' error: `explain(loc, value)` says what the entry should be)."""
    CHOICE_ERRORS[kind] = explain
    union = Union[tuple(Annotated[m, Tag(_TAG + t)] for t, m in members.items())]

    def pick(v):
        t = discriminate(v)
        return None if t is None else _TAG + t

    return Annotated[union, Discriminator(pick, custom_error_type="choice:" + kind,
                                          custom_error_message="invalid choice")]


# --- cameras
_CAMERAS = {"perspective": (_fields_model("_Perspective", Camera.FIELDS, "perspective", True),
                            Camera),
            "orthographic": (_fields_model("_Orthographic", OrthographicCamera.FIELDS,
                                           "orthographic"), OrthographicCamera)}


def _camera_tag(v):
    if isinstance(v, dict):
        t = v.get("type", "perspective")
        return t if isinstance(t, str) and t in _CAMERAS else None
    return None


def _camera_choice(loc, v):
    if not isinstance(v, dict):
        return loc, f"expected a mapping (a camera), got {_got(v)}", False
    return _choice(loc, v.get("type"), "type", "camera type", list(_CAMERAS))


_CameraSpec = _tagged({t: s for t, (s, _) in _CAMERAS.items()}, "camera", _camera_tag,
                      _camera_choice)


# --- lights: a model per class of LIGHT_TYPES, from its FIELDS
_LIGHT_SPECS = {name: _fields_model(f"_{cls.__name__}Spec", cls.FIELDS, name)
                for name, cls in LIGHT_TYPES.items()}


def _light_tag(v):
    if isinstance(v, dict):
        t = v.get("type")
        return t if isinstance(t, str) and t in _LIGHT_SPECS else None
    return None


def _light_choice(loc, v):
    if not isinstance(v, dict):
        return loc, f"expected a mapping (a light), got {_got(v)}", False
    if "type" not in v:
        return loc, f"missing required key 'type' ({', '.join(_LIGHT_SPECS)})", False
    return _choice(loc, v["type"], "type", "light type", list(_LIGHT_SPECS))


_LightSpec = _tagged(_LIGHT_SPECS, "light", _light_tag, _light_choice)


# --- textures
_CheckerArgs = _fields_model("_CheckerArgs", tx.CHECKER_FIELDS)


def _checker_args(v):
    return {} if v is None else v            # `checker:` alone: all the defaults


class _FileTexture(_Spec):
    file: Annotated[str, Strict(), Field(min_length=1)]


class _CheckerTexture(_Spec):
    checker: Annotated[_CheckerArgs, BeforeValidator(_checker_args)]


def _non_empty(what):
    def check(v):
        if isinstance(v, list) and not v:
            raise _fail(f"expected {what}, got an empty list")
        return v

    return BeforeValidator(check)


class _InlineTexture(_Spec):
    pixels: Annotated[list[Annotated[list[_Texel], _non_empty("a row of texels")]],
                      _non_empty("rows of texels")]


_TEXTURE_KINDS = ("file", "checker", "pixels")


def _texture_tag(v):
    if not isinstance(v, dict):
        return None
    kinds = [k for k in _TEXTURE_KINDS if k in v]
    return kinds[0] if len(kinds) == 1 else None


def _texture_choice(loc, v):
    return _one_kind(loc, v, "texture", _TEXTURE_KINDS)


_TextureSpec = _tagged({"file": _FileTexture, "checker": _CheckerTexture,
                        "pixels": _InlineTexture}, "texture", _texture_tag, _texture_choice)


# --- materials
_MaterialSpec = _fields_model("_MaterialSpec", Material.FIELDS)


# --- meshes
#: A model per primitive, from its field table (primitives.FIELDS); the ranges are the
#: function's to check, so its message ("sphere: radius must be ...") names it.
_PRIMITIVES = {name: _fields_model(f"_{name.title()}Spec", primitives.FIELDS[name], name,
                                   tag="primitive", ranges=False)
               for name in primitives.__all__}


class _FileMesh(_Spec):
    file: Annotated[str, Strict(), Field(min_length=1)]
    weld: Optional[Annotated[bool, Strict()]] = None


MAX_VERTEX_INDEX = 2**31 - 1       # an inline face's vertex index (the kernels' int32)
_Face = _seq(3, Annotated[int, Strict(), Field(ge=0, le=MAX_VERTEX_INDEX)],
             what="vertex indices")


class _InlineMesh(_Spec):
    positions: list[_Vec3]
    faces: list[_Face]
    normals: Optional[list[_Vec3]] = None
    uvs: Optional[list[_seq(2)]] = None


_MESH_KINDS = ("primitive", "file", "positions")


def _mesh_tag(v):
    if not isinstance(v, dict):
        return None
    kinds = [k for k in _MESH_KINDS if k in v]
    if len(kinds) != 1:
        return None
    if kinds[0] == "primitive":
        p = v["primitive"]
        return "primitive:" + p if isinstance(p, str) and p in _PRIMITIVES else None
    return kinds[0]


def _mesh_choice(loc, v):
    return (_one_kind(loc, v, "mesh", _MESH_KINDS)
            or _choice(loc, v["primitive"], "primitive", "primitive", list(_PRIMITIVES)))


_MeshSpec = _tagged({**{"primitive:" + n: s for n, s in _PRIMITIVES.items()},
                     "file": _FileMesh, "positions": _InlineMesh}, "mesh", _mesh_tag,
                    _mesh_choice)


# --- transforms
def _axis(v):
    if isinstance(v, str):
        if v in ("x", "y", "z"):
            return [float(v == "x"), float(v == "y"), float(v == "z")]
        raise _fail(f"expected x, y, z or a list of 3 numbers, got {_got(v)}")
    return v


class _RotateArgs(_Spec):
    axis: Annotated[_Vec3, BeforeValidator(_axis)]
    degrees: _Num
    about: Optional[_Vec3] = None


class _ScaleArgs(_Spec):
    factors: _Factors
    about: Optional[_Vec3] = None


def _scale_args(v):
    return {"factors": v} if _is_number(v) or isinstance(v, list) else v


class _Translate(_Spec):
    translate: _Vec3


class _Scale(_Spec):
    scale: Annotated[_ScaleArgs, BeforeValidator(_scale_args)]


class _Rotate(_Spec):
    rotate: _RotateArgs


class _Matrix(_Spec):
    matrix: _Mat4


_TRANSFORMS = {"translate": _Translate, "scale": _Scale, "rotate": _Rotate, "matrix": _Matrix}


def _transform_tag(v):
    if isinstance(v, dict) and len(v) == 1:
        (k,) = v
        return k if k in _TRANSFORMS else None
    return None


def _transform_choice(loc, v):
    names = ", ".join(_TRANSFORMS)
    if not isinstance(v, dict):
        return loc, f"expected a mapping with one key ({names}), got {_got(v)}", False
    if not v:
        return loc, f"empty transform: expected one key ({names})", False
    for k in v:
        if k not in _TRANSFORMS:
            return loc + (k,), f"unknown transform {k!r}{_suggest(k, list(_TRANSFORMS))}", True
    first, second = list(v)[:2]
    return (loc + (second,), f"one transform per list entry: this entry has both "
            f"{first!r} and {second!r}", True)


_TransformSpec = _tagged(_TRANSFORMS, "transform", _transform_tag, _transform_choice)


# --- nodes and the document
class _NodeSpec(_Spec):
    name: Optional[_Str] = None
    mesh: Optional[_Str] = None
    material: Optional[_Str] = None
    instance: Optional[_Str] = None
    transforms: Optional[list[_TransformSpec]] = None
    children: Optional[list["_NodeSpec"]] = None


_NodeSpec.model_rebuild()


class _SceneSpec(_Spec):
    camera: Optional[_CameraSpec] = None
    cameras: Optional[dict[str, _CameraSpec]] = None
    ambient: Optional[_Colour] = None
    background: Optional[_Colour] = None
    lights: Optional[list[_LightSpec]] = None
    textures: Optional[dict[str, _TextureSpec]] = None
    materials: Optional[dict[str, _MaterialSpec]] = None
    meshes: Optional[dict[str, _MeshSpec]] = None
    nodes: Optional[list[_NodeSpec]] = None
    animation: Optional[object] = None    # checked by luxel.animation.read_animation

