"""Hashes of a fixed set of renders, to hold a refactoring to "the same pixels, bit for bit".

    python -m harness.render_hashes > before.json      # before the change
    python -m harness.render_hashes --compare before.json

The set: every built-in scene at two sizes and two times, the lattice at every preset, the
shaded scenes at 320x180 (the fill pass's size: from 180 rows up `medium` traces a quarter of
the rays and fills or refines the rest), a frame accumulated from four jittered ones, and the
probes (sdf and march). Each entry
is the SHA-256 of the image's bytes (or the probe's arrays) and the march statistics' mean steps.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys

import numpy as np

SIZES = ((160, 90), (96, 54))
TIMES = (2.0, 37.5)


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def hashes() -> dict[str, str]:
    from wgpu_lattice import Renderer
    from wgpu_lattice.render import probes
    from wgpu_lattice.scene import quality
    from wgpu_lattice.scene.model import builtin_names, load

    out = {}
    for name in builtin_names():
        for size in SIZES:
            renderer = Renderer(name, size=size)
            for t in TIMES:
                renderer.render(t)
                out[f"{name} {size[0]}x{size[1]} T={t:g}"] = _digest(renderer.read())
    for preset in quality.PRESETS:
        for name in ("lattice", "lattice-lambert"):
            renderer = Renderer(load(name).with_quality(preset), size=(160, 90))
            renderer.render(2.0)
            out[f"{name} {preset} 160x90"] = _digest(renderer.read())
    for name in ("lattice", "lattice-ggx", "lattice-lambert", "lattice-ggx-sss"):
        renderer = Renderer(name, size=(320, 180))
        renderer.render(2.0)
        out[f"{name} 320x180 fill"] = _digest(renderer.read())
    renderer = Renderer("lattice", size=(160, 90))
    for k in range(4):
        renderer.render(2.0, accumulate=k, readback=k == 3)
    out["lattice accumulate 4"] = _digest(renderer.read())
    renderer = Renderer("lattice", size=(160, 90))
    renderer.render(2.0)
    s = renderer.stats()
    out["lattice stats"] = f"{s.mean:.6f}"
    rng = np.random.default_rng(7)
    points = rng.uniform(-2.0, 2.0, size=(256, 3))
    out["probe sdf"] = _digest(probes.sdf(points, time=1.0))
    dirs = rng.normal(size=(256, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    r = probes.march(np.zeros((256, 3)), dirs, time=1.0)
    out["probe march"] = _digest(r.t, r.steps)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--compare", help="a JSON of earlier hashes: print the entries that differ")
    args = parser.parse_args(argv)
    now = hashes()
    if args.compare is None:
        json.dump(now, sys.stdout, indent=1)
        print()
        return 0
    with open(args.compare) as f:
        before = json.load(f)
    differ = [k for k in sorted(set(before) | set(now)) if before.get(k) != now.get(k)]
    for key in differ:
        print(f"differs: {key}: {before.get(key)} -> {now.get(key)}")
    print(f"{len(now) - len(differ)} of {len(now)} entries the same")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
