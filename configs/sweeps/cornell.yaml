# Accuracy against time in the Cornell box with its ceiling spot (docs/accuracy.md):
# leaks matter less here than VPL noise. The scene is third-party data from
# ../shared/scenes (never copied into the repository); from another checkout
# layout, pass --scene or set the path below.
#   build/vplpool sweep configs/sweeps/cornell.yaml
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
  folder: ../../out/sweep_cornell
sweep:
  modes: [rsm, pooled, allsm]
  vpls: [256, 1024]
  indirect_clamp: [0.005, 0.02, 0.05]   # the geometry term's clamp: its energy loss against its noise
  tiled: [true, false]
  reference_spp: 1024
