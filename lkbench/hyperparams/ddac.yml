# DDAC (DDPG + stateful OU noise). Keys: the fields of lkbench.agents.params.DDACParams.
default:
  total_steps: 80000  # the benchmark's budget (every reported suite trains this; learn-none's comment says how it was chosen)
  net_arch: [64, 64]
  learning_rate: 0.001
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.98
  tau: 0.005
  noise_sigma: [0.2, 0.5, 0.1]   # steer, accel, brake: throttle explores most
  noise_theta: 0.15
