//! The environments against Gymnasium 1.1.1: every env replays the reference traces of
//! `tests/fixtures/` bit for bit, and its reset distribution and API behave as Gymnasium's;
//! the classic-control scenes draw the frames Gymnasium draws.

mod classic_control;
mod pendulum_parity;

#[cfg(feature = "render")]
mod classic_render;

#[cfg(feature = "mujoco")]
mod hopper_parity;
#[cfg(feature = "mujoco")]
mod mujoco_suite;
#[cfg(feature = "mujoco")]
mod mujoco_suite_envs;
#[cfg(feature = "mujoco")]
mod walker2d_env;
#[cfg(feature = "mujoco")]
mod walker2d_parity;
