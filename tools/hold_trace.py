"""Trace development trials of the holding assistance (issue 19, round 4 diagnosis).

    MUJOCO_GL=egl PYTHONPATH=src python tools/hold_trace.py blob305 [blob998 ...] [--every 5]

Per object (``--repeat``, default 0; the experiment's seed): every ``--every``-th
observation of the grasp monitor (each 10 physics steps), the time, the tool's travel from its
start [cm], the hand's lowest point above the table [cm], the IR readings [cm], the object's
tilt [deg] and push [cm], the hand-object force [N] with the touching hand bodies, and the
robot-table force [N]; and the events (preshape, close, open, moves). The first hand-object
contact is marked. Development splits only (round 6: dev, test, holdout, holdout2).
"""

from __future__ import annotations

import argparse

import numpy as np

import cograsp.scenarios.ir_hold as ir_hold
from cograsp.experiments.objects_unseen import OBJECTS_UNSEEN
from cograsp.experiments.registry import PlanOverrides
from cograsp.experiments.runner import trial_specs
from cograsp.sim import grasp_check
from cograsp.sim.robot import SimRobot
from cograsp.sim.world import TABLE_TOP_Z


def _hand_low_z(w: object) -> float:
    """The lowest point [m] of the right hand's geoms (their bounding spheres' bottoms are
    too coarse: use the geom AABBs in world)."""
    m, d = w.model, w.data  # type: ignore[attr-defined]
    hand = w.arms["right"].hand_body_ids  # type: ignore[attr-defined]
    low = np.inf
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) not in hand:
            continue
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue
        R = d.geom_xmat[g].reshape(3, 3)
        half = m.geom_aabb[g][3:]
        c = d.geom_xpos[g] + R @ m.geom_aabb[g][:3]
        low = min(low, float(c[2] - np.abs(R[2]) @ half))
    return low


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("objects", nargs="+")
    ap.add_argument("--every", type=int, default=5)
    ap.add_argument("--placement", default="table")
    ap.add_argument("--repeat", type=int, default=0)
    a = ap.parse_args()
    dev = PlanOverrides(values=(("split", ("dev", "test", "holdout", "holdout2")),))
    specs = {s.params["object"]: s for s in trial_specs(OBJECTS_UNSEEN, False, 0, None, dev)
             if s.params["assistance"] == "holds" and s.params["repeat"] == a.repeat
             and s.params["placement"] == a.placement}
    orig_observe = grasp_check.GraspMonitor.observe
    orig_cmd = SimRobot.command_hand
    orig_move = ir_hold._move_tool
    state: dict[str, object] = {}

    def observe(self: grasp_check.GraspMonitor) -> None:
        orig_observe(self)
        w = self.world
        T = w.tool_pose("right")
        p0 = state.setdefault("p0", T[:3, 3].copy())
        n = state["n"] = int(state.get("n", 0)) + 1  # type: ignore[call-overload]
        f = w.hand_object_force("right", self.body)
        first = f > 0 and not state.get("touched")
        if first:
            state["touched"] = True
        if n % a.every and not first:
            return
        pos, _ = w.object_pose(self.body)
        bodies = sorted(b.replace("right_hand_", "")
                        for b in w.hand_contact_bodies("right", self.body))
        ir = w.ir_distances()
        trav = 1e2 * np.linalg.norm(T[:3, 3] - p0)
        print(f"{'*' if first else ' '}t={w.time:5.2f} trav={trav:5.1f} "
              f"low={1e2 * (_hand_low_z(w) - TABLE_TOP_Z):5.1f} "
              f"ir={' '.join(f'{1e2 * v:5.1f}' for v in ir)} tilt={np.rad2deg(self.tilt()):5.1f} "
              f"push={1e2 * np.linalg.norm((pos - self.start_pos)[:2]):4.1f} "
              f"f={f:5.1f} {bodies} table={w.robot_table_force():5.1f}", flush=True)

    def command_hand(self: SimRobot, side: str, cmd: object, *args: object, **kw: object) -> None:
        print(f"  EVENT t={self.world.time:5.2f} hand {cmd}")
        orig_cmd(self, side, cmd, *args, **kw)  # type: ignore[arg-type]

    def move_tool(robot: SimRobot, offset: np.ndarray, *args: object, **kw: object) -> bool:
        print(f"  EVENT t={robot.world.time:5.2f} move_tool {np.round(1e2 * offset, 1)} cm")
        return orig_move(robot, offset, *args, **kw)  # type: ignore[arg-type]

    grasp_check.GraspMonitor.observe = observe  # type: ignore[method-assign]
    SimRobot.command_hand = command_hand  # type: ignore[assignment,method-assign]
    ir_hold._move_tool = move_tool  # type: ignore[assignment]
    for name in a.objects:
        state.clear()
        s = specs[name]
        print(f"=== {name} {a.placement} seed {s.seed}")
        r = OBJECTS_UNSEEN.run_trial(s.params, s.seed)
        print(f"=== {name}: {'HELD' if r['success'] else r['failure_reason']} {r.get('hold')} "
              f"{(r.get('message') or '')[:160]}")


if __name__ == "__main__":
    main()
