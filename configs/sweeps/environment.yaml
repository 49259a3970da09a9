# Accuracy against time under an environment light (docs/accuracy.md,
# "Environment"): the statue scan in the project's own sky (a blue gradient
# over a dim ground and a small warm sun, generated:sky) on a turntable, so
# the studio turns and every directional light of the environment moves each
# frame (shadow maps and RSMs drawn anew). The GPU lights with
# render.environment_lights directional lights (a median cut of the sky); the
# reference integrates the sky itself (importance sampling with MIS), so the
# rows show what each count of lights costs in error and in time.
# Third-party data from ../shared/scenes (never copied into the repository).
#   build/vplpool sweep configs/sweeps/environment.yaml
scene: ../../../shared/scenes/statue_bust_man_wreath/BustManWreath.glb
environment: generated:sky
turntable: {period_s: 3}       # 72 frames a revolution at 24 fps: 5 degrees a frame
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 128]
render:
  mode: pooled
  interleave: 1
  tiled: true
  vpls: 256
output:
  folder: ../../out/sweep_environment
sweep:
  modes: [direct, rsm, pooled]
  environment_lights: [8, 16, 32, 64, 128]
  reference_spp: 1024
