"""Python's help: help(wgpu_lattice), help(Renderer) and Scene explain themselves, and their
examples run as written (doctest), pixels and all."""

import doctest
import pydoc

import pytest

import wgpu_lattice
from wgpu_lattice.render.renderer import Renderer
from wgpu_lattice.scene.model import Scene


@pytest.mark.parametrize("obj", [wgpu_lattice, Renderer, Scene], ids=["package", "Renderer", "Scene"])
def test_the_examples_in_the_docstrings_run(obj):
    finder = doctest.DocTestFinder(recurse=False)
    (test,) = finder.find(obj, obj.__name__, globs={})
    assert len(test.examples) >= 3  # an example, not a line
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


def test_help_shows_what_each_one_is():
    package = pydoc.render_doc(wgpu_lattice, renderer=pydoc.plaintext)
    assert "infinite lattice of wireframe cube frames" in package and "Renderer(scene, size=" in package
    assert "lazy" not in package.lower()
    renderer = pydoc.render_doc(wgpu_lattice.Renderer, renderer=pydoc.plaintext)
    assert "see the module docstring" not in renderer and "renderer.read(frame)" in renderer
    scene = pydoc.render_doc(wgpu_lattice.Scene, renderer=pydoc.plaintext)
    assert "Scene.from_dict(" in scene and "with_quality" in scene


def test_a_scene_made_in_python_is_checked_like_a_file():
    mine = wgpu_lattice.Scene.from_dict({"camera": {"fov": 90.0}})
    assert mine.name == "custom" and mine.camera["fov"] == 90.0
    assert mine.geometry == wgpu_lattice.load_scene("lattice").geometry  # the rest at its defaults
    with pytest.raises(wgpu_lattice.SceneError, match=r"unknown key camera.'fovv'.*fov"):
        wgpu_lattice.Scene.from_dict({"camera": {"fovv": 90.0}})
