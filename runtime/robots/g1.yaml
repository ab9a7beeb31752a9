# Robot profile: Unitree G1 (29 body joints) with two Dex3 three-finger hands, as shipped by
# example-robot-data (g1_description, Unitree's g1_29dof_with_hand_rev_1_0 URDF, 34.4 kg).
#
# The language checker reads the names below (joint groups, frames, cameras, grippers); the
# runtime reads the whole file. Poses are in metres and radians; `rpy` is roll-pitch-yaw about
# the parent's fixed x, y, z axes (URDF convention). Every `parent` is a link of the URDF.

name: g1
description: >-
  Unitree G1, 29 body joints and two Dex3 hands of 7 joints each (g1_29dof_with_hand_rev_1_0),
  with a free-flyer base. No neck: the head and its D435 camera are fixed to the torso, which
  the waist turns. Stereo cameras on the D435's two imagers, 50 mm apart.

model:
  package: example-robot-data
  urdf: robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf
  base: pelvis
  # Its collision meshes are its visual meshes (500 000 triangles), which the robot's cameras
  # draw: 57 ms per image here (Talos's: 8.5 ms). Simplified for drawing to 6 mm
  # (runtime/sim/decimate.py; a finger is 15-20 mm thick) an image takes 11 ms (17 ms at 3 mm),
  # which a run at real time needs.
  render_cell: 0.006
  # No SRDF ships with it: the posture it starts in, joint -> rad (the others at 0). Knees
  # bent as Unitree's own controllers stand (hip pitch -0.3, knee 0.6, ankle -0.3: the pelvis
  # 0.76 m above the soles), the arms a little out and the elbows bent.
  posture:
    left_hip_pitch_joint: -0.3
    right_hip_pitch_joint: -0.3
    left_knee_joint: 0.6
    right_knee_joint: 0.6
    left_ankle_pitch_joint: -0.3
    right_ankle_pitch_joint: -0.3
    left_shoulder_roll_joint: 0.2
    right_shoulder_roll_joint: -0.2
    left_elbow_joint: 1.0
    right_elbow_joint: 1.0

joint_groups:
  left_leg: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint,
             left_knee_joint, left_ankle_pitch_joint, left_ankle_roll_joint]
  right_leg: [right_hip_pitch_joint, right_hip_roll_joint, right_hip_yaw_joint,
              right_knee_joint, right_ankle_pitch_joint, right_ankle_roll_joint]
  legs: [left_leg, right_leg]
  waist: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]   # turns the torso and camera
  lean: [waist_roll_joint]             # the torso's sideways lean (the camera's roll)
  right_arm: [right_shoulder_pitch_joint, right_shoulder_roll_joint, right_shoulder_yaw_joint,
              right_elbow_joint, right_wrist_roll_joint, right_wrist_pitch_joint,
              right_wrist_yaw_joint]
  left_arm: [left_shoulder_pitch_joint, left_shoulder_roll_joint, left_shoulder_yaw_joint,
             left_elbow_joint, left_wrist_roll_joint, left_wrist_pitch_joint,
             left_wrist_yaw_joint]
  arms: [right_arm, left_arm]
  upper_body: [waist, right_arm, left_arm]
  right_fingers: [right_hand_thumb_0_joint, right_hand_thumb_1_joint, right_hand_thumb_2_joint,
                  right_hand_middle_0_joint, right_hand_middle_1_joint,
                  right_hand_index_0_joint, right_hand_index_1_joint]
  left_fingers: [left_hand_thumb_0_joint, left_hand_thumb_1_joint, left_hand_thumb_2_joint,
                 left_hand_middle_0_joint, left_hand_middle_1_joint,
                 left_hand_index_0_joint, left_hand_index_1_joint]
  # The joints the stack of tasks drives: legs, waist, arms (29). The hands are driven by
  # close/open actions, not by tasks.
  controlled: [legs, waist, right_arm, left_arm]

frames:
  # Grip centres between the thumb and the two fingers, in the palm's x-y plane where they
  # close (the fingers curl from the palm's +x towards its +y on the right hand, the thumb from
  # +y towards +x): Z along the opening (the palm's +y on the right, -y on the left), Y across
  # it from the thumb to the fingers (the palm's +x), as the grasp tasks and the jaws expect.
  right_hand:
    parent: right_hand_palm_link
    xyz: [0.07, 0.04, 0.0]
    rpy: [-1.5707963267948966, -1.5707963267948966, 0.0]
  left_hand:
    parent: left_hand_palm_link
    xyz: [0.07, -0.04, 0.0]
    rpy: [1.5707963267948966, 1.5707963267948966, 0.0]
  right_shoulder:
    parent: right_shoulder_roll_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  left_shoulder:
    parent: left_shoulder_roll_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  head:                                # the D435 camera's frame (x forward, z up)
    parent: torso_link
    xyz: [0.0576235, 0.01753, 0.42987]
    rpy: [0.0, 0.8307767239493009, 0.0]
  torso:
    parent: torso_link
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  waist:
    parent: pelvis
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  left_sole:                           # under the ankle, between the URDF's contact points
    parent: left_ankle_roll_link
    xyz: [0.035, 0.0, -0.035]
    rpy: [0.0, 0.0, 0.0]
  right_sole:
    parent: right_ankle_roll_link
    xyz: [0.035, 0.0, -0.035]
    rpy: [0.0, 0.0, 0.0]

# The D435's two infrared imagers, 50 mm apart, on its frame (pitched 47.6 deg down on the
# torso), as optical frames (Z forward, X right, Y down). Their field of view is 87 x 58 deg;
# 320 x 180 px at 58 deg vertical gives 89 deg across, and renders at speed.
cameras:
  left:
    parent: torso_link
    xyz: [0.05762, 0.04253, 0.42987]
    rpy: [-2.401573, 0.0, -1.5707963267948966]
    resolution: [320, 180]
    fovy_deg: 58.0
  right:
    parent: torso_link
    xyz: [0.05762, -0.00747, 0.42987]
    rpy: [-2.401573, 0.0, -1.5707963267948966]
    resolution: [320, 180]
    fovy_deg: 58.0

# Grasp detection from the hand's own sensors (runtime/estimation/grasp.py): every finger that
# closes stopped (|q̇| under stall_speed: the fingers close at 2.5 rad/s, and seven joints on a
# hand that walks jitter by 0.03-0.15 rad/s once blocked, which a 0.05 threshold took a second
# to see), one at least short of closed (closed_margin), a motor
# pushing (effort, N·m: the fingers' servos saturate at 1.4 N·m) for settle (s); the object
# whose estimate is nearest the grip centre, within reach (m). G1 has no wrist force sensor.
grasp_detection: &grasp
  stall_speed: 0.3
  closed_margin: 0.05
  effort: 0.5
  settle: 0.1
  reach: 0.08

# Dex3: each close command drives the thumb's two bending joints and the two fingers' four
# towards a fist (the thumb's rotation, thumb_0, stays where it is: opposite the fingers), all
# in closing_time (s; the fingers' servos allow 12 rad/s); the fingers stop on what they close on.
grippers:
  right_hand:
    frame: right_hand
    closing_time: 0.35
    joints:
      right_hand_thumb_0_joint: {open: 0.0, closed: 0.0}
      right_hand_thumb_1_joint: {open: 0.0, closed: -0.8}
      right_hand_thumb_2_joint: {open: 0.0, closed: -1.5}
      right_hand_middle_0_joint: {open: 0.0, closed: 1.4}
      right_hand_middle_1_joint: {open: 0.0, closed: 1.6}
      right_hand_index_0_joint: {open: 0.0, closed: 1.4}
      right_hand_index_1_joint: {open: 0.0, closed: 1.6}
    grasp: *grasp
  left_hand:
    frame: left_hand
    closing_time: 0.35
    joints:
      left_hand_thumb_0_joint: {open: 0.0, closed: 0.0}
      left_hand_thumb_1_joint: {open: 0.0, closed: 0.8}
      left_hand_thumb_2_joint: {open: 0.0, closed: 1.5}
      left_hand_middle_0_joint: {open: 0.0, closed: -1.4}
      left_hand_middle_1_joint: {open: 0.0, closed: -1.6}
      left_hand_index_0_joint: {open: 0.0, closed: -1.4}
      left_hand_index_1_joint: {open: 0.0, closed: -1.6}
    grasp: *grasp

feet:                                  # the URDF's four contact points span 0.17 x 0.06 m
  left: {frame: left_sole, size: [0.18, 0.07]}
  right: {frame: right_sole, size: [0.18, 0.07]}

# The proprioceptive sensors: the URDF's pelvis IMU (imu_in_pelvis), and a 6-axis force/torque
# sensor at each sole (the real G1 has none: it is what a robot port of it would be given, as
# the estimator's anchor switch and ZMP need the feet's loads). No wrist force sensors.
sensors:
  imu: {parent: pelvis, xyz: [0.04525, 0.0, -0.08339], rpy: [0.0, 0.0, 0.0]}
  force_torque:
    left: {parent: left_ankle_roll_link, xyz: [0.035, 0.0, -0.035], rpy: [0.0, 0.0, 0.0]}
    right: {parent: right_ankle_roll_link, xyz: [0.035, 0.0, -0.035], rpy: [0.0, 0.0, 0.0]}
  # `--fault imu_noise=1`: the same MEMS-AHRS class figures as Talos's profile (an AHRS of
  # that class in the pelvis; G1's own IMU publishes no datasheet figures)
  imu_noise:
    tilt_rms: 0.0034907
    heading_rms: 0.0174533
    attitude_correlation: 800.0
    gyro_density: 0.00017453
    gyro_bias: 0.0000485
    accel_density: 0.000588
    accel_bias: 0.000147

estimation:
  anchor_share: 0.6
  velocity_cutoff: 10.0

figures:
  joint_velocities: [waist, right_arm]

# Balance: the stabiliser's gains (see talos.yaml). Talos's integral (8 /s) makes this lighter,
# lower robot rock until it falls within a few steps; without one, an upper body turned and
# leaning (the waist that turns the camera, an arm held out) tips it over the edge of a foot.
# The pelvis may shift 8 cm: the torso leaning 30 deg moves the CoM by some 6 cm. G1 has
# fallen when its pelvis is lower than 0.45 m (0.76 m standing) or tilted more than 35 deg.
balance:
  com_p: 0.5
  com_i: 2.0
  max_shift: 0.08
  velocity_cutoff: 10.0
  fall_height: 0.45
  fall_tilt_deg: 35.0

# Walking: the feet's centres 0.237 m apart at the posture above (the hips' width).
walking:
  step_width: 0.237

# Joint position servos of the simulation: kp = τ_max/saturation from the URDF's effort limits
# (G1: 88-139 N·m at the hips and knees, 35 at the ankles and the waist's roll and pitch, 25 at
# the arms, 5 at the wrists' pitch and yaw, 1.4-2.45 at the fingers).
servos:
  legs:    {joints: [legs], saturation: 0.005, damping_ratio: 1.0, armature: 0.02,
            integral_rate: 0.0, integral_limit: 0.0}
  waist:   {joints: [waist], saturation: 0.02, damping_ratio: 1.0, armature: 0.02,
            integral_rate: 5.0, integral_limit: 0.3, gravity_compensation: true}
  arms:    {joints: [right_arm, left_arm], saturation: 0.05, damping_ratio: 1.0, armature: 0.01,
            integral_rate: 5.0, integral_limit: 0.3, gravity_compensation: true}
  fingers: {joints: [right_fingers, left_fingers], saturation: 0.1, damping_ratio: 1.0,
            armature: 0.0005, integral_rate: 0.0, integral_limit: 0.0}
