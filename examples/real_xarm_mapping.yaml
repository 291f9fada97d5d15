# Import real-robot HDF5 episodes into tfs episodes: `tfs convert raw/ --from hdf5 --map this.yaml --out data/real`.
# Keys are paths inside your files; `time` keys hold each stream's timestamps (any rate, any
# start); `time_unit` converts them to seconds. Streams are resampled onto one clock: frames
# at 30 Hz and four wrench samples per frame (120 Hz) over the span every stream covers —
# images and tactile fields by the latest sample at or before each tick, wrench, state and
# action linearly.
task: real_wiping              # the task name recorded in the episodes
setting: real robot
files: "*.hdf5"                # which files of the source folder are episodes
time_unit: 1.0e-9              # seconds per unit of the timestamps (here: nanoseconds)
streams:
  rgb:                         # optional: uint8 (N, H, W, 3)
    key: camera/wrist/color
    time: camera/wrist/stamp
  tactile:                     # (N, 35, 20, 3) per finger, or one (N, 2, 35, 20, 3) key
    keys: [xense/left/displacement, xense/right/displacement]
    time: xense/stamp
    scale: 1.0                 # to mm
  wrench:                      # (N, 6): force N, torque N·m
    key: ft/wrench
    time: ft/stamp
  state:                       # (N, D), with one name per column
    key: robot/tcp_state
    time: robot/stamp
    names: [ee_pos_x, ee_pos_y, ee_pos_z, ee_rot6d_0, ee_rot6d_1, ee_rot6d_2, ee_rot6d_3, ee_rot6d_4, ee_rot6d_5,
            gripper_width]
  action:                      # (N, 7): d_pos (m), d_rot (rad), gripper width (m)
    key: robot/action
    time: robot/stamp
attributes:                    # optional: root attributes of your files copied as ours
  success: success
