# Accuracy against time under a photographer's three lights (docs/accuracy.md,
# "Every light bounces"): the generated relic room with a key spot sliding
# along the front, a cool point fill opposite it and a rim spot behind the
# vase. Every light that is on bounces: the VPLs are shared among the three by
# the flux their RSMs reflect (pipeline/vpl_lights.h), and the reference's
# bounce carries all three (its default, --indirect-lights all).
#   ./vplpool render configs/sweeps/three_lights.yaml     (one mode)
#   build/vplpool sweep configs/sweeps/three_lights.yaml  (the table and plot)
scene: generated:relic_room
camera:
  position: [0, 1.4, 1.8]
  target: [0, 0.85, 0]
  fov_deg: 55
gltf_lights: false
lights:
  - name: key
    type: spot
    target: [0, 1.05, 0]
    color: [1, 0.92, 0.8]
    intensity: 30
    inner_cone_deg: 25
    outer_cone_deg: 40
    path:
      interpolation: linear
      # Slides 5 cm a frame: the key's VPLs refresh while the others hold still.
      keys:
        - {time: 0.0, position: [-1.4, 2.4, 1.2]}
        - {time: 0.25, position: [-1.1, 2.4, 1.3]}
  - {name: fill, type: point, position: [1.3, 1.6, 1.0], intensity: 8, color: [0.8, 0.9, 1]}
  - name: rim
    type: spot
    position: [0.6, 2.5, -1.6]
    target: [0, 1.0, 0]
    intensity: 25
    inner_cone_deg: 20
    outer_cone_deg: 35
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 96]
render:
  mode: pooled
  interleave: 1
  tiled: true
  tonemap: aces
  vpls: 256
output:
  folder: ../../out/sweep_three_lights
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [64, 256, 1024]
  reference_spp: 1024
