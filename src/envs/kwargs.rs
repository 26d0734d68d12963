//! Constructor arguments (`[env.kwargs]`): parsing a table into an env's argument struct and
//! checking values, with errors that name the argument and what it allows (the range, noise
//! and weight checks are the MuJoCo envs').

use std::fmt;

use serde::de::DeserializeOwned;

use super::EnvKwargs;

/// An env's constructor arguments `kwargs` as `T`, a serde struct with Gymnasium's names and
/// defaults that refuses unknown fields: the error names the argument and, for an unknown one,
/// every argument `T` takes.
pub fn parse_kwargs<T: DeserializeOwned>(kwargs: &EnvKwargs) -> Result<T, String> {
    T::deserialize(toml::Value::Table(kwargs.clone())).map_err(|e| {
        // toml's messages end in a newline; one line reads better after "env.kwargs of ...".
        e.to_string().split_whitespace().collect::<Vec<_>>().join(" ")
    })
}

/// Checks an argument's value, naming it and what it allows.
pub fn check_arg(
    ok: bool,
    name: &str,
    value: impl fmt::Debug,
    allowed: &str,
) -> Result<(), String> {
    match ok {
        true => Ok(()),
        false => Err(format!("`{name}` = {value:?}: must be {allowed}")),
    }
}

/// Checks a `(low, high)` range argument: finite or infinite ends, `low <= high`.
#[cfg(feature = "mujoco")]
pub fn check_range(name: &str, (low, high): (f64, f64)) -> Result<(), String> {
    check_arg(
        !low.is_nan() && !high.is_nan() && low <= high,
        name,
        (low, high),
        "(low, high) with low <= high",
    )
}

/// Checks a `reset_noise_scale`: finite and `>= 0`.
#[cfg(feature = "mujoco")]
pub fn check_noise_scale(reset_noise_scale: f64) -> Result<(), String> {
    check_arg(
        reset_noise_scale.is_finite() && reset_noise_scale >= 0.0,
        "reset_noise_scale",
        reset_noise_scale,
        "finite and >= 0",
    )
}

/// Checks that reward weights are finite.
#[cfg(feature = "mujoco")]
pub fn check_weights(weights: &[(&str, f64)]) -> Result<(), String> {
    weights.iter().try_for_each(|&(name, w)| check_arg(w.is_finite(), name, w, "finite"))
}
