# A light shaft: the generated relic room filled with a constant-density box
# of fog the project generates itself (no .vdb file needed), lit by one spot.
# Both back ends render it (docs/volumes.md):
#   ./vplpool render configs/volume_box.yaml
#   ./vplpool reference configs/volume_box.yaml --spp 16
# For an OpenVDB grid, replace the box with `file: PATH.vdb` (see docs/volumes.md).
scene: generated:relic_room
camera:
  position: [0, 1.4, 1.8]
  target: [0, 0.85, 0]
  fov_deg: 55
gltf_lights: false
lights:
  - {name: spot, type: spot, position: [-1.0, 2.4, 0.8], target: [0, 0.5, 0], intensity: 30, outer_cone_deg: 25}
volumes:
  - box: {min: [-1.5, 0, -1.5], max: [1.5, 2.5, 1.5], density: 1}
    albedo: 0.9
    density_scale: 0.6
    anisotropy: 0.3
resolution: [128, 128]
render: {mode: pooled}
output:
  folder: ../out/volume_box
  exr: true
