# The near field (render.near_field_rays, docs/accuracy.md "The near field,
# traced") in the two rooms: the two_rooms.yaml sweep's scene, light, camera
# and frames, with and without the rays that add what the clamp removes.
#   build/vplpool sweep configs/sweeps/near_field_two_rooms.yaml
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
  folder: ../../out/sweep_near_field_two_rooms
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [256]
  near_field_rays: [0, 16, 64]
  reference_spp: 1024
