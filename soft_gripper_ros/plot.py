"""Plot a bench bag: line pressures (transducers), segment angles, tension, over simulated time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.models.constants import P_ATM_PA


def bag_series(bag_dir: Path) -> dict[str, np.ndarray]:
    """Time series of a bench bag (times in s from the bag start).

    :returns: ``t_p`` / ``p_kpa`` (n, channels) gauge line pressure measured by the transducers
        (``/sensors/pressure/<ch>``, aligned on the samples of the first channel), ``channels``,
        ``t_q`` / ``angle_deg`` (n, 9), ``names``, ``t_f`` / ``tension_n``.
    """
    t_q, q, t_f, f = [], [], [], []
    names: list[str] = []
    per_channel: dict[str, list[tuple[float, float]]] = {}
    prefix = "/sensors/pressure/"
    with BagReader(bag_dir) as reader:
        pressure_topics = sorted(t for t in reader.topics if t.startswith(prefix))
        topics = [*pressure_topics, "/egripper/joint_states", "/sensors/tension"]
        present = [t for t in topics if t in reader.topics]
        for m in reader.decoded_messages(present):
            t = m.log_time_ns * 1e-9
            if m.topic.startswith(prefix):
                per_channel.setdefault(m.topic[len(prefix) :], []).append(
                    (t, (m.message.fluid_pressure - P_ATM_PA) / 1e3)
                )
            elif m.topic == "/egripper/joint_states":
                names = list(m.message.name)
                t_q.append(t)
                q.append(np.degrees(np.asarray(m.message.position)))
            else:
                t_f.append(t)
                f.append(m.message.wrench.force.z)
    channels = list(per_channel)
    n = min((len(v) for v in per_channel.values()), default=0)
    t_p = [per_channel[channels[0]][i][0] for i in range(n)] if channels else []
    p = [[per_channel[ch][i][1] for ch in channels] for i in range(n)]
    return {
        "t_p": np.asarray(t_p),
        "p_kpa": np.asarray(p),
        "channels": np.asarray(channels),
        "t_q": np.asarray(t_q),
        "angle_deg": np.asarray(q),
        "names": np.asarray(names),
        "t_f": np.asarray(t_f),
        "tension_n": np.asarray(f),
    }


def plot_bag(bag_dir: Path, png_path: Path) -> Path:
    """Write the three-panel plot of a bench bag to ``png_path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = bag_series(Path(bag_dir))
    fig, axes = plt.subplots(3, 1, figsize=(11, 8.5), sharex=True)
    if s["p_kpa"].size:
        for i, ch in enumerate(s["channels"]):
            axes[0].plot(s["t_p"], s["p_kpa"][:, i], label=str(ch), lw=0.8)
    axes[0].set_ylabel("line pressure [kPa gauge]")
    axes[0].legend(loc="upper right", fontsize=8)
    if s["angle_deg"].size:
        for i, name in enumerate(s["names"]):
            if str(name).startswith("f0_"):
                axes[1].plot(s["t_q"], s["angle_deg"][:, i], label=str(name), lw=0.8)
    axes[1].set_ylabel("finger 0 segment angle [deg]")
    axes[1].legend(loc="upper right", fontsize=8)
    if s["tension_n"].size:
        axes[2].plot(s["t_f"], s["tension_n"], lw=0.6, color="k")
    axes[2].set_ylabel("tension sensor [N]")
    axes[2].set_xlabel("simulated time [s]")
    fig.suptitle("E-Gripper bench (001_48d883bd2c40a80c.txt): response-time test, load test")
    fig.tight_layout()
    png_path = Path(png_path)
    png_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png_path, dpi=110)
    plt.close(fig)
    return png_path
