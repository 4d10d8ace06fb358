"""Replaying a reference bag's controller commands into the in-process bench reproduces its states.

The grasp controller is replaced by a :class:`~soft_gripper_ros.sim.participants.replay.Replay`
participant that publishes, at each tick, exactly the commands the controller published at that
tick in the bag (``/valves/<ch>/set_pressure``, ``/valves/<ch>/directional``,
``/rig/object_mounted``): the recorder logs every message with the simulated time of the tick it
was published in. The plant's segment angles (and velocities and moments) must then equal the
bag's ``/egripper/joint_states`` tick by tick.

Unlike test_reference_bags.py (multi-process, 2 s of free fingers) this runs without ROS and
covers contact: the whole sphere bag (contact ramp, load test) and 3 s of the response bag.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.control.types import SEGMENT_NAMES
from soft_gripper_ros.sim.inprocess import Bench
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.replay import Replay

ROOT = Path(__file__).resolve().parents[1]
SEED = 1
"""Sensor noise seed of the reference runs (``soft-gripper demo --seed``, default 1; the sensor
noise does not reach the plant once the controller is replaced, but keep the bench identical)."""

TOLERANCE_RAD = 1e-9
"""Stated tolerance: the bench is deterministic and the ROS graph equals the in-process bench
bit for bit (test_nodes_inprocess.py); JointState carries float64, so the replay must agree to
round-off. 1e-9 rad leaves room for nothing else. This checks determinism and regressions on
the machine type the bags were recorded on (the CI's): stick-slip contact over 16 s amplifies a
different floating-point summation order (another numpy/BLAS build or CPU) beyond round-off, so
after such a change re-record the bags (``make reference-bags``) rather than loosen this."""


@dataclass(frozen=True)
class Case:
    """A reference bag and how much of it to replay."""

    name: str
    replay_s: float | None
    """Simulated seconds replayed; None = the whole bag (every recorded joint state)."""
    contact: bool
    """The window must exercise contact (fingers closing on and pushing the sphere)."""
    min_pull_n: float = 0.0
    """The window must pull the sphere with at least this force (the load test) [N]."""


CASES = [
    # the 30 and 60 kPa steps (free fingers, rise and vent)
    Case("response_time_test", 3.0, contact=False),
    # the whole bag (~16 s, ~12 s wall): the contact ramp where the fingers close on the sphere
    # and push, venting, and the pull-off load test at 0..150 kPa with its slips and reseats
    Case("sphere_grasp_load_test", None, contact=True, min_pull_n=10.0),
]

COMMAND_TOPIC_KINDS = ("set_pressure", "directional")


def _read_bag(bag: Path, ports: dict) -> tuple[list[tuple[int, str, object]], dict]:
    """The controller's commands as ``(log time, topic, port value)`` and the joint states per
    log time (rows: position, velocity, effort; columns: the 9 segments in message order)."""
    from soft_gripper_ros.nodes.codecs import CODECS

    commands: list[tuple[int, str, object]] = []
    joints: dict[int, np.ndarray] = {}
    with BagReader(bag) as reader:
        topics = [t for t in reader.topics if t in ports]
        for m in reader.decoded_messages([*topics, "/egripper/joint_states"], decoder="rclpy"):
            t, msg = m.log_time_ns, m.message
            if m.topic == "/egripper/joint_states":
                assert list(msg.name) == list(SEGMENT_NAMES)
                joints[t] = np.array([msg.position, msg.velocity, msg.effort], dtype=float)
            else:
                commands.append((t, m.topic, CODECS[ports[m.topic].kind].decode(msg)))
    return commands, joints


@pytest.fixture(params=CASES, ids=[c.name for c in CASES])
def case(request) -> Case:
    c = request.param
    if not (ROOT / "bags" / c.name / "metadata.yaml").is_file():
        pytest.skip(f"bags/{c.name} missing")
    return c


def test_replaying_the_commands_reproduces_the_joint_states(case: Case) -> None:
    bag = ROOT / "bags" / case.name
    bench = Bench(seed=SEED)
    tick_ns = bench.tick_ns
    ports = {p.topic: p for p in bench.controller.outputs()}
    commands, want = _read_bag(bag, ports)
    if case.replay_s is None:
        n_ticks = len(want)
    else:
        n_ticks = int(round(case.replay_s * 1e9 / tick_ns)) + 1
    stamps = [k * tick_ns for k in range(n_ticks)]
    assert sorted(want)[:n_ticks] == stamps, "one joint state per tick from t = 0"
    assert min(t for t, _, _ in commands) == 0, "the controller commands from tick 0 on"
    topics = {t for _, t, _ in commands}
    replay = Replay(commands, [ports[t] for t in sorted(topics)])
    graph = Graph([bench.valves, bench.plant, bench.sensors, replay], tick_ns)
    worst = np.zeros(3)  # position [rad], velocity [rad/s], effort [N m]
    worst_at = [0, 0, 0]
    max_angle = max_pull = 0.0
    contact_ticks = 0
    for k, stamp in enumerate(stamps):
        graph.step()
        out = bench.plant.last_outputs  # the plant output of tick k
        # the plant node's JointState: reshape(-1) of the (finger, segment) arrays
        got = np.array(
            [
                out.segment_angle_rad.reshape(-1),
                out.segment_velocity_rad_s.reshape(-1),
                out.segment_moment_nm.reshape(-1),
            ]
        )
        diff = np.max(np.abs(got - want[stamp]), axis=1)
        for i in np.flatnonzero(diff > worst):
            worst[i], worst_at[i] = diff[i], k
        max_angle = max(max_angle, float(np.max(np.abs(got[0]))))
        max_pull = max(max_pull, float(out.pull_force_n))
        contact_ticks += bool(np.any(out.in_contact))
    at = [f"{k * tick_ns * 1e-9:.3f} s" for k in worst_at]
    print(
        f"\n{case.name}: {n_ticks} ticks ({stamps[-1] * 1e-9:.3f} s); worst |difference|: "
        f"position {worst[0]:.3g} rad at {at[0]}, velocity {worst[1]:.3g} rad/s at {at[1]}, "
        f"effort {worst[2]:.3g} N m at {at[2]}; max angle {max_angle:.3f} rad, max pull "
        f"{max_pull:.2f} N, {contact_ticks} ticks in contact"
    )
    assert worst[0] <= TOLERANCE_RAD, f"max |angle difference| {worst[0]:.3g} rad at {at[0]}"
    # velocity and effort ride along: float64 in the message and deterministic as well, so the
    # same round-off bound (rad/s, N m) applies
    assert worst[1] <= TOLERANCE_RAD, f"max |velocity difference| {worst[1]:.3g} rad/s at {at[1]}"
    assert worst[2] <= TOLERANCE_RAD, f"max |effort difference| {worst[2]:.3g} N m at {at[2]}"
    # the window moved the fingers, so a replay that did nothing fails
    assert max_angle > 0.1
    if case.contact:
        assert contact_ticks > 0, "the window never reached contact with the sphere"
    else:
        # the rig command (sphere removed at tick 0) was replayed: the free fingers touch nothing
        assert contact_ticks == 0, "free-finger bag touched the sphere"
    assert max_pull >= case.min_pull_n, f"max pull {max_pull:.2f} N < {case.min_pull_n} N"
