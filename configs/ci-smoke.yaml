# A smoke render for CI, a few seconds on llvmpipe: the generated relic room
# with textures (a Draco GLB: an sRGB tiled floor, a normal-mapped plinth, an
# alpha-masked lattice screen whose shadow the spot moves) under one light of
# each kind, in pooled mode with the spot moving so that the pool validates,
# retires and adds VPLs. Checked against the goldens the project commits:
#   ./vplpool render configs/ci-smoke.yaml --check-against tests/goldens/ci-smoke
# A change to the renderer that moves these frames past the thresholds fails
# it (exit 3), with difference images and heat maps beside the frames.
scene: generated:relic_room_textured
camera:
  position: [0, 1.4, 1.8]
  target: [0, 0.85, 0]
  fov_deg: 55
gltf_lights: false
lights:
  - name: spot
    type: spot
    target: [0, 1.05, 0]
    intensity: 30
    outer_cone_deg: 40
    path:
      keys:
        - {time: 0, position: [-1.4, 2.4, 1.2]}
        - {time: 1, position: [1.4, 2.4, 1.2]}
  - {name: point, type: point, position: [1.2, 2.2, -1.0], intensity: 4, color: [0.8, 0.9, 1]}
  - {name: sun, type: directional, direction: [0.3, -1, -0.4], intensity: 0.5}
frames: {start: 0, end: 3, fps: 3}
resolution: [64, 64]
render: {mode: pooled, vpls: 64, unpooled_vpls: 16, shadow_map_size: 256}
output:
  folder: ../out/ci-smoke
  exr: true
