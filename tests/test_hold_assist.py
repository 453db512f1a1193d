"""The holding IR assistance's extent tracker and hold check (issue 19)."""

import pytest

from cograsp.errors import ConfigError
from cograsp.grasping.hold_assist import (
    ACROSS_SENSOR,
    ExtentTracker,
    HoldConfig,
    check_hold,
    grasp_for_extent,
    hand_part,
)

FAR = 0.12


def test_slim_object_asks_for_pinch():
    """Only sensor 2 seeing the object makes it slim, and slim asks for a pinch."""
    t = ExtentTracker(HoldConfig(), FAR)
    for _ in range(20):
        t.update((FAR, 0.045, FAR), 0.0, 1 / 30)
    assert t.extent == "slim" and grasp_for_extent(t.extent) == "pinch"


def test_not_ready_while_moving():
    """A hand still moving toward the object is not placed, however near sensor 2 reads."""
    t = ExtentTracker(HoldConfig(), FAR)
    for _ in range(30):
        t.update((FAR, 0.045, FAR), 0.1, 1 / 30)
    assert not t.ready


def test_not_ready_with_outer_sensor_on_face():
    """Sensor 1 still on the face (no edge found) keeps the hand from closing."""
    t = ExtentTracker(HoldConfig(), FAR)
    for _ in range(30):
        t.update((0.06, 0.045, FAR), 0.0, 1 / 30)
    assert not t.ready


def test_sensor_1_alone_leaves_a_tall_object_slim():
    """Sensor 1 (along the object's height) seeing it too does not make it wide (round 5)."""
    t = ExtentTracker(HoldConfig(), FAR)
    for _ in range(10):
        t.update((0.06, 0.045, FAR), 0.0, 1 / 30)
    assert t.extent == "slim"


def test_sensor_3_makes_the_object_wide():
    """Sensor 3, offset across the closing direction, seeing it makes it wide."""
    t = ExtentTracker(HoldConfig(), FAR)
    for _ in range(10):
        t.update((FAR, 0.045, 0.07), 0.0, 1 / 30)
    assert t.extent == "wide" and grasp_for_extent(t.extent) == "power"


def test_round_4_rule_kept_behind_extent_from_any():
    """extent_from="any" keeps rounds 1-4: sensor 1 seeing it makes it wide."""
    t = ExtentTracker(HoldConfig(extent_from="any"), FAR)
    for _ in range(10):
        t.update((0.06, 0.045, FAR), 0.0, 1 / 30)
    assert t.extent == "wide"


def test_across_sensor_is_offset_along_the_closing_direction():
    """Sensor 3 (ACROSS_SENSOR) sits off sensor 2 along z_tool only; sensor 1 along x_tool."""
    from cograsp.sim.proximity import sensor_origins_tool

    o = sensor_origins_tool()
    d3, d1 = o[ACROSS_SENSOR] - o[1], o[0] - o[1]
    assert abs(d3[2]) > 0.04 and abs(d3[0]) < 1e-9 and abs(d1[2]) < 1e-9


def test_unknown_extent_asks_for_power():
    """An object sensor 2 never saw (a touch-triggered close) gets the power grasp."""
    assert grasp_for_extent("unknown") == "power"


def test_ready_after_edge_found_and_rest():
    """Sensor 1 past its edge, sensor 2 near and the hand at rest: placed."""
    t = ExtentTracker(HoldConfig(), FAR)
    t.update((0.06, 0.06, FAR), 0.05, 1 / 30)
    for _ in range(15):
        t.update((FAR, 0.045, FAR), 0.0, 1 / 30)
    assert t.ready


def test_one_contact_does_not_hold():
    """A single hand body on the object is not a hold."""
    assert not check_hold(("right_hand_middle_2",), 5.0, 1.0).holds


def test_thumb_against_a_finger_holds():
    """The thumb opposed by one finger body is a hold."""
    assert check_hold(("right_hand_thumb_2", "right_hand_index_2"), 5.0, 1.0).holds


def test_thumb_against_the_palm_holds():
    """The thumb pressing the object onto the palm is a hold."""
    assert check_hold(("right_hand_thumb_2", "right_hand"), 5.0, 1.0).holds


def test_palm_and_two_fingertips_do_not_hold():
    """Three bodies without the thumb (palm and two fingertips) are not an opposition."""
    c = check_hold(("right_hand", "right_hand_middle_2", "right_hand_ring_2"), 20.0, 1.0)
    assert not c.holds and "no opposition" in (c.why or "")


def test_palm_wrapped_by_three_finger_bodies_holds():
    """The palm and three finger bodies wrap the object: a hold."""
    bodies = ("right_hand", "right_hand_index_2", "right_hand_middle_2", "right_hand_ring_2")
    assert check_hold(bodies, 20.0, 1.0).holds


def test_weak_opposition_does_not_hold():
    """An opposition pressing under min_force_n is not a hold."""
    assert not check_hold(("right_hand_thumb_2", "right_hand_index_2"), 0.1, 1.0).holds


def test_hand_parts_are_named_from_the_model():
    """Thumb, finger and palm bodies are told apart by the model's body names."""
    names = ("right_hand_thumb_0", "right_hand_ring_1", "right_hand")
    assert [hand_part(n) for n in names] == ["thumb", "finger", "palm"]


def test_holding_trial_reports_its_attempts():
    """A holding trial on a handed-over object says how many closes it made and with what."""
    from cograsp.scenarios.ir import IRAutonomousConfig, run_ir_autonomous

    res = run_ir_autonomous(IRAutonomousConfig("can", centred=True, handover=True,
                                               close_needs_edges=False, assistance="holds"))
    hold = res.result.details.hold  # type: ignore[union-attr]
    assert hold is not None and hold["attempts"] >= 1 and hold["grasp"] in ("power", "pinch")


def test_unknown_assistance_is_refused():
    """An assistance that does not exist is refused with the valid names."""
    import pytest

    from cograsp.errors import ConfigError
    from cograsp.scenarios.ir import IRAutonomousConfig

    with pytest.raises(ConfigError, match="thesis"):
        IRAutonomousConfig(assistance="magic")  # type: ignore[arg-type]


def test_unknown_release_is_refused_naming_the_choices():
    """HoldConfig(release="drop") is refused with open, power and next named."""
    with pytest.raises(ConfigError, match="open.*power.*next"):
        HoldConfig(release="drop")


def test_unknown_retry_start_is_refused_naming_the_choices():
    """HoldConfig(retry_from="home") is refused with here, backoff and start named."""
    with pytest.raises(ConfigError, match="here.*backoff.*start"):
        HoldConfig(retry_from="home")


def test_unknown_extent_rule_is_refused_naming_the_choices():
    """HoldConfig(extent_from="sensor1") is refused with across and any named."""
    with pytest.raises(ConfigError, match="across.*any"):
        HoldConfig(extent_from="sensor1")


def _unseen_trial(name: str, placement: str) -> dict:  # type: ignore[type-arg]
    """One objects-unseen trial of the holding assistance on a dev object (repeat 0, the
    experiment's seed)."""
    from cograsp.experiments.objects_unseen import OBJECTS_UNSEEN
    from cograsp.experiments.registry import PlanOverrides
    from cograsp.experiments.runner import trial_specs

    specs = trial_specs(OBJECTS_UNSEEN, False, 0, None, PlanOverrides((("split", ("dev",)),)))
    spec = next(s for s in specs if s.params["object"] == name and s.params["assistance"] ==
                "holds" and s.params["placement"] == placement and s.params["repeat"] == 0)
    return OBJECTS_UNSEEN.run_trial(spec.params, spec.seed)  # type: ignore[no-any-return]


def test_a_retry_closes_again_where_the_hand_is_and_holds(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """blob835 (a 15 x 12 x 3 cm plate, dev) handed over: the first close finds no opposition
    (the thumb off it); the hand re-opens and closes again where it is (round 6) and holds.
    Backed off 4 cm instead (rounds 2-5) it is not held."""
    import cograsp.scenarios.ir_hold as ir_hold

    here = _unseen_trial("blob835", "handover")
    assert here["success"] and here["hold"]["attempts"] == 2, here["hold"]
    backoff = HoldConfig(retry_from="backoff")
    monkeypatch.setattr(ir_hold, "HoldConfig", lambda *a, **k: backoff)
    backed = _unseen_trial("blob835", "handover")
    assert not backed["success"]
