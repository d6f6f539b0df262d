"""Scenes are data: TOML files naming geometry, camera, view, marcher, effects and quality.

The built-in scenes ship in ``wgpu_lattice/scene/scenes/``; a user's file loads by path (see load
for which is which). Every value is checked against SCHEMA; a mistake is a ``SceneError`` naming
the key, what was given and what is allowed, and in a file the key's line and column, with that
line (places.py, errors.located); a --set value (settings.py) is checked as the file's are. A
loaded Scene's tables are read-only (Table): a changed scene is made with with_quality, with_knobs
or dataclasses.replace.

A scene file may also hold a view (writer.py writes one for the window's S): a top-level `time`
(the scene time it was taken at; `render`'s default --time), a [pose] table (camera.Pose:
`flight`, the camera's place on its path at that time, or `x`, `y` and `z`, the free camera's
place, and `yaw` and `pitch` in radians) and
`accumulate`, the jittered frames averaged into each picture (what a paused window had added up:
Renderer.frames renders that many a picture). A scene with a pose is rendered from it unless a
pose is given (camera.view_at).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import stat
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from . import effects as effects_model
from . import field_text, places
from . import fields as fields_model
from . import quality as quality_model
from . import settings as scene_settings
from .limits import ACCUMULATE_LIMIT, POSE_XY_LIMIT, POSE_Z_LIMIT, TIME_LIMIT
from .rules import Choice, Number, SceneError, check, closest, key_error, shown

# Fixed by the seed, shared with the camera (which reduces its phase in float64) and the shader.
DRIFT_Z = 0.045  # the colour's z weight: colour phase = dot(p, (0.11, 0.07, 0.045)) + 0.1 T

# The codes the shaders switch on (the render layer declares them to the WGSL: render/constants.py).
CODES = {
    "view": {"shaded": 0, "sdf-slice": 1, "normals": 2, "step-cost": 3},
    "marcher": {"sphere-trace": 0, "fixed-step": 1},
    "normals": {"tetrahedral": 0, "central": 1, "analytic": 2},
    "antialias": {"off": 0, "adaptive": 1, "full": 2},
}

# section -> key -> (rule, default)
SCHEMA: dict[str, dict[str, tuple[object, object]]] = {
    "geometry": {
        "kind": (Choice(fields_model.kinds()), "lattice"),  # the distance field (fields.py)
        **fields_model.schema(),  # each field's own keys
    },
    "camera": {
        "speed": (Number(-100.0, 100.0), 1.0),  # units of z per second
        "fov": (Number(10.0, 150.0), 60.0),  # vertical field of view, degrees
        "z": (Number(-1e12, 1e12), 0.0),  # z at T = 0
    },
    "view": {
        "mode": (Choice(tuple(CODES["view"])), "shaded"),
        "slice_z": (Number(-1e12, 1e12), 0.5),  # z of the SDF-slice plane, world units
        "slice_scale": (Number(0.01, 1000.0), 1.0),  # half-height of the slice view, world units
        "cost_scale": (Number(0, 100000, integer=True), 0),  # steps at full brightness; 0: max_steps
    },
    "marcher": {
        "kind": (Choice(tuple(CODES["marcher"])), "sphere-trace"),
        "fixed_step": (Number(1e-4, 10.0), 0.02),
    },
    "effects": {
        **effects_model.schema(),  # each effect's switch and settings (effects.py)
        "tone_map": (bool, True),  # extended Reinhard to the display, in place of a clamp
        "white_point": (Number(1.0, 1000.0), 4.0),  # the HDR value that maps to white
    },
    "quality": {
        "preset": (Choice(tuple(quality_model.PRESETS)), quality_model.DEFAULT),
    },  # and any knob of quality.KNOBS, over the preset
}
# Keys that moved, and where to.
MOVED = {"marcher.safe_step": "quality.safe_step", "quality.precision": "quality.epsilon (in pixel footprints)"}
TOP_LEVEL = {
    "description": (str, ""),
    "time": (Number(-TIME_LIMIT, TIME_LIMIT), None),
    "accumulate": (Number(1, ACCUMULATE_LIMIT, integer=True), None),
}
# The view a file may hold (camera.Pose): flight time along the camera path at `time`, or the free
# camera's place (x, y, z), and yaw and pitch in radians.
POSE = {
    "flight": Number(-TIME_LIMIT, TIME_LIMIT),
    "x": Number(-POSE_XY_LIMIT, POSE_XY_LIMIT),
    "y": Number(-POSE_XY_LIMIT, POSE_XY_LIMIT),
    "z": Number(-POSE_Z_LIMIT, POSE_Z_LIMIT),
    "yaw": Number(-2.0 * math.pi, 2.0 * math.pi),
    "pitch": Number(-math.pi / 2.0, math.pi / 2.0),
}


class Table(dict):
    """A read-only dict: a Scene's table. It pickles, compares and converts to JSON as a dict
    does; setting, deleting or updating a key is a TypeError."""

    def _read_only(self, *_args, **_kwargs):
        raise TypeError("a Scene's tables are read-only: use with_quality, with_knobs or dataclasses.replace")

    __setitem__ = __delitem__ = __ior__ = update = pop = popitem = clear = setdefault = _read_only

    def __reduce__(self):
        return Table, (dict(self),)

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self


TABLES = ("geometry", "camera", "view", "marcher", "effects", "quality", "quality_overrides")


@dataclass(frozen=True)
class Scene:
    """A scene: what to draw and how well, as checked data (a frozen dataclass of read-only tables).

    Its tables are those of a scene file (README's "Scenes" lists every key): `geometry` (the
    lattice or a sphere, the twist, the frames' sizes), `camera` (speed, fov, z at T = 0), `view`
    (shaded or a debug view), `marcher`, `effects` (lighting, colour, fog, bloom, vignette) and
    `quality` (a preset and its knobs, scene/quality.py). Make one from a built-in scene or a file
    with load_scene, or in Python with Scene.from_dict, whose table is a scene file's as a dict
    (Scene.from_wgsl: with a distance field of your own, given as WGSL text);
    change one with with_quality (a preset) and with_knobs (single quality knobs), each a new Scene:

    >>> from wgpu_lattice import Scene, load_scene
    >>> load_scene("lattice").with_quality("low").quality["preset"]
    'low'
    >>> mine = Scene.from_dict({"geometry": {"twist": 0.5}, "effects": {"bloom": False}}, name="calm")
    >>> mine.geometry["twist"], mine.post_effects
    (0.5, ('vignette',))
    >>> mine.with_knobs(samples=4).quality["samples"]
    4

    A Renderer takes a Scene wherever it takes a scene's name (Renderer(mine, size=(640, 360))).
    A wrong key or value is a SceneError that names it and what is allowed.
    """

    name: str
    description: str
    geometry: dict = field(repr=False)
    camera: dict = field(repr=False)
    view: dict = field(repr=False)
    marcher: dict = field(repr=False)
    effects: dict = field(repr=False)
    quality: dict = field(repr=False)
    quality_overrides: dict = field(default_factory=dict, repr=False)  # keys the file set itself
    time: float | None = None  # the scene time of the view the file holds (render's default --time)
    pose: dict | None = field(default=None, repr=False)  # the view's camera: flight, yaw, pitch (camera.Pose)
    accumulate: int | None = None  # jittered frames averaged into each picture (a paused window's; None: 1)

    def __post_init__(self):
        for name in TABLES:  # frozen: the read-only copies replace the given tables
            object.__setattr__(self, name, Table(getattr(self, name)))
        if self.pose is not None:
            object.__setattr__(self, "pose", Table(self.pose))
        quality_model.check_together(self.quality)

    @property
    def post_effects(self) -> tuple[str, ...]:
        """Effects of the post pass that are on; none means no post pass is dispatched."""
        if self.view["mode"] != "shaded":
            return ()
        return tuple(e for e in effects_model.of_stage("post") if self.effects[e])

    @property
    def march_effects(self) -> tuple[str, ...]:
        """Effects of the march/shade pass that are on (none in the debug views)."""
        if self.view["mode"] != "shaded":
            return ()
        return tuple(e for e in effects_model.of_stage("march") if self.effects[e])

    @classmethod
    def from_dict(cls, data: dict, name: str = "custom") -> Scene:
        """A scene from the tables of a scene file as a dict (what tomllib.loads gives of one),
        checked, with every key left out at its default; `name` is what reports and file names
        call it. A wrong key or value is a SceneError naming it. A field file it names
        ([geometry] wgsl) is found in the working folder, or give its whole path."""
        return from_dict(data, name)

    @classmethod
    def from_wgsl(cls, text: str, lipschitz: float = 1.0, *, name: str = "custom", **data) -> Scene:
        """A scene of your own field given as WGSL text, which defines
        fn sdf(p: vec3f, time: f32) -> f32 (docs/fields.md), bound by `lipschitz`; `data` is the
        rest of a scene file's tables, as from_dict takes them (effects={"bloom": False}). The
        text is kept as a field file in a cache folder (scene/field_text.py), so a Renderer, the
        probes, the tools and a render on Dask take it as any field file; its errors name it
        "<wgsl string>", at the line and column of the text:

        >>> from wgpu_lattice import Scene
        >>> ball = Scene.from_wgsl("fn sdf(p: vec3f, time: f32) -> f32 { return length(p - vec3f(0, 0, 3)) - 1.0; }")
        >>> ball.geometry["kind"], ball.geometry["lipschitz"]
        ('file', 1.0)
        """
        if not isinstance(text, str):
            raise SceneError(f"{name}: the field's WGSL is text (a str), not {type(text).__name__}")
        geometry = data.pop("geometry", {})
        if not isinstance(geometry, dict) or "wgsl" in geometry:
            raise SceneError(f"{name}: from_wgsl's field is its text: give no geometry.wgsl")
        try:
            path = field_text.store(text)
        except OSError as err:
            raise SceneError(f"{name}: cannot keep the field's WGSL as a file: {err}") from None
        geometry = {**geometry, "wgsl": str(path), "lipschitz": lipschitz}
        return from_dict({**data, "geometry": geometry}, name)

    def with_quality(self, preset: str) -> Scene:
        """The scene at another quality preset; knobs the scene file set itself still apply."""
        preset = quality_model.check_preset(preset)
        quality = {"preset": preset, **quality_model.PRESETS[preset], **self.quality_overrides}
        return dataclasses.replace(self, quality=quality)

    def with_knobs(self, **knobs) -> Scene:
        """The scene with some quality knobs set (checked); they win over any preset chosen later."""
        values = {name: quality_model.check_knob(name, value) for name, value in knobs.items()}
        overrides = {**self.quality_overrides, **values}
        return dataclasses.replace(self, quality={**self.quality, **values}, quality_overrides=overrides)

    def tracing(self, height: int) -> dict[str, float]:
        """The hit test, the normals' step and the pixel footprint of rays through an image
        `height` pixels tall, as Frame uniforms (quality.tracing)."""
        return quality_model.tracing(self.quality, self.camera["fov"], height)


def from_dict(data: dict, name: str, base: Path | None = None) -> Scene:
    """Validate a parsed TOML table and fill in the defaults; a field file it names is found in
    `base` (the scene file's folder; the working folder where None)."""
    if not isinstance(name, str):
        raise SceneError(f"a scene's name is text (a str), not {name!r}")
    if not isinstance(data, dict):
        raise SceneError(f"{name}: a scene is a dict of a scene file's tables, not {type(data).__name__}")
    for key in data:
        if not isinstance(key, str):
            raise SceneError(f"{name}: a scene's keys are names (str), not {key!r}")
        if key not in SCHEMA and key not in TOP_LEVEL and key != "pose":
            raise key_error(name, key, f"unknown key {key!r}{closest(key, [*TOP_LEVEL, *SCHEMA, 'pose'])}")
    description = check("description", data.get("description", ""), str)
    time = check("time", data["time"], TOP_LEVEL["time"][0]) if "time" in data else None
    pose = _pose(data["pose"], time, name) if "pose" in data else None
    accumulate = check("accumulate", data["accumulate"], TOP_LEVEL["accumulate"][0]) if "accumulate" in data else None
    sections = {}
    for section, keys in SCHEMA.items():
        given = data.get(section, {})
        if not isinstance(given, dict):
            raise SceneError(f"{section} = {shown(given)}: expected a table [{section}]", key=section)
        if section == "geometry":
            keys = {**keys, **_own_params(given, name, base)}
        allowed = list(keys) + (list(quality_model.KNOBS) if section == "quality" else [])
        for key in given:
            if f"{section}.{key}" in MOVED:
                raise key_error(name, f"{section}.{key}", f"{section}.{key} is now {MOVED[f'{section}.{key}']}")
            if key not in allowed:
                raise key_error(name, f"{section}.{key}", f"unknown key {section}.{key!r}{closest(key, allowed)}")
        values = {
            key: check(f"{section}.{key}", given.get(key, default), rule) for key, (rule, default) in keys.items()
        }
        sections[section] = values
    quality = data.get("quality", {})
    overrides = {key: quality_model.check_knob(key, quality[key]) for key in quality_model.KNOBS if key in quality}
    preset = sections["quality"]["preset"]
    sections["quality"] = {"preset": preset, **quality_model.PRESETS[preset], **overrides}
    sections["geometry"] = _field_file(sections["geometry"], data.get("geometry", {}), name, base)
    return Scene(
        name=name, description=description, quality_overrides=overrides, time=time, pose=pose, accumulate=accumulate,
        **sections,
    )  # fmt: skip


def _field_file(geometry: dict, given: dict, name: str, base: Path | None) -> dict:
    """[geometry] with its field file, if it names one, as a kind of its own and a whole path
    (beside the scene file); a SceneError where kind is "file" with no file, the kind is another
    field's, or the file does not exist."""
    wgsl, file = geometry["wgsl"], fields_model.FILE
    if not wgsl:
        if geometry["kind"] == file:
            raise SceneError(f"{name}: geometry.kind = 'file' needs geometry.wgsl, the field's WGSL file")
        return geometry
    if given.get("kind", file) != file:
        kind = given["kind"]
        raise SceneError(f"{name}: geometry.wgsl names a field file: its kind is 'file' (or none), not {kind!r}")
    return {**geometry, "kind": file, "wgsl": str(_field_path(wgsl, name, base))}


def _field_path(wgsl: str, name: str, base: Path | None) -> Path:
    """The whole path of a field file [geometry] wgsl names (beside the scene file)."""
    path = Path(wgsl).expanduser()
    path = path if path.is_absolute() else (base or Path.cwd()) / path
    if not path.is_file():
        raise SceneError(f"{name}: geometry.wgsl = {wgsl!r}: no such file ({path})")
    return path.resolve()


def geometry_keys(scene: Scene) -> dict:
    """The [geometry] keys of the field `scene` traces: key -> (rule, default): a built-in
    field's `kind` and its own keys, or a field file's path, bound and reach and the parameters
    it declares."""
    g = scene.geometry
    if g["kind"] != fields_model.FILE:
        return {"kind": SCHEMA["geometry"]["kind"], **fields_model.BY_NAME[g["kind"]].params}
    return {**fields_model.FILE_PARAMS, **_own_params(g, scene.name, None)}


def _own_params(given: dict, name: str, base: Path | None) -> dict:
    """The [geometry] keys of the field file `given` names, if any: its own parameters
    (fields.file_params); a SceneError where one has the name of a key [geometry] has already."""
    wgsl = given.get("wgsl")
    if not isinstance(wgsl, str) or not wgsl:
        return {}
    try:
        text = _field_path(wgsl, name, base).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError):
        return {}  # the render names what is wrong with the file (render/field_file.py)
    params = fields_model.file_params(text)
    for key in params:
        if key in SCHEMA["geometry"]:
            raise SceneError(f"{name}: {wgsl}: override {key} has the name of a [geometry] key: rename it")
    return params


def _pose(given, time: float | None, name: str) -> dict:
    """The [pose] table, checked: yaw and pitch default to 0; a flight needs the time it was at."""
    if not isinstance(given, dict):
        raise SceneError(f"pose = {shown(given)}: expected a table [pose]", key="pose")
    for key in given:
        if key not in POSE:
            raise key_error(name, f"pose.{key}", f"unknown key pose.{key!r}{closest(key, POSE)}")
    if "flight" in given and time is None:
        why = "pose.flight is the camera's place at the view's time: give a top-level time too"
        raise key_error(name, "pose.flight", why)
    place = [key for key in "xyz" if key in given]
    if place and "z" not in given:
        why = f"pose.{place[0]} is the free camera's place: give pose.z too (x and y default to 0)"
        raise key_error(name, f"pose.{place[0]}", why)
    if place and "flight" in given:
        raise key_error(name, "pose.z", "pose.flight and pose.z are two places for the camera: give one")
    turn = {key: check(f"pose.{key}", given.get(key, 0.0), POSE[key]) for key in ("yaw", "pitch")}
    if "flight" in given:
        return {"flight": check("pose.flight", given["flight"], POSE["flight"]), **turn}
    if place:
        return {**{key: check(f"pose.{key}", given.get(key, 0.0), POSE[key]) for key in "xyz"}, **turn}
    return turn


def builtin_dir():
    return resources.files(__package__) / "scenes"


def builtin_names() -> list[str]:
    return sorted(p.name[:-5] for p in builtin_dir().iterdir() if p.name.endswith(".toml"))


def figure_number(description: str) -> int:
    """The seed's figure number a built-in scene's description names ("Figure 7: ...")."""
    found = re.search(r"Figure (\d+)", description)
    if not found:
        raise ValueError(f"scene description names no figure: {description!r}")
    return int(found.group(1))


def in_figure_order() -> list[tuple[int, str]]:
    """(figure number, name) of each built-in scene, in the seed's order: the gallery's tiles and
    the window's keys 1-9."""
    return sorted((figure_number(load(name).description), name) for name in builtin_names())


MAX_FILE_BYTES = 1 << 20  # a scene file is a few hundred bytes; anything past 1 MiB is not one


def _read(path: Path) -> str:
    """A scene file's text: a regular file of at most MAX_FILE_BYTES, refused before it is opened
    otherwise (a device such as /dev/zero never ends, and opening a FIFO waits for a writer)."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise SceneError(f"scene file {path} not found") from None
    except OSError as err:
        raise SceneError(f"cannot read scene file {path}: {err.strerror or err}") from None
    if stat.S_ISDIR(info.st_mode):
        raise SceneError(f"scene {path} is a folder, not a .toml file")
    if not stat.S_ISREG(info.st_mode):
        raise SceneError(f"scene {path} is not a regular file (a device, FIFO or socket), so not a .toml file")
    if info.st_size > MAX_FILE_BYTES:
        raise SceneError(f"scene file {path} is {info.st_size:,} bytes; a scene file is at most {MAX_FILE_BYTES:,}")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:  # it grew since
            raise SceneError(f"scene file {path} is over {MAX_FILE_BYTES:,} bytes")
    except OSError as err:
        raise SceneError(f"cannot read scene file {path}: {err.strerror or err}") from None
    try:
        return data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is read past
    except UnicodeDecodeError as err:
        raise SceneError(
            f"scene file {path} is not UTF-8 text (byte {err.start}: {data[err.start : err.start + 1]!r}); "
            "TOML files are UTF-8"
        ) from None


def is_path(scene: str | Path) -> bool:
    """Whether a scene's name is a file's path: a Path, or text that holds a slash or ends in
    .toml. Any other text names a built-in scene, whatever lies in the working folder."""
    if isinstance(scene, os.PathLike):
        return True
    return scene.endswith(".toml") or any(sep in scene for sep in {"/", os.sep, os.altsep} - {None})


def source_file(scene: str | Path) -> Path:
    """The file a scene's name refers to (load's rule): the user's file, or the built-in's own."""
    return Path(scene) if is_path(scene) else Path(str(builtin_dir() / f"{scene}.toml"))


def load(scene: Scene | str | Path, settings=()) -> Scene:
    """A built-in scene by name, or a scene file by path; a Scene is returned as it is.

    A bare name ("lattice") is a built-in scene, even where a file or folder of that name lies in
    the working folder; a path is a file: a Path, or text with a slash or ending in .toml
    ("./lattice", "my.toml"). A bare name that is no built-in scene but is a file here is refused
    with the path that would load it ("./name"). `settings` (scene/settings.py: the command line's
    --set; a Settled brings its own) are set over the file's values and checked with them. An
    error in the file names its file:line:column and shows the line (errors.located)."""
    if isinstance(scene, Scene):
        return scene
    if not isinstance(scene, (str, os.PathLike)):
        raise SceneError(f"a scene is a built-in scene's name, a .toml path or a Scene, not {scene!r}")
    settings = (*getattr(scene, "settings", ()), *settings)
    text_name = os.fspath(scene) if isinstance(scene, os.PathLike) else str(scene)
    if "\0" in str(text_name):
        raise SceneError(f"scene {text_name!r}: a name or path holds no NUL character")
    if not text_name.strip():
        raise SceneError(
            f"the scene name is empty: give a built-in scene ({', '.join(builtin_names())}) or a .toml file"
        )
    if is_path(scene if isinstance(scene, os.PathLike) else text_name):
        path = Path(text_name)
        text, name, base, file = _read(path), path.stem, path.parent, text_name
    else:
        entry = builtin_dir() / f"{text_name}.toml"
        if not entry.is_file():
            names = builtin_names()
            local = f"; for the file {text_name} here, give ./{text_name}" if os.path.lexists(text_name) else ""
            raise SceneError(f"unknown scene {text_name!r}{closest(text_name, names)}{local}")
        text, name, base, file = entry.read_text(encoding="utf-8"), text_name, None, str(entry)
    data = _parsed(text, name, file)
    try:
        return from_dict(scene_settings.merged(data, settings), name, base)
    except SceneError as err:
        raise _placed(err, file, text, settings) from None


def _parsed(text: str, name: str, file: str) -> dict:
    """A scene file's text as TOML's tables; a syntax error at its place in `file`."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        message, place = places.syntax_place(file, text, str(err))
        raise SceneError(f"{'' if place else f'{name}: '}TOML syntax error: {message}", place) from None
    except RecursionError:
        raise SceneError(f"{name}: arrays or tables nested too deeply for the TOML parser") from None


def _placed(err: SceneError, file: str, text: str, settings) -> SceneError:
    """A SceneError about a key, named at the --set that gave it or at its place in the file."""
    if (by_setting := scene_settings.placed(err, settings)) is not None:
        return by_setting
    place = places.key_place(file, text, err.key, err.value) if err.key else None
    if place is None:
        return err
    return SceneError(err.detail, place, key=err.key, value=err.value, detail=err.detail)
