"""Draw the evaluation set's ``holdout``, ``holdout2`` and ``holdout3`` splits (issue 19, rounds 3,
4 and 6), by the set's documented rule.

The rule (docs/objects.md, "The evaluation set"): pybullet_data/random_urdfs ids in the order
of ``numpy.random.default_rng(19).permutation(1000)``, keeping those whose URDF gives the
scale 0.015 and mass 0.1 kg and that import within the size limits (cograsp.grasping.meshes:
MIN_EXTENT_M..MAX_EXTENT_M). The first 20 kept are the dev and test objects, the next 13 the
``holdout`` split (round 3); ``--split holdout2`` continues after those 33 until 13 more are
kept (round 4), ``--split holdout3`` after those 46 until 26 more (round 6), ``--split
holdout4`` after those 72 until 26 more (drawn after round 6's freeze). It prints the ids,
the skipped ones with why, and the manifest entries; ``--copy`` copies the .obj files beside
the others.

    python tools/draw_holdout.py /tmp/meshes_dl/pb/pybullet_data/random_urdfs \
        [--split holdout3] [--copy]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import shutil
from pathlib import Path

import numpy as np

from cograsp.errors import MeshError
from cograsp.grasping.eval_set import EVAL_SET_DIR
from cograsp.grasping.meshes import import_object

SEED = 19  # docs/objects.md: the draw's seed
POOL = 1000  # pybullet_data/random_urdfs holds ids 000..999
# kept before each split is drawn: dev + test pybullet objects (20), then holdout's 13 too
ALREADY_KEPT = {"holdout": 20, "holdout2": 33, "holdout3": 46, "holdout4": 72}
# as many as each of dev and test; holdout3 (round 6) twice that, for a narrower interval
HOLDOUT_N = {"holdout": 13, "holdout2": 13, "holdout3": 26, "holdout4": 26}
SCALE = 0.015  # the URDFs' mesh scale
MASS_KG = 0.1  # the URDFs' mass
SOURCE = "pybullet 3.2.7 (PyPI wheel): pybullet_data/random_urdfs/{i}/{i}.obj"
LICENCE = "zlib (bullet3 repository licence, pybullet-3.2.7.dist-info/LICENSE.txt)"


def _urdf_ok(urdf: str) -> bool:
    scale = re.search(r'scale="([\d.]+) ([\d.]+) ([\d.]+)"', urdf)
    mass = re.search(r'<mass value="([\d.]+)"', urdf)
    return (scale is not None and mass is not None
            and all(float(s) == SCALE for s in scale.groups()) and float(mass.group(1)) == MASS_KG)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("random_urdfs", type=Path)
    ap.add_argument("--split", choices=tuple(ALREADY_KEPT), default="holdout")
    ap.add_argument("--copy", action="store_true")
    args = ap.parse_args()
    order = np.random.default_rng(SEED).permutation(POOL)
    kept: list[str] = []
    n_ok = 0
    for i in order:
        ident = f"{i:03d}"
        d = args.random_urdfs / ident
        if not _urdf_ok((d / f"{ident}.urdf").read_text()):
            print(f"skip {ident}: URDF scale/mass differ")
            continue
        try:
            import_object(d / f"{ident}.obj", scale=SCALE, mass=MASS_KG, name=f"draw{ident}")
        except MeshError as e:
            print(f"skip {ident}: {e}")
            continue
        n_ok += 1
        if n_ok > ALREADY_KEPT[args.split]:
            kept.append(ident)
        if len(kept) == HOLDOUT_N[args.split]:
            break
    print(f"{args.split} ids:", " ".join(kept))
    entries = []
    for ident in kept:
        src = args.random_urdfs / ident / f"{ident}.obj"
        dst = EVAL_SET_DIR / "pybullet_random" / f"{ident}.obj"
        if args.copy:
            shutil.copyfile(src, dst)
        entries.append({"name": f"blob{ident}", "file": f"pybullet_random/{ident}.obj",
                        "source": SOURCE.format(i=ident), "licence": LICENCE, "scale": SCALE,
                        "mass": MASS_KG, "split": args.split,
                        "sha256": hashlib.sha256(src.read_bytes()).hexdigest()})
    print(json.dumps(entries, indent=1))


if __name__ == "__main__":
    main()
