# The near field (render.near_field_rays, docs/accuracy.md "The near field,
# traced") on the statue scan: statue_isolation.yaml's scene, light, camera and
# frames, with and without the rays that add what the clamp removes; at the
# sweeps' 128 x 128 and, with --resolution 512x512, where the clamp distance
# spans some 6 pixels.
#   build/vplpool sweep configs/sweeps/near_field_statue.yaml [--resolution 512x512]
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
frames: {start: 0, end: 1, fps: 24}
resolution: [128, 128]
render:
  mode: pooled
  interleave: 1                # every VPL at every pixel, tiled, as docs/accuracy.md measured
  tiled: true                  # (configs/sweeps/interleave_*.yaml vary interleave)
  vpls: 256
output:
  folder: ../../out/sweep_near_field_statue
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [256]
  near_field_rays: [0, 16, 64]
  reference_spp: 512
