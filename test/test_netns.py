"""DDS stays on the machine by default and spans machines when asked (network namespaces).

Each test creates two network namespaces joined by one veth pair (IPv6 off on it, so its packet
counters show only what our processes send) and deletes them in ``finally``. Traffic goes only to
loopback and to those two namespaces: the host's own network is never touched. Needs root and
``ip`` (iproute2); skipped with the reason otherwise.

* the demo, started inside namespace A with no ROS discovery variable set, sends 0 packets out of
  A's veth (before issue 7 its in-process monitor sent 36-96 SPDP multicast packets); so does
  ``soft-gripper benchmark --tiny`` (its multi-process and in-process ROS runs);
* a control: one participant with ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` in A is seen on the
  counter, so a leak would fail the test;
* the bench hardware nodes in A, controller + recorder in B (two "machines"), discovery through
  ``ROS_STATIC_PEERS`` (with the default LOCALHOST range, and with SUBNET), UDP only: a grasp
  completes and the bag recorded in B holds every topic.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from soft_gripper_ros.demo import bench_processes, bench_topics
from soft_gripper_ros.sim.domain import DISCOVERY_VARIABLES, allocate_domain_id, release_domain_id
from soft_gripper_ros.sim.launcher import Launcher, ProcessSpec, resolve_executable

IP = shutil.which("ip") or "/usr/sbin/ip"

HARDWARE_EXECUTABLES = (
    "sim_clock",
    "fault_injector",
    "valve_bank",
    "egripper_plant",
    "bench_sensors",
    "egripper_shape_view",
)
"""Started in namespace A (the bench machine)."""
CONTROL_EXECUTABLES = ("grasp_controller", "recorder")
"""Started in namespace B (the controller machine). With HARDWARE_EXECUTABLES: every process of
``demo.bench_processes`` (the one list to adapt when executables are renamed)."""

SHORT_SEQUENCE = "close"
"""~0.35 s simulated: ramps every segment to 100 kPa until contact with the sphere (GRASPED)."""


def _skip_reason() -> str | None:
    if os.geteuid() != 0:
        return "needs root to create network namespaces and a veth pair"
    if not os.path.exists(IP):
        return "needs `ip` (iproute2)"
    probe = f"sgprobe{os.getpid()}"
    made = subprocess.run([IP, "netns", "add", probe], capture_output=True, text=True)
    if made.returncode != 0:
        return f"cannot create a network namespace here: {made.stderr.strip()}"
    subprocess.run([IP, "netns", "del", probe], capture_output=True)
    return None


_REASON = _skip_reason()
pytestmark = pytest.mark.skipif(_REASON is not None, reason=_REASON or "")


def _ip(*args: str) -> str:
    proc = subprocess.run([IP, *args], capture_output=True, text=True, timeout=30)
    if proc.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)} failed: {proc.stderr.strip()}")
    return proc.stdout


class NetnsPair:
    """Namespaces ``a`` and ``b`` joined by a veth pair ``10.213.<k>.1/24`` -- ``.2/24``.

    A has a default route through its veth, so a participant that does not stay on loopback
    would send through it (the counter can see a leak).
    """

    def __init__(self) -> None:
        pid = os.getpid() % 100000
        self.ns = {"a": f"sg{pid}a", "b": f"sg{pid}b"}
        self.dev = {"a": f"sg{pid}x", "b": f"sg{pid}y"}
        subnet = pid % 250
        self.addr = {"a": f"10.213.{subnet}.1", "b": f"10.213.{subnet}.2"}

    def __enter__(self) -> NetnsPair:
        try:
            for side in ("a", "b"):
                _ip("netns", "add", self.ns[side])
                _ip("-n", self.ns[side], "link", "set", "lo", "up")
                for key in ("all", "default"):
                    self.run(side, ["sysctl", "-qw", f"net.ipv6.conf.{key}.disable_ipv6=1"])
            _ip(
                "-n", self.ns["a"], "link", "add", self.dev["a"], "type", "veth",
                "peer", "name", self.dev["b"], "netns", self.ns["b"],
            )  # fmt: skip
            for side in ("a", "b"):
                _ip(
                    "-n",
                    self.ns[side],
                    "addr",
                    "add",
                    f"{self.addr[side]}/24",
                    "dev",
                    self.dev[side],
                )
                _ip("-n", self.ns[side], "link", "set", self.dev[side], "up")
            _ip("-n", self.ns["a"], "route", "add", "default", "dev", self.dev["a"])
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Delete both namespaces (the veth pair goes with them)."""
        for ns in self.ns.values():
            subprocess.run([IP, "netns", "del", ns], capture_output=True, timeout=30)

    def prefix(self, side: str) -> list[str]:
        """Command prefix that runs a program inside namespace ``side``."""
        return [IP, "netns", "exec", self.ns[side]]

    def run(self, side: str, cmd: list[str]) -> None:
        subprocess.run(self.prefix(side) + cmd, check=True, capture_output=True, timeout=30)

    def stats(self, side: str) -> dict[str, int]:
        """Packet counters of the veth end in ``side``: ``tx`` and ``rx``."""
        out = json.loads(
            _ip("-n", self.ns[side], "-s", "-j", "link", "show", "dev", self.dev[side])
        )
        s = out[0]["stats64"]
        return {"tx": int(s["tx"]["packets"]), "rx": int(s["rx"]["packets"])}


@pytest.fixture
def netns() -> NetnsPair:
    with NetnsPair() as pair:
        yield pair


def _env_without_discovery(**extra: str) -> dict[str, str]:
    """The test process's environment with no ROS discovery variable set (as a new user has)."""
    env = {k: v for k, v in os.environ.items() if k not in DISCOVERY_VARIABLES}
    env.update(extra)
    return env


PROBE = (
    "import sys, time\n"
    "from soft_gripper_ros.sim.domain import init_context\n"
    "ctx, ros = init_context()\n"
    "import rclpy\n"
    "node = rclpy.create_node('leak_probe', context=ctx)\n"
    "print(ros.description, flush=True)\n"
    "time.sleep(60)\n"
)


def test_counter_sees_a_participant_that_asks_for_the_subnet(netns: NetnsPair) -> None:
    """The control: with the user's SUBNET range kept, SPDP multicast shows on the veth."""
    domain = allocate_domain_id()
    env = _env_without_discovery(ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET", ROS_DOMAIN_ID=str(domain))
    before = netns.stats("a")["tx"]
    proc = subprocess.Popen(
        netns.prefix("a") + [sys.executable, "-c", PROBE],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        lines: list[str] = []
        start_by = time.monotonic() + 60.0
        while not (lines and lines[-1].startswith("ROS:")):  # the probe's description line
            ready, _, _ = select.select(
                [proc.stdout], [], [], max(0.0, start_by - time.monotonic())
            )
            assert ready and proc.poll() is None, f"the probe did not start: {lines}"
            lines.append(proc.stdout.readline())
        assert "SUBNET (yours)" in lines[-1], lines
        deadline = time.monotonic() + 30.0
        while netns.stats("a")["tx"] == before and time.monotonic() < deadline:
            assert proc.poll() is None, proc.stdout.read()
            time.sleep(0.1)
        assert netns.stats("a")["tx"] > before, "a SUBNET participant sent nothing: counter blind"
    finally:
        proc.terminate()
        try:
            proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
        release_domain_id(domain)


def test_demo_sends_no_packet_off_the_machine(netns: NetnsPair, tmp_path: Path) -> None:
    """``soft-gripper demo`` (6 node processes + its in-process monitor), no discovery set."""
    before = netns.stats("a")["tx"]
    cmd = resolve_executable("soft-gripper") + [
        "demo", "--sequence", SHORT_SEQUENCE, "--out", str(tmp_path / "run"), "--timeout", "300",
    ]  # fmt: skip
    proc = subprocess.run(
        netns.prefix("a") + cmd,
        env=_env_without_discovery(),
        capture_output=True,
        text=True,
        timeout=400,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    sent = netns.stats("a")["tx"] - before
    assert sent == 0, f"{sent} packets left namespace A through its veth:\n{proc.stdout[-2000:]}"
    assert (tmp_path / "run" / "bag" / "metadata.yaml").is_file()


def test_benchmark_sends_no_packet_off_the_machine(netns: NetnsPair, tmp_path: Path) -> None:
    """``soft-gripper benchmark --tiny``: its multi-process and in-process ROS runs stay local."""
    pytest.importorskip("soft_gripper_ros.benchmark", reason="no benchmark module in this tree")
    before = netns.stats("a")["tx"]
    proc = subprocess.run(
        netns.prefix("a")
        + resolve_executable("soft-gripper")
        # the ROS parts of the benchmark (the plant and bench figures open no context)
        + ["benchmark", "--tiny", "--only", "loop_rtf_one_process"],
        env=_env_without_discovery(),
        capture_output=True,
        text=True,
        timeout=900,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    sent = netns.stats("a")["tx"] - before
    assert sent == 0, f"{sent} packets left namespace A through its veth"


MONITOR = (
    "import sys, time\n"
    "from std_srvs.srv import SetBool\n"
    "from soft_gripper_ros.demo import Monitor\n"
    "m = Monitor(int(sys.argv[1]))\n"
    "print(m.ros.description, flush=True)\n"
    "end = time.monotonic() + float(sys.argv[2])\n"
    "# the clock starts paused: un-pause once the controller's status is matched here, so the\n"
    "# run (0.4 s simulated, ~0.2 s wall) cannot end before this node hears it\n"
    "while m.node.count_publishers('/grasp/status') < 1 and time.monotonic() < end:\n"
    "    m.spin(0.1)\n"
    "client = m.node.create_client(SetBool, '/sim/pause')\n"
    "while not client.wait_for_service(timeout_sec=0.1) and time.monotonic() < end:\n"
    "    m.spin(0.05)\n"
    "future = client.call_async(SetBool.Request(data=False))\n"
    "while not future.done() and time.monotonic() < end:\n"
    "    m.spin(0.05)\n"
    "print('un-paused', future.result(), flush=True)\n"
    "if future.result() is None:  # what this node saw of the graph (a failure's evidence)\n"
    "    print('nodes seen', sorted(m.node.get_node_names()), flush=True)\n"
    "    print('/grasp/status publishers', m.node.count_publishers('/grasp/status'),\n"
    "          'services', sorted(n for n, _ in m.node.get_service_names_and_types()\n"
    "                             if n.startswith('/sim')), flush=True)\n"
    "while not m.done and time.monotonic() < end:\n"
    "    m.spin(0.2)\n"
    "print('status', m.status, flush=True)\n"
    "done = m.done\n"
    "m.close()\n"
    "sys.exit(0 if done else 3)\n"
)


def _last_status(bag: Path) -> dict[str, str]:
    from soft_gripper_ros.bag.reader import BagReader

    with BagReader(bag) as reader:
        msgs = list(reader.decoded_messages(["/grasp/status"]))
    assert msgs, "no /grasp/status in the bag"
    return {kv.key: kv.value for kv in msgs[-1].message.values}


SUBNET_FLAKY = pytest.mark.xfail(
    strict=False,
    reason="on this AMD EPYC VM a node in namespace B was never ready (its inputs' publishers in A "
    "never discovered) in about half the runs of session 8's slow stretches, with the session-7 "
    "tree too; it passed in every run of session 9's quiet stretch, where the localhost+peers "
    "variant failed once in a full suite (the monitor in B never reached /sim/pause in A within "
    "45 s; the monitor now prints the graph it saw). Cause not found (Fast DDS over UDP, static "
    "peers, 6 participants in A)",
)


@pytest.mark.parametrize(
    "discovery_range",
    [None, pytest.param("SUBNET", marks=SUBNET_FLAKY)],
    ids=["localhost+peers", "subnet"],
)
def test_bench_spans_two_namespaces(
    netns: NetnsPair,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    discovery_range: str | None,
) -> None:
    """Hardware in A, controller + recorder in B, the way two machines would run it."""
    domain = allocate_domain_id()
    for var in DISCOVERY_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    # what a user sets on both machines (README, "Across two machines")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_STATIC_PEERS", f"{netns.addr['a']};{netns.addr['b']}")
    if discovery_range:
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", discovery_range)
    # UDP only: the two namespaces share /dev/shm, two machines would not
    monkeypatch.setenv("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4")
    # paused until the monitor (a plain node in B) has matched the controller's status
    specs = bench_processes(
        tmp_path, [SHORT_SEQUENCE], 0.0, 1, overrides={"sim_clock": {"start_paused": True}}
    )
    names = [s.name for s in specs]
    assert sorted(names) == sorted(HARDWARE_EXECUTABLES + CONTROL_EXECUTABLES), names
    side = {n: "a" for n in HARDWARE_EXECUTABLES} | {n: "b" for n in CONTROL_EXECUTABLES}
    try:
        with Launcher(tmp_path / "logs") as launcher:
            assert launcher.env["ROS_DOMAIN_ID"] == str(domain)
            assert launcher.env["ROS_STATIC_PEERS"] == os.environ["ROS_STATIC_PEERS"]
            for spec in specs:
                exe = netns.prefix(side[spec.name]) + resolve_executable(spec.executable)
                launcher.start(ProcessSpec(spec.name, exe[0], exe[1:] + list(spec.args)))
            # the clock starts paused; the monitor un-pauses it once it has matched the
            # controller's status publisher: the short sequence ends ~0.2 s of wall time after
            # tick 0, and a monitor still discovering over UDP missed the final (volatile)
            # status and waited out its timeout
            monitor = netns.prefix("b") + [sys.executable, "-c", MONITOR, str(domain), "45"]
            launcher.start(ProcessSpec("monitor", monitor[0], monitor[1:]))
            deadline = time.monotonic() + 300.0
            while "monitor" not in launcher.poll_failures():
                # the clock may end the run by itself (exit 0) once the sequence is done
                failed = {n: c for n, c in launcher.poll_failures().items() if c != 0}
                assert not failed, f"{failed}: {launcher.log_tail(next(iter(failed)))}"
                assert time.monotonic() < deadline, "monitor did not finish"
                time.sleep(0.2)
            code = launcher.poll_failures()["monitor"]
            assert code == 0, "".join(
                launcher.log_tail(n)
                for n in ("monitor", "sim_clock", "grasp_controller", "recorder")
            )
            assert launcher.stop("recorder") == 0, launcher.log_tail("recorder")
            launcher.stop_all()
    finally:
        release_domain_id(domain)
    bag = tmp_path / "bag"
    from soft_gripper_ros.bag.reader import BagReader

    with BagReader(bag) as reader:
        topics = reader.topics
        counts = {name: info.message_count for name, info in topics.items()}
    missing = sorted(set(bench_topics()) - set(topics))
    assert not missing, f"topics missing from the bag: {missing}"
    # data crossed both ways: sensors (A) reached the recorder in B, and the plant in A
    # followed the controller's (B) valve commands until the fingers touched the sphere
    for topic in ("/sensors/pressure/p1", "/egripper/joint_states", "/valves/p1/set_pressure"):
        assert counts[topic] > 0, (topic, counts)
    status = _last_status(bag)
    assert status.get("sequence") == SHORT_SEQUENCE and status.get("outcome") == "grasped", status
    assert netns.stats("b")["rx"] > 0 and netns.stats("b")["tx"] > 0
