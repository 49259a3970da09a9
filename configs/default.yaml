# The render a new user gets from `./vplpool render`: the generated relic room
# (4 m wide, 3 m high, 4 m deep, floor at y = 0; a vase about 0.5 m tall on a
# 0.8 m plinth at the centre; red wall at -x, green wall at +x) lit by one spot
# light sweeping from left-front to right-front above the vase.
# Every key is explained in docs/config.md.
scene: generated:relic_room

camera:
  position: [0, 1.4, 1.8]    # in front of the vase, a little above it
  target: [0, 0.85, 0]       # between the plinth top (0.8) and the vase's middle
  up: [0, 1, 0]
  fov_deg: 55                # shows the plinth, the vase and both coloured walls' edges
  near: 0.05

# The generator's own lights (if any) are dropped so this file alone decides the lighting.
gltf_lights: false

lights:
  - name: sweep
    type: spot
    target: [0, 1.05, 0]     # the vase's middle, at every frame
    color: [1, 0.92, 0.8]    # warm white
    intensity: 30            # candela: about 5.7 lux on the vase from 2.3 m
    range: 0                 # no cut-off
    inner_cone_deg: 25
    outer_cone_deg: 40       # lights the plinth and some floor and walls around it
    path:
      interpolation: catmull_rom
      # Below the 3 m ceiling, inside the room; frame 35 is at 35/24 = 1.46 s.
      keys:
        - {time: 0.0,  position: [-1.4, 2.4, 1.2]}
        - {time: 0.75, position: [0.0, 2.6, 1.4]}
        - {time: 1.5,  position: [1.4, 2.4, 1.2]}

frames: {start: 0, end: 35, fps: 24}   # 36 frames, 1.5 s
resolution: [256, 256]

render:
  mode: pooled                   # the buffer-pool method (direct | rsm | pooled | allsm)
  backend: auto
  exposure_ev: 0
  tonemap: clamp                 # aces | reinhard | clamp | pbr_neutral: docs/accuracy.md#colour
  shadow_map_size: 1024
  shadow_filter_radius: 1.5
  background: [0, 0, 0]
  seed: 0

output:
  folder: ../out/default     # relative to this file: out/default at the repository root
  pattern: "frame_%04d"
  png: true
  exr: false
