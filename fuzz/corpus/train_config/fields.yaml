network: local-drl
expert: {policy: nh-orca, params: {roadmap: true}}
guide: {clearance: 0.2, lane: 0.8}
reward: {approach: path, proximity: -0.2}
stages:
  - {name: a, iterations: 2, critic_only: true, scenes: [{family: free, agents: 2}]}
  - {name: b, iterations: 2, imitation: {beta: 1, beta_end: 0.5, anneal: 2}, scenes: [{family: passage, agents: 2, weight: 2}]}
