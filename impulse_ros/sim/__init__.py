"""
The simulated table, without ROS: puck physics, a striker's command gate, a camera tracker.

:class:`SimulatedPuck` plays strikes and slides with the mechanics' own models;
:class:`CommandGate` pairs and vets striker commands as a real striker driver
must; :class:`Tracker` turns the true pose into what a camera tracker reports.
The ``sim_puck`` node wires them to topics and timers.
"""
from .commands import CommandGate, Refusal, StrikeRequest
from .puck import SimulatedPuck
from .tracker import Tracker

__all__ = ['CommandGate', 'Refusal', 'SimulatedPuck', 'StrikeRequest', 'Tracker']
