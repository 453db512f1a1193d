"""The evaluation set of unseen objects (issue 19): hand-sized meshes from installable packages.

``eval_objects/manifest.json`` lists each object's file (shipped beside it, with its licence),
its source (package, version, path), licence, sha256, scale, mass and split: ``dev`` objects
may be looked at while developing, ``test`` objects only for reported results, ``holdout``
objects (13 more, drawn by the same rule in round 3 of the holding work, before its tuning;
tools/draw_holdout.py) are run once with the settings frozen, and so are the ``holdout2``
objects (13 more, drawn by the same rule continued in round 4, before its tuning) and the
``holdout3`` objects (26 more, drawn in round 6 before its tuning), and the ``holdout4``
objects (26 more, drawn once round 6's settings were frozen, a second clean evaluation). The list
and the splits were drawn with fixed seeds before any tuning (docs/objects.md) and are not
changed to suit a result.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from cograsp.errors import ConfigError, UnknownName
from cograsp.grasping.catalog import ObjectSpec
from cograsp.grasping.meshes import ObjectImport, import_object

__all__ = ["EVAL_SET_DIR", "SPLITS", "EvalObject", "eval_objects", "import_eval_object"]

EVAL_SET_DIR = Path(__file__).with_name("eval_objects")
SPLITS = ("dev", "test", "holdout", "holdout2", "holdout3", "holdout4", "all")
Split = Literal["dev", "test", "holdout", "holdout2", "holdout3", "holdout4", "all"]


@dataclass(frozen=True)
class EvalObject:
    """One manifest entry: file relative to :data:`EVAL_SET_DIR`; mass [kg] or None (the
    importer's default density)."""

    name: str
    file: str
    source: str
    licence: str
    sha256: str
    scale: float
    mass: float | None
    split: str

    @property
    def path(self) -> Path:
        return EVAL_SET_DIR / self.file

    def options(self) -> ObjectImport:
        """The import of this object (unknown to recognition: the set is of unseen objects)."""
        return ObjectImport(self.path, scale=self.scale, mass=self.mass, name=self.name)


def eval_objects(split: Split = "all") -> tuple[EvalObject, ...]:
    """The set's objects of one split (``dev``, ``test``, ``holdout``, ``holdout2``,
    ``holdout3``, ``holdout4`` or ``all``), in manifest order."""
    if split not in SPLITS:
        raise UnknownName("split", split, SPLITS)
    manifest = json.loads((EVAL_SET_DIR / "manifest.json").read_text())
    objects = tuple(EvalObject(**o) for o in manifest["objects"])
    return tuple(o for o in objects if split == "all" or o.split == split)


def import_eval_object(name: str) -> ObjectSpec:
    """Check an object's file against its manifest hash, import it into the catalog."""
    by_name = {o.name: o for o in eval_objects()}
    if name not in by_name:
        raise UnknownName("evaluation object", name, list(by_name))
    o = by_name[name]
    digest = hashlib.sha256(o.path.read_bytes()).hexdigest()
    if digest != o.sha256:
        raise ConfigError(f"{o.path} does not match its manifest hash (the set is fixed): "
                          f"{digest[:12]} != {o.sha256[:12]}")
    opts = o.options()
    return import_object(opts.path, scale=opts.scale, mass=opts.mass, name=opts.name)
