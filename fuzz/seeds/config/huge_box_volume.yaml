# A box volume at 1e30 and a scale of 1e30: "worldFromGrid is not invertible" (issue 24).
scene: generated:relic_room
volumes:
  - {box: {min: [-1e30, 0, -1e30], max: [1e30, 2, 1e30], density: 1}, scale: 1e30}
