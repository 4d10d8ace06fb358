# The E-Gripper bench's camera (001_48d883bd2c40a80c.txt Sect. 4.1, Fig. 9): "15 points were
# marked along the axis of the joint on the finger surface ... A high-definition television
# (HDTV) camera was used to capture photographs of the finger"; the bending angles of the three
# segments are derived from the marked points. The paper gives no optics, rate or latency: the
# values below are chosen (an ideal HDTV pinhole, soft_gripper_ros.devices.camera, in front of
# finger 0's plane, the palm x-z plane; image down = +z, the palm at the top).
# Built by soft_gripper_ros.sim.participants.camera.build_egripper_camera; config/bench.yaml
# names this file with `camera_config: egripper_camera.yaml`.
camera:
  seed: 7
  # The plant publishes its 15 joint markers per finger (finger-major, 45 points, palm frame) on
  # /egripper/markers every plant.markers_period_s (0.04 s) for the next tick: the camera images
  # each set at its own stamp (frames at 25 Hz, the markers' rate; a faster camera would
  # image stale markers and is refused by the builder).
  markers_topic: /egripper/markers
  markers_timing: next_tick
  # Frame transfer + centroiding (not in 001): 20 ms, as the DEA bench's camera. A frame is
  # published at the first tick at or after stamp + latency (here 2 ticks after its state).
  latency_s: 0.02
  image: {width: 160, height: 120}  # /camera/image (mono8), for Foxglove
  polyline_markers: 15              # the 15 joint markers of each finger drawn as one polyline
  device:
    width_px: 1920
    height_px: 1080
    frame_rate_hz: 25.0
    focal_length_px: 1800.0
    # 0.4 m in front of finger 0's plane: field of view 0.43 m x 0.24 m there (x in [-0.18,
    # 0.24], z in [-0.02, 0.22] m: the three fingers straight, curled or round the sphere).
    position_m: [0.03, -0.4, 0.10]
    look_at_m: [0.03, 0.0, 0.10]
    down_hint: [0.0, 0.0, 1.0]
    plane_point_m: [0.0, 0.0, 0.0]
    plane_normal: [0.0, 1.0, 0.0]
    pixel_noise_sigma_px: 0.3
  chains:
    # Finger 0 (azimuth 0, in the imaged plane): markers 0..14 = joints 1..15; segment angles by
    # the Fig. 9 method (devices/camera.py segment_angles_from_markers: joint 15 unseen, the tip
    # segment extrapolated from its 4 measured joints). Root direction = the unbent finger, 35 deg
    # outward from the palm axis (001 Sect. 2.2.2): (sin 35, 0, cos 35); hinge = cross(axis, inner
    # normal) = (0, -1, 0) (models/kinematics.py).
    - name: f0
      markers: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14]
      method: segments
      root_direction: [0.573576436351046, 0.0, 0.819152044288992]
      hinge_axis: [0.0, -1.0, 0.0]
