"""Model states -> ROS input messages (the inverse of `inputs.py`): for rigs, replays, tests.

All arrays are world-frame ("odom") numpy or sequences, SI, ISO / REP 103; quaternions are
ROS order (x, y, z, w) of the wheel BODY (its y axis is the spin axis). Stamps are integer
nanoseconds (int or numpy integer) or builtin_interfaces/Time. The builders return the
message itself (the inputs are the caller's own states: they are not cleaned, a NaN given
is a NaN sent, which the node rejects).

odometry(stamp, position, orientation, velocity, angular_velocity, frame_id="odom",
         child_frame_id="wheel", twist_in_child_frame=True) -> nav_msgs/Odometry
    pose = centre and body orientation in frame_id; the twist is rotated into the body
    frame (v_body = R(q)^T v_world, w_body = R(q)^T w_world), the nav_msgs definition and
    what `odometry_to_state(msg)` (twist_in_child_frame=True, the node's default) undoes.
    twist_in_child_frame=False: the twist is written in frame_id as given.
multidof_joint_state(stamp, names, positions, orientations, velocities, angular_velocities,
                     frame_id="odom", twist_in_child_frame=True) -> sensor_msgs/MultiDOFJointState
    one joint per wheel: transforms[i] = body pose, twist[i] = body twist (in the body frame
    by default), wrench left empty; undone by `multidof_to_states`.
road_pose(stamp, point, normal, frame_id="odom") -> geometry_msgs/PoseStamped
    position = a road point, orientation = the smallest rotation taking +z to the normal
    (undone by `road_from_pose`).
road_contacts(stamp, names, points, normals, frame_id="odom") -> MultiDOFJointState of road
    poses (transforms only), the aggregated layout's `road_contacts` (`roads_from_multidof`).
clock(stamp) -> rosgraph_msgs/Clock.
"""
from __future__ import annotations

import math
from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Transform, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import MultiDOFJointState

from .inputs import rotate


def time_msg(stamp) -> Time:
    """builtin_interfaces/Time from integer nanoseconds (int or numpy integer) or a Time."""
    if hasattr(stamp, "sec") and hasattr(stamp, "nanosec"):
        return Time(sec=int(stamp.sec), nanosec=int(stamp.nanosec))
    ns = int(stamp)
    if ns < 0:
        raise ValueError(f"stamp must be >= 0 ns, got {ns}")
    sec, nsec = divmod(ns, 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def _f3(v) -> tuple[float, float, float]:
    return float(v[0]), float(v[1]), float(v[2])


def _f4(q) -> tuple[float, float, float, float]:
    return float(q[0]), float(q[1]), float(q[2]), float(q[3])


def _conj(q):
    x, y, z, w = q
    return (-x, -y, -z, w)


def _set_vec(m, v):
    m.x, m.y, m.z = v


def _set_quat(m, q):
    m.x, m.y, m.z, m.w = q


def _body_twist(q, lin, ang, twist_in_child_frame: bool):
    if not twist_in_child_frame:
        return lin, ang
    n = math.sqrt(sum(c * c for c in q))
    qi = _conj(tuple(c / n for c in q)) if n > 0.0 and math.isfinite(n) else _conj(q)
    return rotate(qi, lin), rotate(qi, ang)


def _twist(tw: Twist, lin, ang):
    _set_vec(tw.linear, lin)
    _set_vec(tw.angular, ang)
    return tw


def odometry(stamp, position, orientation, velocity, angular_velocity, frame_id: str = "odom",
             child_frame_id: str = "wheel", twist_in_child_frame: bool = True) -> Odometry:
    """nav_msgs/Odometry of a wheel body (see the module docstring)."""
    q = _f4(orientation)
    lin, ang = _body_twist(q, _f3(velocity), _f3(angular_velocity), twist_in_child_frame)
    m = Odometry()
    m.header.stamp = time_msg(stamp)
    m.header.frame_id = str(frame_id)
    m.child_frame_id = str(child_frame_id)
    _set_vec(m.pose.pose.position, _f3(position))
    _set_quat(m.pose.pose.orientation, q)
    _twist(m.twist.twist, lin, ang)
    return m


def multidof_joint_state(stamp, names: Sequence[str], positions, orientations, velocities,
                         angular_velocities, frame_id: str = "odom",
                         twist_in_child_frame: bool = True) -> MultiDOFJointState:
    """sensor_msgs/MultiDOFJointState, one joint (= wheel name) per row of the arrays."""
    m = MultiDOFJointState()
    m.header.stamp = time_msg(stamp)
    m.header.frame_id = str(frame_id)
    m.joint_names = [str(n) for n in names]
    tfs, tws = [], []
    for i in range(len(m.joint_names)):
        q = _f4(orientations[i])
        tf = Transform()
        _set_vec(tf.translation, _f3(positions[i]))
        _set_quat(tf.rotation, q)
        lin, ang = _body_twist(q, _f3(velocities[i]), _f3(angular_velocities[i]),
                               twist_in_child_frame)
        tfs.append(tf)
        tws.append(_twist(Twist(), lin, ang))
    m.transforms, m.twist = tfs, tws
    return m


def normal_quaternion(normal) -> tuple[float, float, float, float]:
    """The smallest rotation (x, y, z, w) taking +z to the unit vector along `normal`."""
    nx, ny, nz = _f3(normal)
    n = math.sqrt(nx * nx + ny * ny + nz * nz)
    if not (n > 0.0 and math.isfinite(n)):
        raise ValueError(f"road normal must be a finite non-zero vector, got {normal!r}")
    nx, ny, nz = nx / n, ny / n, nz / n
    if nz < -1.0 + 1e-12:                       # pointing down: half turn about x
        return (1.0, 0.0, 0.0, 0.0)
    # q = (z x n, 1 + z . n), normalised
    x, y, z, w = -ny, nx, 0.0, 1.0 + nz
    s = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / s, y / s, z / s, w / s)


def road_pose(stamp, point, normal, frame_id: str = "odom") -> PoseStamped:
    """geometry_msgs/PoseStamped of a local road plane (see the module docstring)."""
    m = PoseStamped()
    m.header.stamp = time_msg(stamp)
    m.header.frame_id = str(frame_id)
    _set_vec(m.pose.position, _f3(point))
    _set_quat(m.pose.orientation, normal_quaternion(normal))
    return m


def road_contacts(stamp, names: Sequence[str], points, normals,
                  frame_id: str = "odom") -> MultiDOFJointState:
    """sensor_msgs/MultiDOFJointState of road poses (transforms only), one per wheel."""
    m = MultiDOFJointState()
    m.header.stamp = time_msg(stamp)
    m.header.frame_id = str(frame_id)
    m.joint_names = [str(n) for n in names]
    tfs = []
    for i in range(len(m.joint_names)):
        tf = Transform()
        _set_vec(tf.translation, _f3(points[i]))
        _set_quat(tf.rotation, normal_quaternion(normals[i]))
        tfs.append(tf)
    m.transforms = tfs
    return m


def clock(stamp) -> Clock:
    """rosgraph_msgs/Clock at `stamp`."""
    return Clock(clock=time_msg(stamp))


__all__ = ["clock", "multidof_joint_state", "normal_quaternion", "odometry", "road_contacts",
           "road_pose", "time_msg"]
