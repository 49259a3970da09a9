# Accuracy against time where classic RSM leaks (docs/accuracy.md): the
# generated two_rooms scene (3 x 2.5 x 3 m rooms side by side, a wall with a
# door between them at x = 0). The spot light and a red floor are in the left
# room; the camera and a white vase are in the right room. Light bounced off
# the red floor reaches the right room only through the door, so RSM VPLs
# shaded without visibility paint red light through the wall.
#   ./vplpool render configs/sweeps/two_rooms.yaml     (one mode)
#   build/vplpool sweep configs/sweeps/two_rooms.yaml  (the table and plot)
scene: generated:two_rooms
camera: {gltf: Camera}
gltf_lights: false
lights:
  - name: left_room_spot
    type: spot
    direction: [0, -1, 0]
    intensity: 40
    inner_cone_deg: 30
    outer_cone_deg: 50
    path:
      interpolation: linear
      # Slides 12 cm a frame towards the door: the pool refreshes as in an animation.
      keys:
        - {time: 0.0, position: [-1.8, 2.4, 0.3]}
        - {time: 0.25, position: [-1.2, 2.4, -0.3]}
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 96]
render:
  mode: pooled
  interleave: 1                # every VPL at every pixel, tiled, as docs/accuracy.md measured
  tiled: true                  # (configs/sweeps/interleave_*.yaml vary interleave)
  tonemap: aces
  exposure_ev: 1
  vpls: 256
output:
  folder: ../../out/sweep_two_rooms
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [64, 256, 1024]
  pool_min_removed: [2, 8]    # L
  pool_max_added: [8, 32]     # U
  reference_spp: 1024
