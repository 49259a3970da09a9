# The default render with the light still and the camera moving: a push-in
# and a small arc round the vase. The light's shadow map and its RSM (rsm,
# allsm: and the VPLs) are kept on every frame after the first; the G-buffer
# and the gather run on every frame. For docs/benchmarks.md#reuse.
scene: generated:relic_room
camera:
  target: [0, 0.85, 0]
  fov_deg: 55
  near: 0.05
  path:
    interpolation: catmull_rom
    keys:
      - {time: 0.0, position: [-0.4, 1.4, 1.9]}
      - {time: 1.5, position: [0.4, 1.3, 1.6]}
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
  folder: ../../out/reuse_camera_moves
