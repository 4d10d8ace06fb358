"""CPU of one cross-process message per QoS profile: a ping-pong of a small DiagnosticStatus
between two processes on EventsExecutors (prints figures; session 12).

    .venv/bin/python bench/bench_qos_pingpong.py

Each round: the publisher process publishes one message, the subscriber process takes it and
publishes an empty echo, the publisher takes the echo. Printed per profile: CPU per round on
each side (``time.process_time``, every thread) and the wall time of a round. Localhost only,
a private ROS_DOMAIN_ID (soft_gripper_ros.sim.domain.ros_env). Figures, not assertions.
"""

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
from soft_gripper_ros.sim.domain import ros_env  # noqa: E402 - after the path

N = 3000
"""Rounds per profile."""


def qos(name):
    """The profiles compared: the bench's own two (soft_gripper_ros.nodes.lockstep_ros) and
    variations of one policy each."""
    from rclpy.qos import DurabilityPolicy as D
    from rclpy.qos import LivelinessPolicy as L
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy as R

    from soft_gripper_ros.nodes.lockstep_ros import COMMAND_QOS, LOCKSTEP_QOS

    def profile(depth, reliability, durability, liveliness=L.AUTOMATIC):
        return QoSProfile(
            depth=depth, reliability=reliability, durability=durability, liveliness=liveliness
        )

    return {
        "sync": LOCKSTEP_QOS,  # depth 1000, reliable, transient local, manual by topic
        "tl1000_auto": profile(1000, R.RELIABLE, D.TRANSIENT_LOCAL),
        "vol1000": profile(1000, R.RELIABLE, D.VOLATILE),
        "vol100": COMMAND_QOS,  # depth 100, reliable, volatile
        "tl100_manual": profile(100, R.RELIABLE, D.TRANSIENT_LOCAL, L.MANUAL_BY_TOPIC),
        "be10": profile(10, R.BEST_EFFORT, D.VOLATILE),
    }[name]


def main():
    role, name = sys.argv[1], sys.argv[2]
    import rclpy
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.experimental import EventsExecutor
    from std_msgs.msg import Empty

    rclpy.init()
    node = rclpy.create_node(f"q_{role}")
    ex = EventsExecutor()
    ex.add_node(node)
    got = [0]
    if role == "pub":
        pub = node.create_publisher(DiagnosticStatus, "/q/data", qos(name))
        back = node.create_subscription(
            Empty, "/q/back", lambda m: got.__setitem__(0, got[0] + 1), qos("vol100")
        )
        while pub.get_subscription_count() == 0 or back.get_publisher_count() == 0:
            ex.spin_once(timeout_sec=0.05)
        time.sleep(0.5)
        msg = DiagnosticStatus(
            name="recorder",
            message="recorder",
            hardware_id="12345",
            values=[KeyValue(key="@counts", value="/a=1;/b=2;/c=33")],
        )
        c0 = time.process_time()
        w0 = time.perf_counter()
        for i in range(N):
            pub.publish(msg)
            target = i + 1
            while got[0] < target:  # ping-pong: wait for the echo
                ex.spin_once(timeout_sec=1.0)
        c1 = time.process_time()
        w1 = time.perf_counter()
        print(
            f"{name:14s} pub+take-echo {1e6 * (c1 - c0) / N:7.1f} us CPU/round (pub side), round trip {1e6 * (w1 - w0) / N:7.1f} us wall",
            flush=True,
        )
    else:
        back = node.create_publisher(Empty, "/q/back", qos("vol100"))
        e = Empty()
        n = [0]

        def cb(m):
            n[0] += 1
            back.publish(e)

        node.create_subscription(DiagnosticStatus, "/q/data", cb, qos(name))
        c0 = None
        while n[0] < N:
            ex.spin_once(timeout_sec=1.0)
            if n[0] == 1 and c0 is None:
                c0 = time.process_time()
        c1 = time.process_time()
        print(f"{name:14s} sub side {1e6 * (c1 - c0) / N:7.1f} us CPU/round", flush=True)
    rclpy.shutdown()


if __name__ == "__main__" and len(sys.argv) > 2:
    main()
elif __name__ == "__main__":
    env = {**ros_env().env, "PYTHONPATH": str(ROOT)}
    for name in ["sync", "tl1000_auto", "vol1000", "vol100", "tl100_manual", "be10", "sync"]:
        procs = [
            subprocess.Popen([sys.executable, __file__, role, name], env=env)
            for role in ("sub", "pub")
        ]
        try:
            for proc in reversed(procs):
                proc.wait(120)
        finally:  # ours, by PID, also when a round hangs
            for proc in procs:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
