# Parameters of the pac2002 node (pac2002_ros/node.py), every one with its default.
#   ros2 run pac2002_ros pac2002_node --ros-args --params-file config/pac2002.yaml
# `/**` applies to any node name/namespace; a block keyed by the fully qualified node name
# (e.g. /vehicle/pac2002) overrides it. (ro) = read-only: only settable at start-up.
/**:
  ros__parameters:
    # (ro) .tir property file: absolute path, or a file name of the shipped config
    # directory; "" = the shipped default (pac2002_235_60R16.tir).
    tire_property_file: "pac2002_235_60R16.tir"
    # (ro) wheel names (topics wheels/<name>/..., joint names in the aggregated layout)
    wheels: ["fl", "fr", "rl", "rr"]
    # (ro) mounting side of each wheel (mirrors the tire when it differs from TYRESIDE)
    wheel_sides: ["left", "right", "left", "right"]
    # (ro) USE_MODE override (0-4, 11-15, 21-25; negative = mirrored); -1 = the file's
    use_mode: -1
    # (ro) "per_wheel": wheels/<name>/odom (nav_msgs/Odometry) + wheels/<name>/road
    #      "aggregated": wheel_states + road_contacts (sensor_msgs/MultiDOFJointState)
    input_layout: "per_wheel"
    # (ro) true: twists in the wheel body frame (nav_msgs child_frame_id);
    #      false: twists already in header.frame_id
    twist_in_child_frame: true
    # (ro) a stamp gap above this [s] re-initialises the transient states
    max_dt: 0.1
    # (ro) period of /diagnostics [s], steady clock
    diagnostics_period: 1.0
    # inflation pressure [Pa], dynamic. Default: the file's IP (else IP_NOM); the shipped
    # files have neither (pressure terms unused), hence 0.0. Values set must be > 0.
    inflation_pressure: 0.0
    road:
      # (ro) height of the flat road used while no road message arrived [m]
      default_height: 0.0
      # dynamic: friction scale per wheel (multiplies LMUX and LMUY), in [0, 10]
      friction: [1.0, 1.0, 1.0, 1.0]
    # Dynamic scaling factors, [range] enforced. Values given here OVERRIDE the property
    # file's own scaling factors (these are the shipped files' values, all 1.0): delete this
    # block, or the lines you do not mean to change, when using another .tir file.
    scaling:
      LFZO: 1.0       # [0.01, 10] nominal (rated) load
      LIP: 1.0        # [0.01, 10] nominal inflation pressure
      LCZ: 1.0        # [0.01, 10] vertical stiffness
      LCX: 1.0        # [0, 10] shape factor Cx
      LMUX: 1.0       # [0, 10] peak friction mu_x
      LEX: 1.0        # [0, 10] curvature factor Ex
      LKX: 1.0        # [0, 10] longitudinal slip stiffness Kx
      LHX: 1.0        # [-10, 10] horizontal shift SHx
      LVX: 1.0        # [-10, 10] vertical shift SVx
      LGAX: 1.0       # [0, 10] inclination factor for Fx
      LCY: 1.0        # [0, 10] shape factor Cy
      LMUY: 1.0       # [0, 10] peak friction mu_y
      LEY: 1.0        # [0, 10] curvature factor Ey
      LKY: 1.0        # [0, 10] cornering stiffness Ky
      LHY: 1.0        # [-10, 10] horizontal shift SHy
      LVY: 1.0        # [-10, 10] vertical shift SVy
      LGAY: 1.0       # [0, 10] inclination factor for Fy
      LKG: 1.0        # [0, 10] camber stiffness
      LTR: 1.0        # [0, 10] peak of the pneumatic trail
      LRES: 1.0       # [-10, 10] offset of the residual torque Mzr
      LGAZ: 1.0       # [0, 10] inclination factor for Mz
      LMX: 1.0        # [0, 10] overturning couple stiffness
      LVMX: 1.0       # [-10, 10] overturning couple vertical shift
      LMY: 1.0        # [0, 10] rolling resistance moment
      LXAL: 1.0       # [0, 10] alpha influence on Fx(kappa)
      LYKA: 1.0       # [0, 10] kappa influence on Fy(alpha)
      LVYKA: 1.0      # [-10, 10] kappa-induced ply-steer Fy
      LS: 1.0         # [0, 10] moment arm of Fx (Mz)
      LSGKP: 1.0      # [0.01, 10] longitudinal relaxation length
      LSGAL: 1.0      # [0.01, 10] lateral relaxation length
      LGYR: 1.0       # [0, 10] gyroscopic torque
