# Interleaved VPL sampling against time (docs/accuracy.md, docs/benchmarks.md):
# the cornell sweep's scene, camera, light path and frames (configs/sweeps/cornell.yaml),
# with render.interleave k = 1 (every pixel gathers every VPL) to 4 (each pixel
# of a 4 x 4 block gathers 1/16 of them, the filter combines them).
#   build/vplpool sweep configs/sweeps/interleave_cornell.yaml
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
  vpls: 256
output:
  folder: ../../out/sweep_interleave_cornell
sweep:
  modes: [rsm, pooled]
  vpls: [256, 1024]
  interleave: [1, 2, 3, 4]
  reference_spp: 1024
