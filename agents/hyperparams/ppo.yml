# PPO hyperparameters for the gsj environments, in rl-baselines3-zoo's format
# (python -m rl_zoo3.train --algo ppo --env gsj/TunnelReach-v0 --gym-packages gsj_env --conf-file agents/hyperparams/ppo.yml).
# gsj train reads the same file. Tuning log: docs/training.md.
# Episodes are n-2 = 3 steps, so n_steps 256 x 8 envs = 2048 steps (~700 episodes) per update; log_std_init
# -0.5 (std 0.6 on actions in [-1, 1]) explores the admissible intervals without saturating them; the
# linear learning-rate decay steadies the deterministic policy at the end (what the planners use).
# refresh_every 1000: each sub-env rebuilds its pool of 16 worlds every 1,000 episodes (default 4,000),
# ~12,000 distinct training worlds in 1.5M steps: +2-3 points on unseen worlds (docs/training.md #11-#13);
# 256x256 and 1.5M steps: stage 1 of the shipped policy (18 min on the 2 cores, shared with a second run;
# stage 2, 500k steps with 2 sub-envs on family hard, is a command line: docs/training.md).
gsj/TunnelReach-v0:
  n_envs: 8
  n_timesteps: !!float 1.5e6
  env_kwargs:
    refresh_every: 1000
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
  policy_kwargs: "dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.Tanh, log_std_init=-0.5)"

# TunnelPath: one step solves a whole waypoint (9 actions for n = 5), 10 waypoints a path. The shipped
# path policy (agents/models/tunnelpath_ppo.zip) is this entry with 600k steps, selected on the
# validation paths with --eval-env-kwargs max_joint_step:0.0873 (docs/training.md, "The path policy").
# refresh_every 4000: world building (0.3 s a tunnel) dominated the short early episodes at 1000;
# the continuity weight costs a 5 deg jump as much as 60% of a waypoint's reward.
gsj/TunnelPath-v0:
  n_envs: 8
  n_timesteps: !!float 6e5
  env_kwargs:
    refresh_every: 4000
    reward: {continuity: 0.3, continuity_ref: 0.0873}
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
