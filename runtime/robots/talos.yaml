# Robot profile: Talos (PAL Robotics), as shipped by example-robot-data.
#
# The language checker reads the names below (joint groups, frames, cameras, grippers); the
# runtime reads the whole file. Poses are in metres and radians; `rpy` is roll-pitch-yaw about
# the parent's fixed x, y, z axes (URDF convention). Every `parent` is a frame of the URDF.

name: talos
description: >-
  PAL Robotics Talos, 32 actuated joints (talos_reduced.urdf), with a free-flyer base.
  Stereo cameras are added on the head with HRP-2's 0.144 m baseline.

model:
  package: example-robot-data          # a wheel that installs its files under cmeel.prefix/share
  urdf: robots/talos_data/robots/talos_reduced.urdf
  srdf: robots/talos_data/srdf/talos.srdf
  posture: half_sitting                # reference configuration in the SRDF
  base: base_link                      # the link that receives the free-flyer joint

joint_groups:                          # an entry may name joints or other groups
  left_leg: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint,
             leg_left_4_joint, leg_left_5_joint, leg_left_6_joint]
  right_leg: [leg_right_1_joint, leg_right_2_joint, leg_right_3_joint,
              leg_right_4_joint, leg_right_5_joint, leg_right_6_joint]
  legs: [left_leg, right_leg]
  torso: [torso_1_joint, torso_2_joint]          # the paper's chest: yaw, pitch
  neck: [head_1_joint, head_2_joint]             # pitch (down positive), yaw
  right_arm: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
              arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
  left_arm: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint,
             arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
  upper_body: [torso, neck, right_arm, left_arm]
  # The joints the stack of tasks drives, in the order of the paper's eq. (13): legs, chest,
  # neck, arms (30 DoF, as on HRP-2). Grippers are driven by close/open actions, not by tasks.
  controlled: [legs, torso, neck, right_arm, left_arm]

frames:                                # operational frames; added to the models by name
  right_gripper:                       # grip centre, Z along the opening (paper Fig. 1): a 4 cm
    parent: gripper_right_base_link    # ball closed on here sits deep, 5 mm from the inner bars
    xyz: [0.0, 0.0, -0.105]
    rpy: [3.141592653589793, 0.0, 0.0]
  left_gripper:
    parent: gripper_left_base_link
    xyz: [0.0, 0.0, -0.105]
    rpy: [3.141592653589793, 0.0, 0.0]
  right_shoulder:                      # intersection of the first two shoulder axes
    parent: arm_right_2_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  left_shoulder:
    parent: arm_left_2_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  head:
    parent: head_2_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  torso:
    parent: torso_2_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  waist:
    parent: base_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  left_sole:
    parent: left_sole_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  right_sole:
    parent: right_sole_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]

cameras:                               # optical frames: Z forward, X right, Y down (image axes)
  left:                                # pitched 30 deg down (roll -90-30 deg): Talos's neck
    parent: head_2_link                # pitches only 45 deg down, too little to look at a hand
    xyz: [0.066, 0.072, 0.1982]        # beside the RGB-D sensor; baseline 0.144 m as on HRP-2
    rpy: [-2.0943951023931953, 0.0, -1.5707963267948966]
    resolution: [320, 240]             # width, height in pixels
    fovy_deg: 50.0                     # vertical field of view
  right:
    parent: head_2_link
    xyz: [0.066, -0.072, 0.1982]
    rpy: [-2.0943951023931953, 0.0, -1.5707963267948966]
    resolution: [320, 240]
    fovy_deg: 50.0

# Grasp detection from the gripper's own sensors (runtime/estimation/grasp.py): a gripper
# commanded closed that has stopped (|q̇| under stall_speed, rad/s) short of its closed position
# (by more than closed_margin, rad) while its motor pushes (|effort| over effort, N·m: the servo
# saturates at 1 N·m about 0.1 s after the fingers are blocked) for settle (s) holds something:
# the object whose estimate is nearest the grip frame, within reach (m). settle is the time a grip
# takes to be established (0.1 s: the contact truth's firm grip in recorded runs), not the time
# to see a stall (0.05 s said holding while the ball was still in the person's hand). max_load
# (N): the grip is established only once the wrist's force, in the world's axes, is within it of
# the hand's own weight (fingers that pin the ball to the palm while the person still holds it
# stall too, but the arm then pushes 13-140 N on the person's hold; the ball weighs 1 N).
grasp_detection: &grasp
  stall_speed: 0.05
  closed_margin: 0.05
  effort: 0.5
  settle: 0.1
  reach: 0.08
  max_load: 5.0

# A gripper closes its joint at its velocity limit (1 rad/s) without a closing_time. In the
# simulation the joint gets damping (N·m·s/rad) and dry friction (N·m) of its own: the URDF's
# 1.0 of each would absorb the servo's whole 1 N·m at 1 rad/s, and equals its effort limit.
grippers:
  right_gripper:
    joint: gripper_right_joint
    frame: right_gripper
    open: 0.0                          # rad
    closed: -1.0                       # rad, fully closed (the joint limit is -1.047)
    damping: 0.05
    friction: 0.02
    grasp: *grasp
  left_gripper:
    joint: gripper_left_joint
    frame: left_gripper
    open: 0.0
    closed: -1.0
    damping: 0.05
    friction: 0.02
    grasp: *grasp

feet:                                  # sole frames and contact boxes (metres)
  left: {frame: left_sole, size: [0.20, 0.13]}
  right: {frame: right_sole, size: [0.20, 0.13]}

# The robot's proprioceptive sensors (the robot port, runtime/port/): joint encoders on every
# actuated joint, gripper efforts, an IMU on the pelvis and a 6-axis force/torque sensor under
# each sole. The URDF's imu_link hangs from torso_2_link; this IMU is on the pelvis, as HRP-2's
# was and as the base estimator wants it (runtime/estimation/). The sole F/T sensors sit at the
# sole frames (Talos's are in the ankles, 0.107 m above: a sensor at the sole reads the floor's
# wrench on the foot about the sole's origin, whose centre of pressure is the foot's ZMP).
sensors:
  imu: {parent: base_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  force_torque:
    left: {parent: left_sole_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
    right: {parent: right_sole_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  # Talos's wrist force/torque sensors: the URDF's wrist_*_ft_tool_link carries the gripper;
  # a force sensor there reads the force between the hand (1.28 kg) and the arm
  wrists:
    right_gripper: {parent: wrist_right_ft_tool_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
    left_gripper: {parent: wrist_left_ft_tool_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  # The noise of `--fault imu_noise=1` (a multiple of these figures; off by default): the
  # datasheet of a MEMS AHRS of the class robots like Talos carry, the Movella (Xsens) MTi-300
  # (datasheet, May 2023): roll/pitch 0.2 deg RMS, heading 1 deg RMS; gyroscope noise density
  # 0.01 deg/s/√Hz, in-run bias stability 10 deg/h; accelerometer noise density 60 µg/√Hz,
  # in-run bias stability 15 µg. The AHRS's attitude error is a filter's output, not white:
  # a first-order Gauss-Markov process of the RMS above, whose changes over a short time are
  # those its gyros' angle random walk allows (the AHRS integrates them between its slow
  # accelerometer corrections): a correlation time τ = 2σ²/N_g² = 800 s for σ = 0.2 deg and
  # N_g = 0.01 deg/s/√Hz (the datasheet gives none). The biases are drawn once per run.
  imu_noise:
    tilt_rms: 0.0034907                # rad (0.2 deg)
    heading_rms: 0.0174533             # rad (1 deg)
    attitude_correlation: 800.0        # s
    gyro_density: 0.00017453           # rad/s/√Hz (0.01 deg/s/√Hz)
    gyro_bias: 0.0000485               # rad/s (10 deg/h)
    accel_density: 0.000588            # m/s²/√Hz (60 µg/√Hz)
    accel_bias: 0.000147               # m/s² (15 µg)

# The base estimator (runtime/estimation/base.py): the floating base from the leg kinematics
# anchored at the loaded sole and the IMU's tilt. The anchor passes to the other foot once it
# carries more than anchor_share of the feet's vertical load (hysteresis around one half: a
# foot that carries most of the weight is flat on the floor); the floor is flat at the height
# the robot starts on. The base velocity is the estimated position's change, low-passed.
estimation:
  anchor_share: 0.6
  velocity_cutoff: 10.0                # Hz

# Balance (runtime/balance/stabilizer.py): the stabiliser shifts the pelvis against the
# capture point's error, com_p (m per m) and com_i (1/s), at most max_shift (m), on the CoM
# velocity low-passed at velocity_cutoff (Hz). The robot has fallen when its pelvis is lower
# than fall_height (m; 1.02 m at half-sitting) or tilted more than fall_tilt_deg.
balance:
  com_p: 0.5
  com_i: 8.0
  max_shift: 0.05
  velocity_cutoff: 10.0
  fall_height: 0.6
  fall_tilt_deg: 35.0

# Walking: the distance (m) between the feet's centres at half-sitting, which plans assume
# where the stance they start from is not known (the pattern measures the real one).
walking:
  step_width: 0.17

# Joint position servos of the simulation (runtime/sim/servos.py): kp = τ_max/saturation from
# the URDF effort limits, kv from the damping ratio, the rotors' reflected inertia (armature,
# kg·m², which the URDF lacks), a clamped integral (ki/kp = integral_rate, at most
# integral_limit·τ_max), and the gravity torque g(q) fed forward where no contact loads the
# joints' subtree (not the legs: a stance leg carries the robot, which g(q) of its own links
# does not know). The legs are stiff (0.005 rad: 60 000 N·m/rad at the 300 N·m knee) so that
# the balance stabiliser's corrections are followed.
# The joint-velocity figure of the run's page and plots/joint_velocities.png: the paper's Fig. 5
# (chest, head and the arm that grasps).
figures:
  joint_velocities: [torso, neck, right_arm]

servos:
  legs:     {joints: [legs], saturation: 0.005, damping_ratio: 1.0, armature: 0.10,
             integral_rate: 0.0, integral_limit: 0.0}
  torso:    {joints: [torso], saturation: 0.05, damping_ratio: 1.0, armature: 0.10,
             integral_rate: 5.0, integral_limit: 0.3, gravity_compensation: true}
  neck:     {joints: [neck], saturation: 0.10, damping_ratio: 1.0, armature: 0.01,
             integral_rate: 5.0, integral_limit: 0.3, gravity_compensation: true}
  arms:     {joints: [right_arm, left_arm], saturation: 0.10, damping_ratio: 1.0, armature: 0.02,
             integral_rate: 5.0, integral_limit: 0.3, gravity_compensation: true}
  grippers: {joints: [gripper_right_joint, gripper_left_joint], saturation: 0.10,
             damping_ratio: 1.0, armature: 0.001, integral_rate: 0.0, integral_limit: 0.0}

# Walking envelope, as measured (documentation: no code reads it; the compiler checks each plan
# exactly, by building its walking pattern with the leg IK over the whole plan, code E704).
# Straight walks of 6 steps at 200 Hz, double support 0.2, swing 5 cm, feet 0.17 m apart (the
# half-sitting stance); the longest step that works, by period (a slow walk lets the CoM settle
# over the back foot, and the front leg must then reach the next footprint stretched):
#   period  0.2   0.3   0.4   0.5   0.6   0.8   1.0   1.5   2.0   3.0   5.0  s
#   step    0.24  0.29  0.33  0.35  0.36  0.37  0.36  0.34  0.31  0.29  0.26 m
# With 0.2 m steps at 0.8 s: the feet at most 0.46 m apart (hip roll), a swing at most 0.25 m
# high (ankle pitch); at 0.8 s the longest step is 0.42 m with a double support of 0.01 and 0.26 m
# with 0.9. Arcs and `to` walks turn up to the plans' own 0.5 rad per step with 0.3 m steps.
