# Interleaved VPL sampling against time (docs/accuracy.md, docs/benchmarks.md):
# the statue sweep's scene, light path and frames (configs/sweeps/statue.yaml),
# with render.interleave k = 1 (every pixel gathers every VPL) to 4 (each pixel
# of a 4 x 4 block gathers 1/16 of them, the filter combines them).
#   build/vplpool sweep configs/sweeps/interleave_statue.yaml
scene: ../../../shared/scenes/statue_bust_man_wreath/BustManWreath.glb
lights:
  - name: key
    type: spot
    target: [0, 0.35, 0.05]     # the face
    intensity: 1.5              # candela: about 2.4 lux on the face from 0.8 m
    inner_cone_deg: 25
    outer_cone_deg: 35
    path:
      interpolation: linear
      # 4 cm a frame along an arc in front of the bust.
      keys:
        - {time: 0.0, position: [0.45, 0.75, 0.6]}
        - {time: 0.25, position: [0.2, 0.75, 0.72]}
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 128]
render:
  mode: pooled
  vpls: 256
output:
  folder: ../../out/sweep_interleave_statue
sweep:
  modes: [rsm, pooled]
  vpls: [256, 1024]
  interleave: [1, 2, 3, 4]
  reference_spp: 1024
