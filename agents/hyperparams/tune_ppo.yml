# A gsj tune sweep around the shipped recipe (agents/hyperparams/ppo.yml): the same rl-zoo entry, plus a
# search_space (agents/tune.py). gsj tune gives the trials the entry without search_space and writes the
# best trial's entry without it; gsj train refuses this file itself (search_space is not a PPO argument).
#   gsj tune --conf-file agents/hyperparams/tune_ppo.yml --num-samples 8 -n 200000 --eval-freq 50000 --out runs/tune/ppo
#   gsj train --conf-file runs/tune/ppo/best.yml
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
  search_space:
    learning_rate: loguniform(1e-4, 1e-3)
    n_epochs: choice([5, 10, 20])
    gae_lambda: uniform(0.9, 0.99)
    ent_coef: choice([0.0, 0.001, 0.01])
    env_kwargs.refresh_every: choice([500, 1000, 4000])
