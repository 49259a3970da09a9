# Interleaved VPL sampling against time (docs/accuracy.md, docs/benchmarks.md):
# the two_rooms sweep's scene, camera, light path and frames (configs/sweeps/two_rooms.yaml),
# with render.interleave k = 1 (every pixel gathers every VPL) to 4 (each pixel
# of a 4 x 4 block gathers 1/16 of them, the filter combines them).
#   build/vplpool sweep configs/sweeps/interleave_two_rooms.yaml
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
  tonemap: aces
  exposure_ev: 1
  vpls: 256
output:
  folder: ../../out/sweep_interleave_two_rooms
sweep:
  modes: [rsm, pooled]
  vpls: [256, 1024]
  interleave: [1, 2, 3, 4]
  reference_spp: 1024
