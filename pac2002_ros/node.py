"""ROS 2 node serving the PAC2002 tire model: wheel states in, tire wrenches out.

Entry point `pac2002_node = pac2002_ros.node:main`. Message layouts are handled by
`msg_adapters`; the model is `pac2002_ros.tire.Tire`. Topic names are relative (push the
node into a namespace with `-r __ns:=/vehicle`), except `/diagnostics`.

Layouts (parameter `input_layout`)
    per_wheel   (default) for every wheel <name> of `wheels`:
                  in   wheels/<name>/odom  nav_msgs/Odometry of the wheel body
                       wheels/<name>/road  geometry_msgs/PoseStamped, optional: the latest
                                            valid one is used, else the flat road
                                            z = road.default_height
                One Tire (N = 1) per wheel, stepped when that wheel's odom arrives.
    aggregated    in   wheel_states   sensor_msgs/MultiDOFJointState (joint names = wheels)
                       road_contacts  sensor_msgs/MultiDOFJointState, optional (transforms =
                                       road poses, latest per name used, else flat road)
                One Tire with N wheels, stepped once per wheel_states message.
Outputs, per wheel, stamped with the input's header stamp:
    wheels/<name>/wrench          geometry_msgs/WrenchStamped: force of the road on the wheel
                                  and torque about the wheel centre, in the input header.frame_id
    wheels/<name>/contact_wrench  WrenchStamped: W-axis Fx, Fy, Fz / Mx, My, Mz at the contact
                                  point, frame_id '<name>_contact' (no TF is broadcast for it)
    wheels/<name>/slip            std_msgs/Float64MultiArray, layout in msg_adapters
    /diagnostics                  diagnostic_msgs/DiagnosticArray every `diagnostics_period` s
                                  (steady clock), one status per wheel + one for the node

dt is the difference of a wheel's consecutive accepted header stamps (integer ns), never
now(). The first message of a wheel (and the first after a stamp went backwards) is stepped
with dt = 0, which initialises the transient states at the steady state of that input;
dt > max_dt re-initialises as well (the Tire's rule). Both count as state resets.

Bad input never crashes the node and never puts NaN on the wire. What is published:
    rejected input -> all three outputs of that wheel with every value 0.0 (wrench frame =
        the input frame_id, slip in_contact = 0), counted as `rejected` with its reason.
        Rejected: NaN/inf in pose or twist, zero/unnormalised quaternion, a stamp equal to
        (repeating) or older than (going backwards) the wheel's last accepted stamp, a wheel
        missing from wheel_states, a road frame_id differing from the wheel's frame_id,
        input the model cannot use (e.g. a wheel lying flat on the road). A rejected input
        does not step the model; after a backwards stamp the next input re-initialises.
    rejected road message -> dropped (the previous road or the flat road stays), counted.
    unknown joint name in wheel_states -> ignored, counted in the node status.
    wheel in the air -> the model's output, which is 0 (Fz = 0), counted as `airborne`.
    |Vx| < VXLOW, Vx < 0 -> the model's output (it handles standstill and reverse rolling),
        counted as `low_speed` / `reversing` (informational, status stays OK).
    non-finite model output (should not happen) -> the wheel's outputs all 0.0, counted as
        `nonfinite_replaced` (status WARN).
"""
from __future__ import annotations

import math
import re
import sys
import threading
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.qos_overriding_options import QoSOverridingOptions
from sensor_msgs.msg import MultiDOFJointState
from std_msgs.msg import Float64MultiArray

import msg_adapters as ma

from . import resources
from .params import SCALING_FACTORS
from .tire import Tire, WheelInput

NODE_NAME = "pac2002"
DEFAULT_WHEELS = ["fl", "fr", "rl", "rr"]
LAYOUTS = ("per_wheel", "aggregated")
STAMP_REPEATS = "stamp repeats the previous one"
STAMP_BACKWARDS = "stamp went backwards"
VALID_USE_MODES = frozenset((0, 1, 2, 3, 4, 11, 12, 13, 14, 15, 21, 22, 23, 24, 25))
PRESSURE_MAX = 1e7          # [Pa]
FRICTION_MAX = 10.0

SCALING_DESCRIPTIONS = {
    "LFZO": "nominal (rated) load", "LIP": "nominal inflation pressure",
    "LCZ": "vertical stiffness", "LCX": "shape factor Cx", "LMUX": "peak friction mu_x",
    "LEX": "curvature factor Ex", "LKX": "longitudinal slip stiffness Kx",
    "LHX": "horizontal shift SHx", "LVX": "vertical shift SVx",
    "LGAX": "inclination factor for Fx", "LCY": "shape factor Cy",
    "LMUY": "peak friction mu_y", "LEY": "curvature factor Ey",
    "LKY": "cornering stiffness Ky", "LHY": "horizontal shift SHy",
    "LVY": "vertical shift SVy", "LGAY": "inclination factor for Fy",
    "LKG": "camber stiffness", "LTR": "peak of the pneumatic trail",
    "LRES": "offset of the residual torque Mzr", "LGAZ": "inclination factor for Mz",
    "LMX": "overturning couple stiffness", "LVMX": "overturning couple vertical shift",
    "LMY": "rolling resistance moment", "LXAL": "alpha influence on Fx(kappa)",
    "LYKA": "kappa influence on Fy(alpha)", "LVYKA": "kappa-induced ply-steer Fy",
    "LS": "moment arm of Fx (Mz)", "LSGKP": "longitudinal relaxation length",
    "LSGAL": "lateral relaxation length", "LGYR": "gyroscopic torque",
}
SHIFT_FACTORS = frozenset({"LHX", "LVX", "LHY", "LVY", "LVYKA", "LVMX", "LRES"})
POSITIVE_FACTORS = frozenset({"LFZO", "LIP", "LCZ", "LSGKP", "LSGAL"})   # divisors: > 0


def scaling_range(name: str) -> tuple[float, float]:
    """Allowed range of a scaling factor parameter (enforced by the descriptor)."""
    if name in SHIFT_FACTORS:
        return -10.0, 10.0
    if name in POSITIVE_FACTORS:
        return 0.01, 10.0
    return 0.0, 10.0


class StartupError(RuntimeError):
    """A configuration the node cannot start with (one line, shown by main)."""


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return text or type(e).__name__


def _stats_value(tire, key: str) -> int:
    """A counter of tire.stats (a dict, or an object with attributes)."""
    s = tire.stats
    if isinstance(s, dict):
        return int(s.get(key, 0))
    return int(getattr(s, key, 0))


_COUNTERS = ("inputs", "rejected", "clipped", "resets", "airborne", "low_speed", "reversing",
             "nonfinite_replaced")


class _Wheel:
    """Per-wheel bookkeeping: publishers, stamps, road, counters."""

    def __init__(self, index: int, name: str, side: str):
        self.index, self.name, self.side = index, name, side
        self.contact_frame = f"{name}_contact"
        self.tire: Tire | None = None
        self.last_ns: int | None = None       # last accepted (stepped) stamp
        self.reinit = False
        self.road: ma.RoadPlane | None = None
        self.road_frame = ""
        self.prev_rx_ns: int | None = None    # last received stamp (for gap statistics)
        self.last_reason = ""
        self.total = dict.fromkeys(_COUNTERS, 0)
        self.new_window()

    def new_window(self):
        self.window = dict.fromkeys(_COUNTERS, 0)
        self.reasons: dict[str, int] = {}
        self.max_gap_ns = 0

    def count(self, key: str, n: int = 1):
        self.window[key] += n
        self.total[key] += n

    def received(self, stamp_ns: int):
        self.count("inputs")
        if self.prev_rx_ns is not None and stamp_ns > self.prev_rx_ns:
            self.max_gap_ns = max(self.max_gap_ns, stamp_ns - self.prev_rx_ns)
        self.prev_rx_ns = stamp_ns

    def reject(self, reason: str):
        self.count("rejected")
        self.reasons[reason] = self.reasons.get(reason, 0) + 1
        self.last_reason = reason


class Pac2002Node(Node):
    """PAC2002 tire model node (see the module docstring for topics and behaviour)."""

    def __init__(self, node_name: str = NODE_NAME, **kwargs):
        super().__init__(node_name, **kwargs)
        try:
            self._setup()
        except Exception:
            self.destroy_node()
            raise

    # ------------------------------------------------------------------ set-up
    def _setup(self):
        self.executor_name = ""
        self._lock = threading.Lock()
        self._pending_scaling: dict[str, float] = {}
        self._pending_pressure: float | None = None
        self._pending_friction: np.ndarray | None = None
        self._read_only: set[str] = set()
        self._declare_static()
        self._build_tires()
        self._declare_dynamic()
        self._warn_unknown_overrides()
        self._node_window = {"unknown_wheel_names": 0, "rejected": 0}
        self._node_total = {"unknown_wheel_names": 0, "parameter_updates": 0}
        self._node_last_reason = ""
        self._window_start = time.monotonic()
        self._create_interfaces()
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._store_parameters)
        self.get_logger().info(
            f"PAC2002 tire '{self._tir_path}' (USE_MODE {self._use_mode_used}), "
            f"{self._layout} layout, wheels {', '.join(w.name for w in self._wheels)}")

    def _ro(self, name, value, description, **kw):
        self._read_only.add(name)
        d = ParameterDescriptor(description=description, read_only=True, **kw)
        return self.declare_parameter(name, value, d).value

    def _declare_static(self):
        try:
            default_tir = str(resources.default_tir_path())
        except OSError:
            default_tir = ""
        tir = self._ro("tire_property_file", default_tir,
                       "PAC2002 .tir property file (absolute, or a file name of the shipped "
                       "config directory; empty: the shipped default)")
        wheels = list(self._ro("wheels", DEFAULT_WHEELS,
                               "wheel names: topics wheels/<name>/..., joint names in the "
                               "aggregated layout"))
        if not wheels:
            raise StartupError("parameter 'wheels' must name at least one wheel")
        for w in wheels:
            if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", w):
                raise StartupError(f"parameter 'wheels': '{w}' is not a valid name "
                                   "(letters, digits, '_', starting with a letter)")
        if len(set(wheels)) != len(wheels):
            raise StartupError(f"parameter 'wheels' has duplicate names: {wheels}")
        sides = [s.lower() for s in self._ro(
            "wheel_sides", [("left", "right")[i % 2] for i in range(len(wheels))],
            "mounting side of each wheel, 'left' or 'right' (same length as wheels)")]
        if len(sides) != len(wheels) or any(s not in ("left", "right") for s in sides):
            raise StartupError(f"parameter 'wheel_sides' must list 'left'/'right' once per "
                               f"wheel ({len(wheels)}), got {sides}")
        use_mode = self._ro("use_mode", -1, "USE_MODE override (0-4, 11-15, 21-25; negative: "
                            "mirrored); -1: the file's USE_MODE")
        if use_mode != -1 and abs(use_mode) not in VALID_USE_MODES:
            raise StartupError(f"parameter 'use_mode' must be -1 (from the file) or one of 0-4, "
                               f"11-15, 21-25 (negative: mirrored), got {use_mode}")
        layout = self._ro("input_layout", "per_wheel",
                          "'per_wheel' (wheels/<name>/odom) or 'aggregated' (wheel_states)")
        if layout not in LAYOUTS:
            raise StartupError(f"parameter 'input_layout' must be one of {LAYOUTS}, got '{layout}'")
        self._twist_in_child = bool(self._ro(
            "twist_in_child_frame", True,
            "true: twists are in the wheel body frame (nav_msgs child_frame_id); "
            "false: already in header.frame_id"))
        height = self._ro("road.default_height", 0.0,
                          "height z of the flat road used while no road message arrived [m]")
        max_dt = self._ro("max_dt", 0.1, "a stamp gap above this [s] re-initialises the "
                          "transient states")
        period = self._ro("diagnostics_period", 1.0, "period of /diagnostics [s] (steady clock)")
        for name, v in (("road.default_height", height), ("max_dt", max_dt),
                        ("diagnostics_period", period)):
            if not math.isfinite(v):
                raise StartupError(f"parameter '{name}' must be finite, got {v}")
        if not max_dt > 0.0:
            raise StartupError(f"parameter 'max_dt' must be > 0, got {max_dt}")
        if not period > 0.0:
            raise StartupError(f"parameter 'diagnostics_period' must be > 0, got {period}")
        self._tir_path = self._resolve_tir(tir)
        self._wheel_names, self._sides = wheels, sides
        self._use_mode = None if use_mode == -1 else int(use_mode)
        self._layout, self._max_dt, self._diag_period = layout, float(max_dt), float(period)
        self._flat = ma.flat_road(height)

    @staticmethod
    def _resolve_tir(tir: str) -> str:
        from pathlib import Path
        if not tir:
            try:
                return str(resources.default_tir_path())
            except OSError as e:
                raise StartupError(f"no tire_property_file given and {_one_line(e)}") from None
        p = Path(tir).expanduser()
        if not p.is_absolute() and not p.exists():
            try:
                shipped = resources.config_dir() / tir
            except OSError:
                shipped = None
            if shipped is not None and shipped.is_file():
                p = shipped
        if not p.is_file():
            raise StartupError(f"tire_property_file '{tir}': no such file")
        return str(p)

    def _build_tires(self):
        n = len(self._wheel_names)
        self._wheels = [_Wheel(i, w, s) for i, (w, s) in enumerate(zip(self._wheel_names,
                                                                        self._sides))]
        self._index = {w.name: w for w in self._wheels}
        try:
            if self._layout == "per_wheel":
                for w in self._wheels:
                    w.tire = Tire(self._tir_path, sides=[w.side], use_mode=self._use_mode,
                                  max_dt=self._max_dt)
                self._tires = [w.tire for w in self._wheels]
            else:
                self._tire = Tire(self._tir_path, sides=self._sides, use_mode=self._use_mode,
                                  max_dt=self._max_dt)
                self._tires = [self._tire]
        except Exception as e:
            raise StartupError(f"tire_property_file '{self._tir_path}': {_one_line(e)}") from None
        t0 = self._tires[0]
        self._use_mode_used = getattr(t0, "use_mode", "?")
        try:
            self._vxlow = float(t0.params(0).p.get("VXLOW", 1.0))
        except Exception:
            self._vxlow = 1.0
        self._mu = np.ones(n)

    def _declare_dynamic(self):
        n = len(self._wheels)
        fric = self.declare_parameter("road.friction", [1.0] * n, ParameterDescriptor(
            description="road friction scale per wheel (multiplies LMUX and LMUY), "
                        f"0..{FRICTION_MAX}, one value per wheel",
            additional_constraints=f"{n} finite values in [0, {FRICTION_MAX}]")).value
        self._check_friction(fric, startup=True)
        self._pending_friction = np.array(list(fric), float)

        file_scaling = self._tires[0].scaling
        self._ranges = {}
        for name in SCALING_FACTORS:
            default = float(file_scaling[name])
            lo, hi = scaling_range(name)
            if not lo <= default <= hi:             # the file's own value is always allowed
                self.get_logger().warn(f"{name} = {default} of the property file is outside "
                                       f"[{lo}, {hi}]: range widened")
                lo, hi = min(lo, default), max(hi, default)
            self._ranges[name] = (lo, hi)
            d = ParameterDescriptor(
                description=f"PAC2002 scaling factor {name}: {SCALING_DESCRIPTIONS.get(name, '')}"
                            f" (default: the property file's value)",
                floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])
            v = self.declare_parameter(f"scaling.{name}", default, d).value
            if not math.isfinite(v):
                raise StartupError(f"parameter 'scaling.{name}' must be finite, got {v}")
            if v != default:
                self._pending_scaling[name] = float(v)

        p_file = float(getattr(self._tires[0], "pressure", 0.0) or 0.0)
        p = self.declare_parameter("inflation_pressure", p_file, ParameterDescriptor(
            description="inflation pressure [Pa] (default: the file's IP, else IP_NOM; 0 when "
                        "the file has neither: pressure terms unused); sets must be > 0",
            additional_constraints=f"finite, 0 < p <= {PRESSURE_MAX:g}")).value
        if p != p_file:
            if not (math.isfinite(p) and 0.0 < p <= PRESSURE_MAX):
                raise StartupError(f"parameter 'inflation_pressure' must be in (0, "
                                   f"{PRESSURE_MAX:g}] Pa, got {p}")
            self._pending_pressure = float(p)

    def _warn_unknown_overrides(self):
        overrides = getattr(self, "_parameter_overrides", {}) or {}
        unknown = sorted(k for k in overrides if not self.has_parameter(k)
                         and not k.startswith("qos_overrides."))
        if unknown:
            self.get_logger().warn(f"ignoring unknown parameters: {', '.join(unknown)}")

    def _check_friction(self, values, startup=False) -> str:
        vals = list(values)
        n = len(self._wheels)
        why = ""
        if len(vals) != n:
            why = f"road.friction needs {n} values (one per wheel), got {len(vals)}"
        elif not all(isinstance(v, float) and math.isfinite(v) and 0.0 <= v <= FRICTION_MAX
                     for v in vals):
            why = f"road.friction values must be finite and in [0, {FRICTION_MAX}], got {vals}"
        if why and startup:
            raise StartupError(why)
        return why

    def _create_interfaces(self):
        qos = QoSProfile(depth=10)
        opts = QoSOverridingOptions.with_default_policies

        def pub(msg_type, topic):
            return self.create_publisher(msg_type, topic, qos, qos_overriding_options=opts())

        for w in self._wheels:
            base = f"wheels/{w.name}"
            w.pub_wrench = pub(WrenchStamped, f"{base}/wrench")
            w.pub_contact = pub(WrenchStamped, f"{base}/contact_wrench")
            w.pub_slip = pub(Float64MultiArray, f"{base}/slip")
        self._subs = []
        if self._layout == "per_wheel":
            for w in self._wheels:
                base = f"wheels/{w.name}"
                self._subs.append(self.create_subscription(
                    Odometry, f"{base}/odom", lambda m, w=w: self._on_odom(w, m), qos,
                    qos_overriding_options=opts()))
                self._subs.append(self.create_subscription(
                    PoseStamped, f"{base}/road", lambda m, w=w: self._on_road(w, m),
                    QoSProfile(depth=1), qos_overriding_options=opts()))
        else:
            self._agg_last_ns: int | None = None
            self._agg_reinit = False
            self._agg_roads: dict[str, tuple[ma.RoadPlane, str]] = {}
            self._subs.append(self.create_subscription(
                MultiDOFJointState, "wheel_states", self._on_wheel_states, qos,
                qos_overriding_options=opts()))
            self._subs.append(self.create_subscription(
                MultiDOFJointState, "road_contacts", self._on_road_contacts,
                QoSProfile(depth=1), qos_overriding_options=opts()))
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", qos,
                                               qos_overriding_options=opts())
        self._diag_timer = self.create_timer(self._diag_period, self.publish_diagnostics,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ------------------------------------------------------------------ parameters
    def _validate_parameters(self, params) -> SetParametersResult:
        for p in params:
            why = self._check_parameter(p)
            if why:
                return SetParametersResult(successful=False, reason=why)
        return SetParametersResult(successful=True)

    def _check_parameter(self, p) -> str:
        name, v = p.name, p.value
        if name in self._read_only:
            return f"{name} is read-only: set it at start-up"
        if name.startswith("scaling."):
            key = name[len("scaling."):]
            if key not in self._ranges:
                return f"{key} is not a PAC2002 scaling factor"
            if not isinstance(v, float):
                return f"{name} must be a double, got {type(v).__name__}"
            if not math.isfinite(v):
                return f"{name} must be finite, got {v}"
            lo, hi = self._ranges[key]
            if not lo <= v <= hi:
                return f"{name} = {v} is out of range [{lo}, {hi}]"
        elif name == "inflation_pressure":
            if not isinstance(v, float) or not math.isfinite(v) or not 0.0 < v <= PRESSURE_MAX:
                return f"inflation_pressure must be a finite double in (0, {PRESSURE_MAX:g}] Pa, got {v}"
        elif name == "road.friction":
            return self._check_friction(v)
        return ""

    def _store_parameters(self, params):
        with self._lock:
            for p in params:
                if p.name.startswith("scaling."):
                    self._pending_scaling[p.name[len("scaling."):]] = float(p.value)
                elif p.name == "inflation_pressure":
                    self._pending_pressure = float(p.value)
                elif p.name == "road.friction":
                    self._pending_friction = np.array(list(p.value), float)
                else:
                    continue
                self._node_total["parameter_updates"] += 1

    def _apply_pending(self):
        """Hand parameter changes to the model, right before a step (atomic between steps)."""
        with self._lock:
            scaling, self._pending_scaling = self._pending_scaling, {}
            pressure, self._pending_pressure = self._pending_pressure, None
            friction, self._pending_friction = self._pending_friction, None
        if scaling:
            for t in self._tires:
                t.set_scaling(**scaling)
        if pressure is not None and pressure > 0.0:
            for t in self._tires:
                t.set_pressure(pressure)
        if friction is not None:
            self._mu = friction

    # ------------------------------------------------------------------ per-wheel layout
    def _on_road(self, w: _Wheel, msg):
        try:
            road = ma.road_from_pose(msg)
            _, frame = ma.header_info(msg)
            if road.ok:
                w.road, w.road_frame = road, frame
            else:
                w.reject(f"road: {road.reason}")
        except Exception as e:  # never crash on input
            w.reject(f"road: internal error: {_one_line(e)}")

    def _stamp_reason(self, last_ns, stamp_ns) -> str:
        if last_ns is None:
            return ""
        if stamp_ns == last_ns:
            return STAMP_REPEATS
        if stamp_ns < last_ns:
            return STAMP_BACKWARDS
        return ""

    def _road_for(self, frame: str, road, road_frame) -> tuple[ma.RoadPlane, str]:
        if road is None:
            return self._flat, ""
        if road_frame and frame and road_frame != frame:
            return road, f"road frame '{road_frame}' differs from wheel frame '{frame}'"
        return road, ""

    def _on_odom(self, w: _Wheel, msg):
        stamp = msg.header.stamp
        frame = ""
        try:
            stamp_ns, frame = ma.header_info(msg)
            w.received(stamp_ns)
            st = ma.odometry_to_state(msg, self._twist_in_child)
            reason = st.reason if not st.ok else self._stamp_reason(w.last_ns, stamp_ns)
            if reason == STAMP_BACKWARDS:
                w.last_ns, w.reinit = stamp_ns, True
            road, why = self._road_for(frame, w.road, w.road_frame)
            reason = reason or why
            if reason:
                w.reject(reason)
                self._publish_zero(w, stamp, frame)
                return
            dt = 0.0 if (w.last_ns is None or w.reinit) else (stamp_ns - w.last_ns) * 1e-9
            self._apply_pending()
            resets0 = _stats_value(w.tire, "resets")
            out = w.tire.step(WheelInput(
                position=st.position[None], orientation=st.orientation[None],
                velocity=st.velocity[None], angular_velocity=st.angular_velocity[None],
                road_point=road.point[None], road_normal=road.normal[None],
                mu=self._mu[w.index:w.index + 1].copy(), valid=np.ones(1, bool)), dt)
            w.last_ns, w.reinit = stamp_ns, False
            w.count("resets", max(0, _stats_value(w.tire, "resets") - resets0))
            self._publish_row(w, out, 0, stamp, frame)
        except Exception as e:  # never crash on input
            self._internal_error(w, e, stamp, frame)

    # ------------------------------------------------------------------ aggregated layout
    def _on_road_contacts(self, msg):
        try:
            _, frame = ma.header_info(msg)
            for name, road in ma.roads_from_multidof(msg).items():
                w = self._index.get(name)
                if w is None:
                    self._count_unknown(name, "road_contacts")
                elif road.ok:
                    self._agg_roads[name] = (road, frame)
                else:
                    w.reject(f"road: {road.reason}")
        except Exception as e:
            self._node_last_reason = f"road_contacts: internal error: {_one_line(e)}"
            self._node_window["rejected"] += 1

    def _count_unknown(self, name: str, topic: str):
        self._node_window["unknown_wheel_names"] += 1
        self._node_window["rejected"] += 1
        self._node_total["unknown_wheel_names"] += 1
        self._node_last_reason = f"unknown wheel name '{name}' in {topic}"

    def _on_wheel_states(self, msg):
        stamp = msg.header.stamp
        frame = ""
        try:
            stamp_ns, frame = ma.header_info(msg)
            states = ma.multidof_to_states(msg, self._twist_in_child)
            for name in states:
                if name not in self._index:
                    self._count_unknown(name, "wheel_states")
            stamp_reason = self._stamp_reason(self._agg_last_ns, stamp_ns)
            if stamp_reason == STAMP_BACKWARDS:
                self._agg_last_ns, self._agg_reinit = stamp_ns, True
            n = len(self._wheels)
            pos, vel, omg, rp = (np.zeros((n, 3)) for _ in range(4))
            quat = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
            normal = np.tile([0.0, 0.0, 1.0], (n, 1))
            reasons = [""] * n
            for w in self._wheels:
                i = w.index
                w.received(stamp_ns)
                st = states.get(w.name)
                if stamp_reason:
                    reasons[i] = stamp_reason
                elif st is None:
                    reasons[i] = "wheel missing from wheel_states"
                elif not st.ok:
                    reasons[i] = st.reason
                else:
                    road, rframe = self._agg_roads.get(w.name, (None, ""))
                    road, why = self._road_for(frame, road, rframe)
                    reasons[i] = why
                    if not why:
                        pos[i], quat[i], vel[i], omg[i] = (st.position, st.orientation,
                                                           st.velocity, st.angular_velocity)
                        rp[i], normal[i] = road.point, road.normal
            valid = np.array([not r for r in reasons])
            if not valid.any():
                for w in self._wheels:
                    w.reject(reasons[w.index])
                    self._publish_zero(w, stamp, frame)
                return
            last = self._agg_last_ns
            dt = 0.0 if (last is None or self._agg_reinit) else (stamp_ns - last) * 1e-9
            self._apply_pending()
            resets0 = _stats_value(self._tire, "resets")
            out = self._tire.step(WheelInput(
                position=pos, orientation=quat, velocity=vel, angular_velocity=omg,
                road_point=rp, road_normal=normal, mu=self._mu.copy(), valid=valid), dt)
            self._agg_last_ns, self._agg_reinit = stamp_ns, False
            resets = max(0, _stats_value(self._tire, "resets") - resets0)
            for w in self._wheels:
                if reasons[w.index]:
                    w.reject(reasons[w.index])
                    self._publish_zero(w, stamp, frame)
                else:
                    w.count("resets", resets)
                    self._publish_row(w, out, w.index, stamp, frame)
        except Exception as e:  # never crash on input
            for w in self._wheels:
                self._internal_error(w, e, stamp, frame)

    # ------------------------------------------------------------------ publishing
    def _internal_error(self, w: _Wheel, e: Exception, stamp, frame):
        w.reject(f"internal error: {_one_line(e)}")
        self.get_logger().error(f"wheel {w.name}: {type(e).__name__}: {_one_line(e)}",
                                throttle_duration_sec=5.0)
        try:
            self._publish_zero(w, stamp, frame)
        except Exception:
            pass

    def _publish_zero(self, w: _Wheel, stamp, frame: str):
        z3 = (0.0, 0.0, 0.0)
        w.pub_wrench.publish(ma.wrench_stamped(stamp, frame, z3, z3).msg)
        w.pub_contact.publish(ma.contact_wrench_stamped(stamp, w.contact_frame,
                                                        0.0, 0.0, 0.0, 0.0, 0.0, 0.0).msg)
        w.pub_slip.publish(ma.slip_state_array([0.0] * len(ma.SLIP_FIELDS)).msg)

    def _publish_row(self, w: _Wheel, out, i: int, stamp, frame: str):
        if not bool(out.ok[i]):
            w.reject("input unusable by the model (e.g. wheel lying flat, bad road normal)")
            self._publish_zero(w, stamp, frame)
            return
        force, torque = out.force[i], out.torque[i]
        W = [float(getattr(out, k)[i]) for k in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]
        slip = {k: float(getattr(out, k)[i]) for k in ma.SLIP_FIELDS if k != "in_contact"}
        slip["in_contact"] = 1.0 if bool(out.in_contact[i]) else 0.0
        if not (np.all(np.isfinite(force)) and np.all(np.isfinite(torque))
                and all(math.isfinite(x) for x in W) and all(math.isfinite(x) for x in slip.values())):
            w.count("nonfinite_replaced")
            w.reasons["non-finite model output"] = w.reasons.get("non-finite model output", 0) + 1
            w.last_reason = "non-finite model output"
            self._publish_zero(w, stamp, frame)
            return
        w.pub_wrench.publish(ma.wrench_stamped(stamp, frame, force, torque).msg)
        w.pub_contact.publish(ma.contact_wrench_stamped(stamp, w.contact_frame, *W).msg)
        w.pub_slip.publish(ma.slip_state_array(slip).msg)
        if int(out.clipped[i]):
            w.count("clipped")
        if not slip["in_contact"]:
            w.count("airborne")
        else:
            vx = float(out.Vx[i])
            if abs(vx) < self._vxlow:
                w.count("low_speed")
            if vx < 0.0:
                w.count("reversing")

    # ------------------------------------------------------------------ diagnostics
    def wheel_stats(self) -> dict[str, dict]:
        """Per-wheel statistics of the current window and since start (also for tests)."""
        span = max(time.monotonic() - self._window_start, 1e-9)
        out = {}
        for w in self._wheels:
            s = dict(w.window)
            s["input_rate_hz"] = w.window["inputs"] / span
            s["max_stamp_gap_s"] = w.max_gap_ns * 1e-9
            for k, v in w.total.items():
                s[f"{k}_total"] = v
            if w.last_reason:
                s["last_reason"] = w.last_reason
            if w.reasons:
                s["reasons"] = dict(w.reasons)
            out[w.name] = s
        return out

    def node_stats(self) -> dict:
        s = dict(self._node_window)
        s.update({f"{k}_total": v for k, v in self._node_total.items()})
        s.update(layout=self._layout, use_mode=self._use_mode_used,
                 tire_property_file=self._tir_path)
        if self.executor_name:
            s["executor"] = self.executor_name
        if self._node_last_reason:
            s["last_reason"] = self._node_last_reason
        return s

    def publish_diagnostics(self):
        try:
            arr = ma.diagnostic_array(self.get_clock().now().to_msg(), self.wheel_stats(),
                                      self.node_stats(), prefix=self.get_name())
            self._pub_diag.publish(arr)
        finally:
            for w in self._wheels:
                w.new_window()
            self._node_window = dict.fromkeys(self._node_window, 0)
            self._window_start = time.monotonic()


# ---------------------------------------------------------------------------- entry point
def make_executor(context=None):
    """EventsExecutor when this rclpy has it, else SingleThreadedExecutor (never
    MultiThreadedExecutor: pathological in these wheels). Returns (executor, name)."""
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context), "EventsExecutor"
    except Exception:
        return SingleThreadedExecutor(context=context), "SingleThreadedExecutor"


def spin(executor, context=None, poll_sec: float = 0.5):
    """Run callbacks until the context shuts down (SIGINT/SIGTERM or rclpy.shutdown()).

    A loop of spin_once(timeout) rather than executor.spin(): measured with rclpy 7.1.6 here,
    EventsExecutor.spin() busy-waits (100 % of a core while idle) and does not return once
    the context is shut down, whereas spin_once(timeout) idles at ~2 % and returns."""
    context = context or rclpy.get_default_context()
    while context.ok():
        executor.spin_once(timeout_sec=poll_sec)


def _fatal(text: str):
    print(f"pac2002_node: error: {text}", file=sys.stderr, flush=True)


def _params_file_problem(argv) -> str:
    """Check --params-file arguments before rcl does (rcl's own message is multi-line)."""
    files = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--params-file"]
    for f in files:
        try:
            with open(f, encoding="utf-8") as fh:
                text = fh.read()
        except OSError as e:
            return f"parameter file '{f}': {e.strerror or _one_line(e)}"
        try:
            import yaml
        except ImportError:
            return ""
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as e:
            return f"parameter file '{f}': invalid YAML: {_one_line(e)}"
        if not isinstance(data, dict):
            return f"parameter file '{f}': expected '<node name or /**>: ros__parameters: ...'"
    return ""


def main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    problem = _params_file_problem(argv)
    if problem:
        _fatal(problem)
        return 1
    try:
        rclpy.init(args=argv)
    except Exception as e:
        _fatal(f"cannot initialise ROS: {_one_line(e)}")
        return 1
    node = None
    try:
        try:
            node = Pac2002Node()
        except Exception as e:
            _fatal(_one_line(e))
            return 1
        executor, name = make_executor()
        node.executor_name = name
        executor.add_node(node)
        spin(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
