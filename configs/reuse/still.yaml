# The default room with nothing moving: a still life rendered as a sequence
# (a hold at the end of a shot). Without carried state (direct, rsm, allsm)
# every frame after the first is kept whole; pooled keeps the shadow map, the
# RSM and the G-buffer, and whole frames once its pool stops changing.
# For docs/benchmarks.md#reuse.
scene: generated:relic_room
camera:
  position: [0, 1.4, 1.8]
  target: [0, 0.85, 0]
  fov_deg: 55
  near: 0.05
gltf_lights: false
lights:
  - name: key
    type: spot
    position: [-0.6, 2.5, 1.3]
    target: [0, 1.05, 0]
    color: [1, 0.92, 0.8]
    intensity: 30
    inner_cone_deg: 25
    outer_cone_deg: 40
frames: {start: 0, end: 35, fps: 24}
resolution: [256, 256]
render:
  mode: pooled
output:
  folder: ../../out/reuse_still
