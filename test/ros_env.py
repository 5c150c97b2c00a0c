"""An rclpy context of its own for a graph test: own ROS_DOMAIN_ID, localhost discovery."""
import contextlib
import os

KEYS = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")


@contextlib.contextmanager
def isolated_context(domain_id: int):
    import rclpy
    old = {k: os.environ.get(k) for k in KEYS}
    os.environ["ROS_DOMAIN_ID"] = str(domain_id)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
