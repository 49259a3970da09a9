# The near field (render.near_field_rays, docs/accuracy.md "The near field,
# traced") in the Cornell box: the cornell.yaml sweep's scene, light, camera
# and frames, with and without the rays that add what the clamp removes.
#   build/vplpool sweep configs/sweeps/near_field_cornell.yaml
scene: ../../../shared/scenes/cornell_box/CornellBox_spot.glb
camera: {gltf: camera}
lights:
  - gltf: "ceiling_spot (added; not in source)"
    path:
      interpolation: linear
      # The spot slides 5 cm a frame under the ceiling (y = 5.488).
      keys:
        - {time: 0.0, position: [2.58, 5.3, 2.6]}
        - {time: 0.25, position: [2.88, 5.3, 2.9]}
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 128]
render:
  mode: pooled
  interleave: 1                # every VPL at every pixel, as docs/accuracy.md measured (interleave_*.yaml vary it)
  vpls: 256
output:
  folder: ../../out/sweep_near_field_cornell
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [256]
  near_field_rays: [0, 16, 64]
  reference_spp: 1024
