"""How far physics puts the robot and the held object from where the plan put them (the planning clearance).

Runs ``tamp plan`` on each scenario (no outputs) and, at every physics step the executor tracks a path,
compares the simulated arm with its reference: the largest displacement of any point of any robot link's
collision geometry (the vertices and ball centres that contain it, docs/safety.md) between the forward
kinematics at the simulated joints and at the reference, over all segments and over the free (planned
joint-space) ones. For the held object it measures, during free segments, how far its points have drifted
relative to the hand since the first tracked state of the action (the planning world takes the grasp
physics has after every action, tamp_cli/run/sync.py). Steps in which a contact the plan did not allow
pushes on the robot are not separated out. docs/safety.md, "The planning clearance", gives the results.

Example::

    nice -n 10 python benchmarks/tracking_error.py scenarios/table_cleaning.yaml /tmp/gen50/gen_s0_0020.yaml
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pybullet

from tamp_cli.execution.executor import PhysicsExecutor as Executor
from tamp_cli.motion.trajectory import SegmentKind
from tamp_cli.run.options import RunOptions
from tamp_cli.run.pipeline import run_scenario
from tamp_cli.scenario import load_scenario
from tamp_cli.world.bounds import _link_points
from tamp_cli.world.world import World


def _points(world: World, body: int, link: int) -> np.ndarray:
    balls = _link_points(world, body, link)
    return np.zeros((1, 3)) if balls is None else balls[0]


def _world_points(world: World, link: int, local: np.ndarray) -> np.ndarray:
    state = pybullet.getLinkState(world.robot, link, computeForwardKinematics=1, physicsClientId=world.client)
    rot = np.array(pybullet.getMatrixFromQuaternion(state[1])).reshape(3, 3)
    return local @ rot.T + np.asarray(state[0])


def measure(path: Path, every: int) -> dict[str, Any]:
    """Run one scenario and return its largest arm and held-object deviations [m]."""
    scenario = load_scenario(path)
    pairs: list[tuple[np.ndarray, np.ndarray, bool]] = []  # (simulated, reference, in a free segment)
    holds: list[tuple[str, np.ndarray, bool]] = []  # (action/held object, its points in the hand frame, free)
    local_held: dict[str, np.ndarray] = {}
    last: dict[str, Any] = {}
    command, step, follow = Executor.command_arm, Executor.step, Executor._follow

    def followed(self: Executor, seg: Any, outcome: Any) -> None:
        last["seg"] = seg
        follow(self, seg, outcome)

    def command_arm(self: Executor, q: np.ndarray, qd: np.ndarray) -> None:
        if "q" in last:
            pairs.append((last.pop("q"), np.asarray(q, dtype=float).copy(), _free(last)))
        command(self, q, qd)
        last["cmd"] = True

    def stepped(self: Executor, n: int = 1) -> None:
        step(self, n)
        if last.pop("cmd", False):
            last["q"] = self.arm_positions().copy()
            if self.held is not None:
                w = self.world
                body = w.body_id(self.held)
                if self.held not in local_held:
                    local_held[self.held] = _points(w, body, -1)
                hand = pybullet.getLinkState(w.robot, w.hand_link, computeForwardKinematics=1, physicsClientId=w.client)
                pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=w.client)
                rel = pybullet.multiplyTransforms(*pybullet.invertTransform(hand[4], hand[5]), pos, quat)
                rot = np.array(pybullet.getMatrixFromQuaternion(rel[1])).reshape(3, 3)
                key = f"{last['seg'].action}/{self.held}"
                holds.append((key, local_held[self.held] @ rot.T + np.asarray(rel[0]), _free(last)))
            else:
                holds.append(("", np.zeros((1, 3)), False))

    Executor.command_arm, Executor.step, Executor._follow = command_arm, stepped, followed  # type: ignore[method-assign]
    try:
        options = RunOptions.resolve(scenario, render=False)
        report = run_scenario(scenario, options)
    finally:
        Executor.command_arm, Executor.step, Executor._follow = command, step, follow  # type: ignore[method-assign]
    with World.from_scenario(scenario) as probe:
        local = {link: _points(probe, probe.robot, link) for link in probe.geometric_links if link >= 0}
        worst = {False: (0.0, ""), True: (0.0, "")}
        for q_sim, q_ref, free in pairs[::every]:
            probe.set_joints(q_sim)
            at_sim = {link: _world_points(probe, link, pts) for link, pts in local.items()}
            probe.set_joints(q_ref)
            for link, pts in local.items():
                d = float(np.max(np.linalg.norm(_world_points(probe, link, pts) - at_sim[link], axis=1)))
                for kind in {False, free}:
                    if d > worst[kind][0]:
                        worst[kind] = (d, probe.link_names[link])
        joint = max((float(np.max(np.abs(a - b))) for a, b, _ in pairs), default=0.0)
    drift: dict[str, float] = {}
    start: dict[str, int] = {}
    for k, (key, pts, free) in enumerate(holds):
        if not key:
            continue
        k0 = start.setdefault(key, k)  # the action's first tracked state with this object held
        if free:
            d = float(np.max(np.linalg.norm(pts - holds[k0][1], axis=1)))
            drift[key] = max(drift.get(key, 0.0), d)
    return {
        "scenario": scenario.name,
        "status": report.status.value,
        "tracked_states": len(pairs),
        "max_joint_error_rad": joint,
        "max_link_displacement_m": worst[False][0],
        "link": worst[False][1],
        "max_link_displacement_free_m": worst[True][0],
        "link_free": worst[True][1],
        "max_held_drift_free_m": max(drift.values(), default=0.0),
        "held_drift_free_m": {k: round(v, 6) for k, v in sorted(drift.items(), key=lambda kv: -kv[1])[:3]},
    }


def _free(last: dict[str, Any]) -> bool:
    seg = last.get("seg")
    return seg is not None and seg.kind is SegmentKind.FREE


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="+", type=Path)
    parser.add_argument("--every", type=int, default=4, help="measure every k-th tracked state")
    args = parser.parse_args(argv)
    for path in args.scenarios:
        print(json.dumps(measure(path, args.every)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
