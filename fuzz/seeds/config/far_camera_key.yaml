# A camera key at 3e38: its curve overflowed into a misleading message (issue 24).
scene: generated:relic_room
camera:
  target: [0, 1, 0]
  path:
    keys:
      - {time: 0, position: [0, 1, 3]}
      - {time: 1, position: [3e38, 1, 3]}
