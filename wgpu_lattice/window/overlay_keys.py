"""The overlay's keys panel (H): its rows, each a key and what it does, beside each other where the
panel is wide enough, else each key above its description. `label` draws a key's label (the
overlay's, which notes a label cut by its cell)."""

from __future__ import annotations


def table(imgui, rows, label) -> None:
    """The rows as a table: the keys, and beside them what they do, wrapped."""
    if imgui.begin_table("keys", 2, imgui.TableFlags_.sizing_fixed_fit):
        imgui.table_setup_column("key", imgui.TableColumnFlags_.width_fixed)
        imgui.table_setup_column("what", imgui.TableColumnFlags_.width_stretch)
        for key, what in rows:
            imgui.table_next_row()
            imgui.table_next_column()
            label(key)
            imgui.table_next_column()
            imgui.text_wrapped(what)
        imgui.end_table()


def stacked(imgui, rows, label) -> None:
    """The rows in a narrow panel: each key, and under it, indented, what it does."""
    for key, what in rows:
        label(key)
        imgui.indent()
        imgui.text_wrapped(what)
        imgui.unindent()
