"""Tests of the emulated bench valves (devices/valves.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from soft_gripper_ros.devices.status import OK, WARN
from soft_gripper_ros.devices.valves import (
    DirectionalValveParams,
    PortState,
    ProportionalPressureValve,
    ProportionalValveParams,
    SolenoidDirectionalValve,
    ValveChannel,
    ValveChannelParams,
    ValveConfigError,
    load_valve_channels,
)
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.models.integrators import integrate_rk4
from soft_gripper_ros.models.pneumatics import (
    chamber_pressure_rate_pa_s,
    orifice_mass_flow_kg_s,
    series_area_m2,
)

CONFIG = Path(__file__).resolve().parents[1] / "config" / "egripper.yaml"
DT = 0.002


def source_valve(**kwargs: float) -> ProportionalPressureValve:
    base = {"feed_model": "regulated_source", "deadband_pa": 0.0, "resolution_pa": 0.0}
    return ProportionalPressureValve(ProportionalValveParams(**{**base, **kwargs}))


def test_first_order_response_closed_form() -> None:
    tau = 0.02
    valve = source_valve(time_constant_s=tau)
    assert valve.write(100e3) is None
    for k in range(1, 51):
        valve.step(DT, P_ATM_PA)
        expected = 100e3 * (1 - math.exp(-k * DT / tau))
        assert valve.read().reference_gauge_pa == pytest.approx(expected, rel=1e-9)
    port = valve.port()
    assert (
        port.source_pressure_pa
        == port.sink_pressure_pa
        == pytest.approx(P_ATM_PA + valve.read().reference_gauge_pa)
    )


def test_rate_limit() -> None:
    valve = source_valve(time_constant_s=0.0, rate_limit_pa_s=1.0e6)
    valve.write(100e3)
    values = []
    for _ in range(60):
        valve.step(DT, P_ATM_PA)
        values.append(valve.read().reference_gauge_pa)
    np.testing.assert_allclose(values[:49], 2e3 * np.arange(1, 50), rtol=1e-12)
    assert values[-1] == pytest.approx(100e3)


def test_deadband_and_resolution() -> None:
    valve = source_valve(time_constant_s=0.0, deadband_pa=500.0, resolution_pa=100.0)
    valve.write(50_040.0)  # quantised to 50 000
    valve.step(DT, P_ATM_PA)
    assert valve.read().reference_gauge_pa == pytest.approx(50_000.0)
    valve.write(50_400.0)  # change below the deadband: not followed
    valve.step(DT, P_ATM_PA)
    assert valve.read().reference_gauge_pa == pytest.approx(50_000.0)
    valve.write(50_600.0)  # above: followed all the way
    valve.step(DT, P_ATM_PA)
    assert valve.read().reference_gauge_pa == pytest.approx(50_600.0)


@pytest.mark.parametrize(
    ("bad", "text"),
    [
        (float("nan"), "set_pressure_gauge_pa=nan must be in [0, 300000]"),
        (-1.0, "set_pressure_gauge_pa=-1.0 must be in [0, 300000]"),
        (4.0e5, "set_pressure_gauge_pa=400000.0 must be in [0, 300000]"),
        ("50", "set_pressure_gauge_pa='50' must be a number"),
    ],
)
def test_rejected_setpoint_keeps_previous_and_warns(bad: object, text: str) -> None:
    channel = ValveChannel(ValveChannelParams(), "p2")
    assert channel.write_setpoint(60e3)
    assert channel.status().level == OK
    assert not channel.write_setpoint(bad)  # type: ignore[arg-type]
    status = channel.status()
    assert status.level == WARN
    assert "p2" in status.message and text in status.message
    assert channel.read().setpoint_gauge_pa == 60e3
    assert channel.write_setpoint(70e3)
    assert channel.status().level == OK


def test_rejected_directional_and_line_pressure() -> None:
    channel = ValveChannel()
    assert not channel.write_directional(1)  # type: ignore[arg-type]
    assert "directional_charge=1 must be a bool" in channel.status().message
    assert channel.read().charge_commanded is False
    channel.write_directional(True)
    channel.step(DT, float("nan"))
    assert channel.status().level == WARN
    assert "line_pressure_pa=nan" in channel.status().message
    assert channel.read().line_pressure_pa == P_ATM_PA


def test_directional_delay_and_cancel() -> None:
    valve = SolenoidDirectionalValve(DirectionalValveParams(switching_delay_s=0.007))
    valve.write(True)
    active = []
    for _ in range(5):
        valve.step(DT)
        active.append(valve.charge_active)
    assert active == [False, False, False, True, True]
    valve.write(False)
    valve.step(DT)
    valve.write(True)  # back to the current state before the switch: cancelled
    for _ in range(5):
        valve.step(DT)
        assert valve.charge_active
    instant = SolenoidDirectionalValve(DirectionalValveParams(switching_delay_s=0.0))
    instant.write(True)
    assert instant.charge_active


def test_directional_ports_series_and_vent() -> None:
    valve = SolenoidDirectionalValve(
        DirectionalValveParams(switching_delay_s=0.0, flow_area_m2=1e-6, exhaust_area_m2=3e-6)
    )
    upstream = PortState(5e5, 2e-6, P_ATM_PA, 1e-6)
    vent = valve.port(upstream)
    assert vent.source_area_m2 == 0.0
    assert vent.sink_pressure_pa == P_ATM_PA and vent.sink_area_m2 == 3e-6
    valve.write(True)
    charge = valve.port(upstream)
    assert charge.source_pressure_pa == 5e5
    assert charge.source_area_m2 == pytest.approx(1 / math.sqrt(1 / 4e-12 + 1 / 1e-12))
    assert charge.sink_area_m2 == pytest.approx(1e-6 / math.sqrt(2))


def test_line_regulator_openings() -> None:
    params = ProportionalValveParams(
        feed_model="line_regulator",
        time_constant_s=0.0,
        spool_time_constant_s=0.0,
        proportional_band_pa=10e3,
        deadband_pa=1e3,
        resolution_pa=0.0,
    )
    valve = ProportionalPressureValve(params)
    valve.write(100e3)
    valve.step(DT, P_ATM_PA + 95e3)  # 5 kPa low: half open supply
    port = valve.port()
    assert port.source_pressure_pa == pytest.approx(P_ATM_PA + 4e5)
    assert port.source_area_m2 == pytest.approx(0.5 * params.flow_area_m2)
    assert port.sink_area_m2 == 0.0
    valve.step(DT, P_ATM_PA + 100.5e3)  # inside the deadband: both closed
    assert valve.port().source_area_m2 == 0.0 and valve.port().sink_area_m2 == 0.0
    valve.step(DT, P_ATM_PA + 106e3)  # 6 kPa high: exhaust (6 - 1) / 10 open
    assert valve.port().sink_area_m2 == pytest.approx(0.5 * params.exhaust_area_m2)
    assert valve.port().sink_pressure_pa == P_ATM_PA


def _response_time(feed_model: str, set_gauge_pa: float) -> float:
    """Fixed-volume chamber behind a channel and a thin inlet: time to 90 % of p_set."""
    params = ValveChannelParams(
        proportional=ProportionalValveParams(feed_model=feed_model),
        directional=DirectionalValveParams(switching_delay_s=0.0),
    )
    channel = ValveChannel(params)
    channel.write_setpoint(set_gauge_pa)
    channel.write_directional(True)
    volume, inlet = 1.5e-5, 6.4e-8
    p = np.array([P_ATM_PA])
    for k in range(1, 2000):
        channel.step(DT, float(p[0]))
        port = channel.port()
        a_src = float(series_area_m2(port.source_area_m2, inlet))
        a_snk = float(series_area_m2(port.sink_area_m2, inlet))

        def f(
            t: float,
            x: np.ndarray,
            port: PortState = port,
            a_src: float = a_src,
            a_snk: float = a_snk,
        ) -> np.ndarray:
            q = orifice_mass_flow_kg_s(port.source_pressure_pa, x, a_src) - orifice_mass_flow_kg_s(
                x, port.sink_pressure_pa, a_snk
            )
            return chamber_pressure_rate_pa_s(x, volume, 0.0, q)

        p = integrate_rk4(f, 0.0, p, DT, 2.5e-4)
        if p[0] - P_ATM_PA >= 0.9 * set_gauge_pa:
            return k * DT
    raise AssertionError("no response")


def test_feed_models_give_the_two_response_shapes() -> None:
    """Table 2 shape: line_regulator time ~ proportional to p; regulated_source ~ constant."""
    # measured with this setup: line 46/92/136/182/226 ms, source 144/192/224/246/266 ms
    line = [_response_time("line_regulator", p) for p in (30e3, 90e3, 150e3)]
    source = [_response_time("regulated_source", p) for p in (30e3, 90e3, 150e3)]
    assert line[2] / line[0] > 4.0  # Table 2: 321 / 66 = 4.9
    assert line[1] - line[0] == pytest.approx(line[2] - line[1], rel=0.15)  # ~linear
    assert source[2] / source[0] < 2.0
    assert source[1] - source[0] > 1.5 * (source[2] - source[1])  # saturating
    assert source[0] > line[0]  # a source at p_set fills slower than the choked line


def test_config_parses_and_rejects_bad_values() -> None:
    section = yaml.safe_load(CONFIG.read_text())["valves"]
    channels = load_valve_channels(section)
    assert set(channels) == {"p1", "p2", "p3", "load"}
    assert channels["p1"].proportional.feed_model == "main_stage"
    assert channels["load"].proportional.time_constant_s == pytest.approx(0.05)
    assert channels["p1"].proportional.rate_limit_pa_s == math.inf
    with pytest.raises(ValveConfigError, match=r"valves\.p1\.proportional\.deadband_pa=-1"):
        load_valve_channels({"p1": {"proportional": {"deadband_pa": -1}}})
    with pytest.raises(ValveConfigError, match=r"valves\.p9: unknown channel"):
        load_valve_channels({"p9": {}})
    with pytest.raises(ValveConfigError, match=r"valves\.p1\.directional\.delay: unknown key"):
        load_valve_channels({"p1": {"directional": {"delay": 1.0}}})


@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({"feed_model": "magic"}, "feed_model='magic'"),
        ({"max_setpoint_gauge_pa": 5e5}, "max_setpoint_gauge_pa=500000.0 must be in (0, 400000]"),
        ({"flow_area_m2": 0.0}, "flow_area_m2=0.0"),
    ],
)
def test_constructor_raises_on_bad_config(kwargs: dict, text: str) -> None:
    with pytest.raises(ValveConfigError, match=text.replace("(", r"\(").replace("]", r"\]")):
        ProportionalValveParams(**kwargs)


def test_iso6358_conductance_replaces_areas() -> None:
    params = ProportionalValveParams(sonic_conductance_m3_s_pa=2e-9)
    assert params.supply_area_m2 == pytest.approx(1.0e-6, rel=0.02)
    assert params.relief_area_m2 == params.supply_area_m2


def test_channel_vents_when_not_charging() -> None:
    channel = ValveChannel()
    channel.write_setpoint(100e3)
    channel.step(DT, P_ATM_PA)
    port = channel.port()
    assert port.source_area_m2 == 0.0 and port.sink_pressure_pa == P_ATM_PA
    assert port.sink_area_m2 > 0.0
    assert channel.status().values["channel"] == "p1"


def test_numpy_scalars_are_accepted() -> None:
    channel = ValveChannel()
    assert channel.write_setpoint(np.int64(50_000))
    assert channel.write_setpoint(np.float32(60_000.0))
    assert channel.write_directional(np.bool_(True))
    assert channel.read().charge_commanded is True
