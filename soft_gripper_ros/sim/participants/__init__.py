"""Bench participants: pure classes that declare their ports and step from their inputs.

* :mod:`.ports` — port declarations and the plain values on them.
* :mod:`.base` — the :class:`~.base.Participant` contract.
* :mod:`.valve_bank`, :mod:`.egripper_plant`, :mod:`.bench_sensors`, :mod:`.grasp_controller` —
  the E-Gripper bench.
* :mod:`.grippers` — which participants each gripper is built from.
"""
