"""The design card's rules for the package layout."""
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ROS_IMPORT = re.compile(r"^\s*(import|from)\s+(rclpy|rosidl|geometry_msgs|nav_msgs|sensor_msgs|std_msgs|"
                        r"diagnostic_msgs|rosgraph_msgs|rcl_interfaces|builtin_interfaces)\b", re.M)


def test_import_does_not_load_rclpy():
    code = "import sys, pac2002_ros, pac2002_ros.tire; sys.exit('rclpy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def test_model_modules_have_no_ros_import():
    offenders = [p.name for p in (ROOT / "pac2002_ros").rglob("*.py")
                 if p.name != "node.py" and ROS_IMPORT.search(p.read_text())]
    assert offenders == []


def test_ament_layout():
    xml = (ROOT / "package.xml").read_text()
    assert 'format="3"' in xml and "<build_type>ament_python</build_type>" in xml
    assert (ROOT / "resource" / "pac2002_ros").is_file()
    assert sorted(p.name for p in (ROOT / "config").glob("*.tir"))
