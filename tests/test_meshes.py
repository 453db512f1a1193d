"""Imported objects (issue 19): meshes and models in, checked, simulated, seen, recognised."""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np
import pytest

from cograsp.errors import ConfigError, MeshError
from cograsp.grasping.catalog import BUILTIN_NAMES, CATALOG, get_object
from cograsp.grasping.eval_set import eval_objects, import_eval_object
from cograsp.grasping.meshes import ObjectImport, import_object, load_object
from cograsp.perception.recognition import ModelDatabase
from cograsp.sim.world import ObjectPlacement, World, WorldConfig

trimesh = pytest.importorskip("trimesh")


@pytest.fixture(autouse=True)
def _clean_catalog() -> Iterator[None]:
    """Imported objects leave the catalog after each test (other tests list the catalog)."""
    yield
    for name in [n for n in CATALOG if n not in BUILTIN_NAMES]:
        del CATALOG[name]


@pytest.fixture(autouse=True)
def _cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COGRASP_CACHE_DIR", str(tmp_path / "cache"))


def _l_shape(path: Path) -> Path:
    """A non-convex L of two 4 cm boxes (8 x 4 x 8 cm overall), written with trimesh."""
    a = trimesh.creation.box((0.08, 0.04, 0.04), trimesh.transformations.translation_matrix(
        (0.0, 0.0, 0.02)))
    b = trimesh.creation.box((0.04, 0.04, 0.04), trimesh.transformations.translation_matrix(
        (-0.02, 0.0, 0.06)))
    trimesh.util.concatenate([a, b]).export(path)
    return path


def _box_file(path: Path, extents: tuple[float, float, float] = (0.05, 0.04, 0.1)) -> Path:
    trimesh.creation.box(extents).export(path)
    return path


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".glb"])
def test_each_mesh_format_loads_with_its_size(tmp_path: Path, suffix: str) -> None:
    """OBJ, STL and GLB boxes load into the object frame, footprint centred, resting on z = 0."""
    spec = load_object(ObjectImport(_box_file(tmp_path / f"b{suffix}", (0.05, 0.1, 0.04)),
                                    up="z"))
    v = spec.parts[0].mesh.vertices
    np.testing.assert_allclose(v.max(axis=0) - v.min(axis=0), (0.05, 0.1, 0.04), atol=1e-9)
    np.testing.assert_allclose(v.min(axis=0), (-0.025, -0.05, 0.0), atol=1e-9)
    assert spec.height == pytest.approx(0.04)


def test_glb_is_turned_from_y_up(tmp_path: Path) -> None:
    """A glTF/GLB file's y axis becomes the object's z (its default up)."""
    spec = load_object(ObjectImport(_box_file(tmp_path / "b.glb", (0.05, 0.1, 0.04))))
    assert spec.height == pytest.approx(0.1)


def test_scale_and_mass_are_applied(tmp_path: Path) -> None:
    """scale multiplies the extents; mass is the given one, else 500 kg/m^3 x volume."""
    path = _box_file(tmp_path / "b.stl", (0.05, 0.04, 0.1))
    assert load_object(ObjectImport(path, scale=2.0)).height == pytest.approx(0.2)
    assert load_object(ObjectImport(path, mass=0.3)).mass == pytest.approx(0.3)
    assert load_object(ObjectImport(path)).mass == pytest.approx(500 * 0.05 * 0.04 * 0.1)
    assert load_object(ObjectImport(path, density=1000.0)).mass == pytest.approx(0.2)


def test_unreadable_file_says_it_cannot_be_loaded(tmp_path: Path) -> None:
    """A file that is no mesh gets 'cannot load'."""
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"solid nothing\n garbage \x00\x01")
    with pytest.raises(MeshError, match="cannot load|empty"):
        load_object(ObjectImport(bad))


def test_missing_file_says_it_cannot_be_loaded(tmp_path: Path) -> None:
    """A path that does not exist gets 'cannot load ... no such file'."""
    with pytest.raises(MeshError, match="cannot load .* no such file"):
        load_object(ObjectImport(tmp_path / "none.obj"))


def test_empty_mesh_says_it_is_empty(tmp_path: Path) -> None:
    """An OBJ without faces gets 'is empty'."""
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\nv 0 0 0\nv 1 0 0\n")
    with pytest.raises(MeshError, match="empty"):
        load_object(ObjectImport(empty))


def test_too_large_and_too_small_meshes_say_which(tmp_path: Path) -> None:
    """Over 25 cm: 'too large for the hand'; under 1 cm: 'too small'."""
    path = _box_file(tmp_path / "b.obj", (0.05, 0.04, 0.1))
    with pytest.raises(MeshError, match="too large for the hand"):
        load_object(ObjectImport(path, scale=3.0))
    with pytest.raises(MeshError, match="too small for the hand"):
        load_object(ObjectImport(path, scale=0.1))


def test_unknown_suffix_lists_the_formats(tmp_path: Path) -> None:
    """A .txt file is refused with the valid suffixes listed."""
    with pytest.raises(MeshError, match=r"\.obj, \.stl, \.glb"):
        ObjectImport(tmp_path / "x.txt")


def test_mass_and_density_together_are_refused(tmp_path: Path) -> None:
    """Giving both mass and density is a ConfigError."""
    with pytest.raises(ConfigError, match="not both"):
        ObjectImport(tmp_path / "x.obj", mass=0.1, density=500.0)


def test_builtin_names_are_not_replaced(tmp_path: Path) -> None:
    """Importing under a built-in name is refused; a file named like one gets '<stem>_mesh'."""
    path = _box_file(tmp_path / "can.obj")
    assert import_object(path).name == "can_mesh"
    with pytest.raises(ConfigError, match="built-in"):
        import_object(path, name="cube")
    assert get_object("can").parts[0].kind == "cylinder"


def test_non_convex_mesh_is_decomposed_and_cached(tmp_path: Path) -> None:
    """An L of two boxes collides as its two convex components, not as one hull."""
    spec = load_object(ObjectImport(_l_shape(tmp_path / "l.obj")))
    assert len(spec.parts[0].mesh.hulls) >= 2


def test_coacd_decomposition_is_cached_by_hash(tmp_path: Path) -> None:
    """A welded non-convex mesh goes through CoACD once; the second load reads the cache."""
    pytest.importorskip("coacd")
    mesh = trimesh.creation.annulus(r_min=0.02, r_max=0.04, height=0.03)
    path = tmp_path / "ring.stl"
    mesh.export(path)
    first = load_object(ObjectImport(path))
    cached = list((tmp_path / "cache" / "coacd").glob("*.npz"))
    assert len(cached) == 1 and len(first.parts[0].mesh.hulls) >= 3
    second = load_object(ObjectImport(path))
    assert len(second.parts[0].mesh.hulls) == len(first.parts[0].mesh.hulls)


def test_mjcf_object_loads_its_geoms(tmp_path: Path) -> None:
    """An MJCF model's box and mesh geoms become a box part and a mesh part, mass from it."""
    _box_file(tmp_path / "m.stl", (0.03, 0.03, 0.03))
    (tmp_path / "obj.xml").write_text(
        '<mujoco><asset><mesh name="m" file="m.stl"/></asset><worldbody><body>'
        '<geom type="box" size="0.03 0.02 0.02" pos="0 0 0.02" mass="0.1"/>'
        '<geom type="mesh" mesh="m" pos="0 0 0.055" mass="0.05"/>'
        '</body></worldbody></mujoco>')
    spec = load_object(ObjectImport(tmp_path / "obj.xml"))
    assert [p.kind for p in spec.parts] == ["box", "mesh"]
    assert spec.mass == pytest.approx(0.15)
    assert spec.height == pytest.approx(0.07)


def _world_with(name: str, held: bool = False) -> World:
    z = 0.8 if held else None
    return World(WorldConfig(objects=(ObjectPlacement(name, 0.45, -0.18, z=z, held=held),)))


def test_imported_mesh_stands_on_the_table_for_one_second(tmp_path: Path) -> None:
    """A non-convex mesh object rests on the table 1 s: no drift, no tilt, no MuJoCo warning."""
    spec = import_object(_l_shape(tmp_path / "l.obj"), mass=0.1)
    world = _world_with(spec.name)
    world.step(500)
    pos, _ = world.object_pose(f"obj_{spec.name}")
    assert np.linalg.norm(pos[:2] - (0.45, -0.18)) < 2e-3
    assert world.object_tilt(f"obj_{spec.name}") < 0.02
    assert abs(pos[2] - 0.70) < 2e-3
    warnings = {mujoco.mjtWarning(i).name: int(w.number)
                for i, w in enumerate(world.data.warning) if w.number}
    assert warnings == {}


def test_collision_pieces_are_hidden_from_cameras_and_rays(tmp_path: Path) -> None:
    """The visual mesh is in the object group without contacts; the pieces are in group 3."""
    spec = import_object(_l_shape(tmp_path / "l.obj"))
    world = _world_with(spec.name)
    m = world.model
    body = m.body(f"obj_{spec.name}").id
    geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body]
    visual = [g for g in geoms if m.geom_contype[g] == 0]
    assert [int(m.geom_group[g]) for g in visual] == [1]
    assert {int(m.geom_group[g]) for g in geoms if g not in visual} == {3}
    assert m.body_mass[body] == pytest.approx(spec.mass)


def test_ir_sensors_see_an_imported_object(tmp_path: Path) -> None:
    """The IR assistance started beside an imported box detects it (its visual mesh)."""
    from cograsp.scenarios.ir import IRAutonomousConfig, IRAutonomousDetails, run_ir_autonomous

    spec = import_object(_box_file(tmp_path / "tall.obj", (0.06, 0.06, 0.12)), mass=0.2)
    res = run_ir_autonomous(IRAutonomousConfig(spec.name, approach="side", duration_s=1.0,
                                               lift=False), seed=0)
    assert isinstance(res.result.details, IRAutonomousDetails)
    assert res.result.details.detected


def test_recognition_database_accepts_a_known_mesh(tmp_path: Path) -> None:
    """A known imported mesh enters the database with samples on its surface and its size."""
    spec = import_object(_box_file(tmp_path / "kb.stl", (0.05, 0.08, 0.1)), known=True)
    db = ModelDatabase.from_catalog()
    model = db[spec.name]
    assert model.height == pytest.approx(0.1)
    lo, hi = model.points.min(axis=0), model.points.max(axis=0)
    np.testing.assert_allclose(hi - lo, (0.05, 0.08, 0.1), atol=2e-3)
    assert model.seen_extent.max() == pytest.approx(np.hypot(0.05, 0.08), abs=0.03)


def test_eval_set_files_match_their_hashes_and_split_in_six() -> None:
    """Every evaluation object's file matches its sha256; the six splits are disjoint: 13 objects
    each, holdout3 and holdout4 26."""
    objects = eval_objects()
    for o in objects:
        assert hashlib.sha256(o.path.read_bytes()).hexdigest() == o.sha256, o.name
    names = ("dev", "test", "holdout", "holdout2", "holdout3", "holdout4")
    splits = [{o.name for o in eval_objects(s)} for s in names]  # type: ignore[arg-type]
    assert len(set().union(*splits)) == sum(map(len, splits)) == len(objects)
    assert [len(s) for s in splits] == [13, 13, 13, 13, 26, 26]


def test_an_eval_object_imports_and_fits_the_hand() -> None:
    """A test-set object imports with its manifest scale and mass, 3-25 cm."""
    spec = import_eval_object(eval_objects("test")[0].name)
    v = spec.parts[0].mesh.vertices
    assert 0.01 < (v.max(axis=0) - v.min(axis=0)).max() <= 0.25
    assert spec.mass == pytest.approx(0.1)


def test_cli_refuses_a_too_large_mesh_saying_so(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """`cograsp demo --object big.obj` exits 2 and says the mesh is too large for the hand."""
    from cograsp.cli import main

    path = _box_file(tmp_path / "big.obj", (0.3, 0.1, 0.1))
    assert main(["demo", "--scenario", "ir", "--object", str(path), "--out",
                 str(tmp_path / "out")]) == 2
    assert "too large for the hand" in capsys.readouterr().err


def test_cli_handover_runs_an_imported_mesh(tmp_path: Path) -> None:
    """`cograsp demo --scenario ir --object blob.obj --placement handover` writes a summary."""
    import json

    from cograsp.cli import main

    o = next(o for o in eval_objects("dev") if o.mass is not None)
    main(["demo", "--scenario", "ir", "--object", str(o.path), "--object-scale", str(o.scale),
          "--object-mass", "0.1", "--placement", "handover", "--out", str(tmp_path / "out")])
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["details"]["first_detection_s"] is not None
