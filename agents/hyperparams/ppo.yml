# PPO hyperparameters for the gsj environments, in rl-baselines3-zoo's format
# (python -m rl_zoo3.train --algo ppo --env gsj/TunnelReach-v0 --gym-packages gsj_env --conf-file agents/hyperparams/ppo.yml).
# gsj train reads the same file. Tuning log: docs/training.md.
# Episodes are n-2 = 3 steps, so n_steps 256 x 8 envs = 2048 steps (~700 episodes) per update; log_std_init
# -0.5 (std 0.6 on actions in [-1, 1]) explores the admissible intervals without saturating them; the
# linear learning-rate decay steadies the deterministic policy at the end (what the planners use).
# 600k steps: ~12 min at ~900 steps/s on this machine, shared (the shipped policy).
gsj/TunnelReach-v0:
  n_envs: 8
  n_timesteps: !!float 6e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), activation_fn=nn.Tanh, log_std_init=-0.5)"

gsj/TunnelPath-v0:
  n_envs: 8
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), activation_fn=nn.Tanh, log_std_init=-0.5)"
