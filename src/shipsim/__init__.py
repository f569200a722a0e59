"""shipsim: an open ship manoeuvring simulator with a GNC autopilot, ROS 2-compatible nodes and a web API.

Frames, signs and units are defined once in :mod:`shipsim.conventions` (see docs/conventions.md).
"""

__version__ = "0.1.0"
