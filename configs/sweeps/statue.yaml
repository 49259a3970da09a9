# Accuracy against time on the statue scan (a 0.6 m marble bust, 31,514
# triangles, normal-mapped; docs/accuracy.md): its indirect light is the
# bust's own, between the wreath, the face and the folds of the cloak, where
# visibility matters. A key light circles slowly in front of it, high on the
# right, so the pool churns. Third-party data from ../shared/scenes (never
# copied into the repository); from another layout, pass --scene.
#   build/vplpool sweep configs/sweeps/statue.yaml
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
  interleave: 1                # every VPL at every pixel, tiled, as docs/accuracy.md measured
  tiled: true                  # (configs/sweeps/interleave_*.yaml vary interleave)
  vpls: 256
output:
  folder: ../../out/sweep_statue
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [64, 256, 1024]
  rsm_size: [64, 128]
  reference_spp: 1024
