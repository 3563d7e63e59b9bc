# rl-zoo3 hyperparameters for SB3 PPO on the airis ids (docs/python.md, "rl-zoo").
#
# They are airis's own PPO+PC variant (configs/ppo_pc.toml), the settings that
# python/examples/sb3_ppo.py cross-checks: 2 envs x 600 steps, minibatch 300, 4 epochs,
# lr 3e-4 annealed to 0, gamma 0.99, GAE 0.95, clip 0.2, no entropy bonus, value
# coefficient 0.5, max grad norm 0.5, 64 x 64 tanh MLPs (SB3's default activation),
# log-std init -2, reward normalisation, no observation normalisation. The budget is
# the studies' single-user one: 2000 episodes of 300 slots.
#
#   python -m rl_zoo3.train --algo ppo --env airis/UavIrs-v0 --gym-packages airis \
#       --conf-file "$(python -c 'import airis; print(airis.DATA_DIR / "rl_zoo_ppo.yml")')"
#
# Untuned for the multi-user, learned-phase and Helsinki ids: the same settings, so that
# a result there is the baseline's, not a tuned one's.
airis/UavIrs-v0: &ppo_pc
  policy: 'MlpPolicy'
  n_envs: 2
  n_timesteps: !!float 6e5
  n_steps: 600
  batch_size: 300
  n_epochs: 4
  learning_rate: lin_3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize: "{'norm_obs': False, 'norm_reward': True}"
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"

airis/UavIrsMulti-v0:
  <<: *ppo_pc

airis/UavIrsLearned-v0:
  <<: *ppo_pc

airis/UavIrsHelsinki-v0:
  <<: *ppo_pc

airis/UavIrsHelsinkiMulti-v0:
  <<: *ppo_pc
