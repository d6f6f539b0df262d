"""The window's overlay: Dear ImGui (imgui-bundle, through wgpu-py's wgpu.utils.imgui) drawn over
the blit, into the same target, in the same command encoder.

Panels: the status (fps and frame time, the GPU pass times where timing.trusted believes them,
scene, quality and render scale, time and pause, a time to type or scrub, a failed reload's file,
line and source line, a "compiling" notice and an unknown key's hint), the timeline (timeline_panel.py:
the scrub bar, the loop range, the seamless loop), the keys (H: the one key
table, keys.KEYS) and the scene's settings (its geometry, camera, effects and quality knobs, made
from the scene schema, each edit rebuilding the renderer as a switch does).

Each panel's text is kept in `lines` as the user reads it, for the tests. Captures never contain
the overlay: S and L read the Renderer's output texture, which the overlay does not touch.
"""

from __future__ import annotations

import time as clock
from pathlib import Path

from ..output import check_file
from ..scene import model as scene_mod
from ..scene import quality as quality_mod
from ..scene.limits import TIME_LIMIT, TimeError
from ..scene.rules import Choice, Number, SceneError
from .edits import shortest
from .keys import LISTED
from .timeline_panel import place, timeline_panel

HINT_S = 3.0  # how long the "H for help" hint stays after an unknown key
SECTIONS = ("geometry", "camera", "effects")  # the scene tables the settings panel edits, then the knobs
RED, AMBER = (1.0, 0.45, 0.4, 1.0), (1.0, 0.8, 0.3, 1.0)


def pass_times(title) -> str:
    """The GPU pass times to show from the window's title (title.Title): the recent frames'
    medians where this pipeline's timestamps passed the wall-clock check, else why not."""
    if title.timing is None:
        return "GPU times: checking..."
    source = title.timing[1]
    if source == "wall-clock":
        return "GPU times: no timestamp queries on this adapter"
    if source != "timestamp-query":
        return "GPU times untrusted on this adapter"
    medians = title.times.medians()
    return "GPU " + "  ".join(f"{name} {ms:.2f} ms" for name, ms in medians.items() if name != "frame")


def status_lines(window) -> list[str]:
    """The status panel's lines (the state of a LatticeWindow)."""
    scene, play, title = window.renderer.scene, window.playback, window.title
    governor = getattr(window, "governor", None)
    if governor is not None and hasattr(governor, "describe"):
        quality = governor.describe()
    else:
        quality = f"{scene.quality['preset']}, render scale {scene.quality['render_scale']:g}"
        if window.renderer.plan.fill:  # at this size
            quality += f", fill within {scene.quality['fill_contrast']:g}"
    frame = title.times.medians().get("frame")
    fps = f"{1000.0 / frame:.1f} fps, {frame:.1f} ms a frame" if frame else "fps: -"
    when = f"T = {play.time:.3f} s, paused" if play.paused else f"T = {play.time:.1f} s"
    speed = f", flight speed {play.speed:g}x" if play.speed != 1.0 else ""
    lines = [f"{scene.name} | {quality}", fps, pass_times(title), when + speed]
    if play.free is not None:  # the free camera (C): where it is, and how to leave it
        lines.append(play.free.describe())
    check = check_line(window.scenes.source, scene)
    return lines + ([check] if check else []) + work_lines(window)


def work_lines(window) -> list[str]:
    """Work under way and questions: a shot saving (capture.py), a quality step to confirm
    (quality_keys.py)."""
    return window.captures.status() + window.scenes.keys.lines()


def set_time(window, t: float) -> None:
    """The time typed or scrubbed into the T field; one past the scene times the renderer takes
    (limits.TIME_LIMIT) is set at the end of the range, and one that is not a number is refused,
    each with a line saying so. The field is float32: a time that float32 holds exactly is taken
    as its shortest decimal (2.04, not 2.0399999618530273; edits.shortest)."""
    t = shortest(t, window.playback.time)
    try:
        now = window.playback.set_time(t)
    except TimeError as err:
        window.report(f"{err}: T stays at {window.playback.time:g} s", error=True)
        return
    if now != t:
        window.report(f"T = {t:g} s is beyond +-{TIME_LIMIT:g} s: set to {now:g} s", error=True)
    window.changed()


def check_line(source, scene) -> str | None:
    """The last field check of the scene file `source` (check_file.summary), read again only
    when its result or its field file changes."""
    if isinstance(source, scene_mod.Scene) or not scene_mod.is_path(source):
        return None
    files = [check_file.result_path(source)]
    if scene.geometry["kind"] == "file":
        files.append(Path(scene.geometry["wgsl"]))
    try:
        stamp = tuple(f.stat().st_mtime_ns for f in files)
    except OSError:
        return None
    key = (str(source), stamp)
    if key not in _CHECKS:
        _CHECKS.clear()  # one scene's at a time
        _CHECKS[key] = check_file.summary(source, scene)
    return _CHECKS[key]


_CHECKS: dict = {}  # check_line's last answer, by scene file and the files' modification times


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


class Overlay:
    """The ImGui overlay of one canvas. `visible` hides it all (O); `help` and `settings` are its
    panels; hint() shows the unknown key's hint; `compiling` names what is being built."""

    def __init__(self, device, canvas, format: str):
        from imgui_bundle import imgui
        from wgpu.utils.imgui import ImguiRenderer

        self.imgui = imgui
        self.gui = ImguiRenderer(device, canvas, format)
        imgui.get_io().set_ini_filename(None)  # no imgui.ini left in the user's working folder
        self.canvas = canvas
        self.visible, self.help, self.settings = True, False, False
        self.hint_until = 0.0
        self.compiling: str | None = None
        self.compiling_laid_out: str | None = None
        self.save_path = ""
        self.saved = ""  # what the save button last did
        self.lines: dict[str, list[str]] = {}  # each panel's text as shown, for the tests

    def hint(self) -> None:
        self.hint_until = clock.monotonic() + HINT_S

    def typing(self) -> bool:
        """Whether ImGui has the keyboard (a text field is active): the window's keys wait."""
        return self.visible and self.gui.backend.io.want_text_input

    def encode(self, encoder, target, window) -> None:
        """Lay the panels out for this frame and add a render pass drawing them over `target`."""
        imgui = self.imgui
        imgui.set_current_context(self.gui.imgui_context)
        io = self.gui.backend.io
        context = self.canvas.get_wgpu_context()
        ratio = context.pixel_ratio
        io.display_size = context.logical_size
        io.display_framebuffer_scale = (ratio, ratio)
        # ImGui sizes a new panel on its first frame and shows it on the next: a "compiling" notice
        # has one frame to be seen, so it is laid out twice, the first time not drawn
        fresh = self.compiling is not None and self.compiling != self.compiling_laid_out
        self.compiling_laid_out = self.compiling
        for _ in range(2 if fresh else 1):
            imgui.new_frame()
            try:
                self.layout(window)
            finally:
                imgui.render()
        rpass = encoder.begin_render_pass(
            color_attachments=[{"view": target.create_view(), "load_op": "load", "store_op": "store"}]
        )
        self.gui.backend.render(imgui.get_draw_data(), rpass)
        rpass.end()

    def layout(self, window) -> None:
        self.lines = {}
        if self.compiling is not None:
            self.compiling_panel()
        if self.visible and window.renderer is not None:
            # the timeline first, behind the others where a small window makes them meet
            self.lines["timeline"] = timeline_panel(self.imgui, window, place(*self.canvas.get_logical_size()))
            self.status_panel(window)
            if self.help:
                self.help_panel(window)
            if self.settings:
                self.settings_panel(window)

    # --- the panels -----------------------------------------------------------------------

    def compiling_panel(self) -> None:
        imgui = self.imgui
        w, h = self.canvas.get_logical_size()
        imgui.set_next_window_pos((w / 2, h / 2), imgui.Cond_.always, (0.5, 0.5))
        flags = imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
        imgui.begin("compiling", None, flags)
        text = f"compiling {self.compiling}..."
        imgui.text_colored(AMBER, text)
        imgui.end()
        self.lines["compiling"] = [text]

    def status_panel(self, window) -> None:
        imgui = self.imgui
        imgui.set_next_window_pos((8, 8), imgui.Cond_.first_use_ever)
        imgui.set_next_window_bg_alpha(0.6)
        imgui.begin("wgpu-lattice", None, imgui.WindowFlags_.always_auto_resize)
        lines = status_lines(window)
        for line in lines:
            imgui.text(line)
        play = window.playback
        changed, t = imgui.drag_float("T (s)", play.time, 0.02, format="%.3f")
        if changed:  # drag to scrub, double-click (or Ctrl+click) to type a time
            set_time(window, t)
        if window.error is not None:
            for line in window.error.lines():
                imgui.text_colored(RED, line)
            lines += window.error.lines()
        if clock.monotonic() < self.hint_until:
            imgui.text_colored(AMBER, "unknown key: H for help")
            lines.append("unknown key: H for help")
        if imgui.button("keys (H)"):
            self.help = not self.help
        imgui.same_line()
        if imgui.button("settings"):
            self.settings = not self.settings
        imgui.same_line()
        imgui.text_disabled("O hides")
        imgui.end()
        self.lines["status"] = lines

    def help_panel(self, window) -> None:
        imgui = self.imgui
        w = self.canvas.get_logical_size()[0]
        imgui.set_next_window_pos((w - 8, 8), imgui.Cond_.first_use_ever, (1.0, 0.0))
        imgui.set_next_window_bg_alpha(0.75)
        opened, self.help = imgui.begin("keys", self.help, imgui.WindowFlags_.always_auto_resize)
        lines = []
        if imgui.begin_table("keys", 2):
            for key in LISTED:
                what = key.what.format(record_fps=f"{window.captures.fps:g}")
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text(key.label)
                imgui.table_next_column()
                imgui.text(what)
                lines.append(f"{key.label}: {what}")
            imgui.end_table()
        imgui.end()
        self.lines["help"] = lines

    def settings_panel(self, window) -> None:
        imgui = self.imgui
        scene = window.renderer.scene
        imgui.set_next_window_size((360, 420), imgui.Cond_.first_use_ever)
        _, self.settings = imgui.begin("scene settings", self.settings)
        presets = list(quality_mod.PRESETS)
        changed, i = imgui.combo("quality", presets.index(scene.quality["preset"]), presets)
        if changed:
            window.switch(quality=presets[i])
        table_shown = None
        for table, key, rule in settings_rules(scene):
            if table != table_shown:
                imgui.separator_text(table)
                table_shown = table
            value = (scene.quality if table == "quality" else getattr(scene, table))[key]
            new, done = self.widget(f"{key}##{table}", rule, value)
            if done and new != value:
                try:
                    window.switch(scene=edited(scene, table, key, new))
                except SceneError as err:
                    window.report(str(err), error=True)
        imgui.separator_text("save")
        self.save_path = imgui.input_text("file", self.save_path or f"{scene.name}-edited.toml")[1]
        if imgui.button("save as scene file"):
            self.saved = window.save_scene(self.save_path)
        if self.saved:
            imgui.text_wrapped(self.saved)
        imgui.end()

    def widget(self, label: str, rule, value):
        """One setting's widget; returns (its value, whether an edit was finished this frame).
        A slider's edit finishes when it is let go, so dragging it does not rebuild each frame."""
        imgui = self.imgui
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
