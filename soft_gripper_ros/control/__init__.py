"""Grasp control, pure (no rclpy): sequences as data, the sequencer state machine, metrics.

Modules: :mod:`types` (Measurements, ValveCommands), :mod:`sequences` (schema/loader of
``config/sequences.yaml``), :mod:`sequencer` (GraspSequencer), :mod:`outcomes` (Phase, Outcome,
Status, ResultRow), :mod:`runners` (step behaviour), :mod:`detectors` (contact/stall),
:mod:`metrics` (response time, linear fit).
"""
