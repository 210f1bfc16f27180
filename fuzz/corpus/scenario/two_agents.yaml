agents:
  - {start: [0, 0, 0], goal: [2, 0]}
  - {start: [0, 1, 0], goal: [2, 1], radius: 0.2}
