# What scripts/suite.sh and scripts/suite_report.sh share: the suites' envs and the config each
# env's runs use. Sourced, then `suite_args "$@"` sets `mode` (v4, v5 or best), `envs` and
# `runs` (the folder holding one sweep folder per env).
#   (no mode)  the v4 envs with the PPO paper's setting: configs/ppo_<env>_paper.toml where the
#              env's best config is another, else configs/ppo_<env>.toml; runs/suite
#   v5         the v5 envs' configs, configs/ppo_<env>_v5.toml, runs/suite
#   best       each v4 env's best config, configs/ppo_<env>.toml, Walker2d-v4 included, runs/best
v4_envs=(invertedpendulum reacher inverteddoublependulum swimmer hopper halfcheetah ant humanoid)
v5_envs=(invertedpendulum_v5 reacher_v5 inverteddoublependulum_v5 swimmer_v5 hopper_v5 walker_v5
    halfcheetah_v5 pusher_v5 ant_v5 humanoid_v5 humanoidstandup_v5)

suite_args() {
    mode=v4
    runs=runs/suite
    case "${1:-}" in
        v5) mode=v5; shift ;;
        best) mode=best; runs=runs/best; shift ;;
    esac
    envs=("$@")
    [ ${#envs[@]} -gt 0 ] && return
    case "$mode" in
        v4) envs=("${v4_envs[@]}") ;;
        v5) envs=("${v5_envs[@]}") ;;
        best) envs=("${v4_envs[@]}" walker) ;;
    esac
}

# best_seeds ENV: the seeds an env's best config is reported on (Walker2d-v4: 0-9, else 0-4).
best_seeds() {
    if [ "$1" = walker ]; then echo 0-9; else echo 0-4; fi
}

# config_of ENV: the config ENV's runs use.
config_of() {
    if [ "$mode" = v4 ] && [ -f "configs/ppo_$1_paper.toml" ]; then
        echo "configs/ppo_$1_paper.toml"
    else
        echo "configs/ppo_$1.toml"
    fi
}
