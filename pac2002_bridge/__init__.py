"""Bags and offline replay for the PAC2002 tire node (pac2002_ros).

    pac2002_bridge.bags    write_bag / read_bag / read_raw / bag_topics (rosbag2 via rosbags)
    pac2002_bridge.core    TireCore: the node's serving logic without a node
    pac2002_bridge.offline replay(): a bag through TireCore (pac2002-replay)
    pac2002_bridge.comparison compare(): topic-by-topic bag comparison (pac2002-compare)
    pac2002_bridge.api     replay() / compare() for regression tests (re-exported here)
    pac2002_bridge.cli     pac2002-replay, pac2002-compare

Importing the package is cheap: the names below load their modules on first use, and
nothing here imports rclpy.node. See docs/replay.md.
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "replay": "api", "compare": "api", "ReplayResult": "api", "Comparison": "api",
    "ReplayError": "api", "Difference": "api", "TopicComparison": "api",
    "TireCore": "core", "StartupError": "core", "ParameterError": "core",
    "BagError": "bags", "write_bag": "bags", "read_bag": "bags", "read_raw": "bags",
    "bag_topics": "bags",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'pac2002_bridge' has no attribute '{name}'")
    value = getattr(importlib.import_module(f"{__name__}.{mod}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
