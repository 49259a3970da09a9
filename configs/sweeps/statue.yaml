# Accuracy against time on the statue scan (a 0.6 m marble bust, 31,514
# triangles, normal-mapped; docs/accuracy.md) under the automatic key light:
# its indirect light is the bust's own, between the wreath, the face and the
# folds of the cloak. Third-party data from ../shared/scenes.
#   build/vplpool sweep configs/sweeps/statue.yaml
scene: ../../../shared/scenes/statue_bust_man_wreath/BustManWreath.glb
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 128]
render:
  mode: pooled
  vpls: 256
output:
  folder: ../../out/sweep_statue
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [64, 256, 1024]
  vpl_shadow_map_size: [32, 64]
  rsm_size: [64, 128]
  reference_spp: 1024
