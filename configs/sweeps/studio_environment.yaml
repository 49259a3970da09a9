# Accuracy against time of the studio rig's dim uniform environment
# (docs/accuracy.md, "The studio rig's environment"): the statue scan, which
# carries no lights, lit by the automatic rig (auto_key, auto_fill, auto_rim)
# and its environment of uniform radiance 0.1 (pipeline/studio_rig.h), on a
# turntable, so every light of the rig and of the environment moves each frame
# (shadow maps and RSMs drawn anew). The GPU lights the environment with
# render.environment_lights directional lights; the reference integrates it
# exactly, so the rows show what each count costs in error and in time, and
# the rig's default (kStudioEnvironmentLights) comes from them.
# Third-party data from ../shared/scenes (never copied into the repository).
#   build/vplpool sweep configs/sweeps/studio_environment.yaml
scene: ../../../shared/scenes/statue_bust_man_wreath/BustManWreath.glb
turntable: {period_s: 3}       # 72 frames a revolution at 24 fps: 5 degrees a frame
frames: {start: 0, end: 5, fps: 24}
resolution: [128, 128]
render:
  mode: pooled
  interleave: 1
  tiled: true
  vpls: 256
output:
  folder: ../../out/sweep_studio_environment
sweep:
  modes: [direct, pooled]
  environment_lights: [2, 4, 8, 16, 32]
  reference_spp: 1024
