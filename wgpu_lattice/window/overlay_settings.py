"""The overlay's settings panel: every setting of the scene shown (its field's keys, the scene
schema's camera and effects, the quality knobs), a row each, its label in a column of its own (never
cut) and its widget; an edit, checked as a scene file's value would be, rebuilds the renderer as a
switch does; a button saves the scene as shown as a scene file."""

from __future__ import annotations

from ..scene import model as scene_mod
from ..scene import quality as quality_mod
from ..scene.rules import Choice, Number, SceneError
from .overlay_layout import Rect

SECTIONS = ("geometry", "camera", "effects")  # the scene tables the settings panel edits, then the knobs


def settings_rules(scene) -> list[tuple[str, str, object]]:
    """(table, key, rule) of every setting the settings panel offers `scene`: the keys of its
    field (a field file's own parameters among them), the scene schema's camera and effects, then
    the quality knobs. A path is not a setting."""
    geometry = [("geometry", key, rule) for key, (rule, _) in scene_mod.geometry_keys(scene).items() if rule is not str]
    rows = [(table, key, rule) for table in SECTIONS[1:] for key, (rule, _) in scene_mod.SCHEMA[table].items()]
    return geometry + rows + [("quality", key, rule) for key, rule in quality_mod.KNOBS.items()]


def edited(scene, table: str, key: str, value):
    """`scene` with one setting changed, checked as a scene file's value would be (SceneError)."""
    data = {name: dict(getattr(scene, name)) for name in ("geometry", "camera", "view", "marcher", "effects")}
    overrides = dict(scene.quality_overrides)
    if table == "quality":
        overrides[key] = value
    else:
        data[table][key] = value
    data["quality"] = {"preset": scene.quality["preset"], **overrides}
    return scene_mod.from_dict({"description": scene.description, **data}, scene.name)


def settings_panel(overlay, window, rect: Rect) -> None:
    """The scene's settings in `rect`, a row each (its label, its widget), scrolling; then the save."""
    imgui = overlay.imgui
    scene = window.renderer.scene
    imgui.set_next_window_bg_alpha(0.85)
    _, overlay.settings = overlay.begin_in("scene settings##settings", rect, closable=True)
    lines = []
    if imgui.begin_table("settings", 2, imgui.TableFlags_.sizing_fixed_fit):
        imgui.table_setup_column("setting", imgui.TableColumnFlags_.width_fixed)
        imgui.table_setup_column("value", imgui.TableColumnFlags_.width_stretch)
        settings_rows(overlay, window, scene, lines)
        imgui.end_table()
    imgui.separator_text("save")
    imgui.set_next_item_width(-1.0)
    overlay.save_path = imgui.input_text("##file", overlay.save_path or f"{scene.name}-edited.toml")[1]
    if imgui.button("save as scene file"):
        overlay.saved = window.save_scene(overlay.save_path)
    if overlay.saved:
        imgui.text_wrapped(overlay.saved)
    imgui.end()
    overlay.lines["settings"] = lines


def row(overlay, label: str) -> None:
    """A settings row begun: its label, then the value's cell, the widget as wide as it."""
    imgui = overlay.imgui
    imgui.table_next_row()
    imgui.table_next_column()
    overlay.label(label)
    imgui.table_next_column()
    imgui.set_next_item_width(-1.0)


def settings_rows(overlay, window, scene, lines: list[str]) -> None:
    imgui = overlay.imgui
    presets = list(quality_mod.PRESETS)
    row(overlay, "quality")
    changed, i = imgui.combo("##quality", presets.index(scene.quality["preset"]), presets)
    if changed:
        window.switch(quality=presets[i])
    lines.append(f"quality: {scene.quality['preset']}")
    table_shown = None
    for table, key, rule in settings_rules(scene):
        if table != table_shown:
            imgui.table_next_row()
            imgui.table_next_column()
            imgui.text_disabled(table)
            table_shown = table
        value = (scene.quality if table == "quality" else getattr(scene, table))[key]
        row(overlay, key)
        new, done = widget(overlay.imgui, f"##{table}.{key}", rule, value)
        lines.append(f"{table}.{key}: {value}")
        if done and new != value:
            try:
                window.switch(scene=edited(scene, table, key, new))
            except SceneError as err:
                window.report(str(err), error=True)


def widget(imgui, label: str, rule, value):
    """One setting's widget; returns (its value, whether an edit was finished this frame).
    A slider's edit finishes when it is let go, so dragging it does not rebuild each frame."""
    if rule is bool:
        changed, value = imgui.checkbox(label, bool(value))
        return value, changed
    if isinstance(rule, Choice):
        options = list(rule.options)
        changed, i = imgui.combo(label, options.index(value), options)
        return options[i], changed
    if isinstance(rule, Number) and rule.integer:
        high = min(int(rule.high), max(4 * int(value), 16))
        _, value = imgui.slider_int(label, int(value), int(rule.low), high)
    elif isinstance(rule, Number):
        low, high = rule.low, rule.high
        if high - low > 100:  # a wide range (z, max_dist): typed rather than slid
            _, value = imgui.input_float(label, float(value))
        else:
            _, value = imgui.slider_float(label, float(value), low, high, "%.4g")
    return value, imgui.is_item_deactivated_after_edit()
