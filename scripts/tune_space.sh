# Sourced by the tuning scripts (scripts/tune_halfcheetah.sh, scripts/tune_mujoco.sh): PPO's
# search space with the ranges of rl-baselines3-zoo's sample_ppo_params (hyperparams_opt.py),
# as `cinder tune --space` arguments. A study records its space in order, so the studies made
# keep theirs: the rollout keys (`rollout_space`), then, for tune_mujoco.sh, the minibatch size
# (`minibatch_space`), then the rest (`update_space`).
rollout_space=(
    --space agent.lr=loguniform:1e-5:1e-3
    --space agent.n_steps=choice:512,1024,2048
)
minibatch_space=(--space agent.minibatch_size=choice:32,64,128,256)
update_space=(
    --space agent.n_epochs=choice:5,10,20
    --space agent.gamma=choice:0.98,0.99,0.995
    --space agent.gae_lambda=choice:0.9,0.92,0.95,0.98
    --space agent.clip_range=choice:0.1,0.2,0.3
    --space agent.ent_coef=loguniform:1e-8:1e-2
    --space 'nn.actor_hidden=choice:[64,64],[256,256]'
    --space 'nn.critic_hidden=choice:[64,64],[256,256]'
    --space 'nn.activation=choice:"tanh","relu"'
    --space nn.log_std_init=uniform:-2:0
)
