//! The animations of a Gymnasium run's `report.html`: the first test episode of a seed, played
//! by each returned policy and by the expert on one of the run's envs and drawn by the env's
//! own `render()`, for an env made with `render_mode="rgb_array"` (any other env, and a
//! vector env, has none).

use std::path::{Path, PathBuf};

use imitation::{EpisodeSpec, Split};
use numpy::{PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::train::{Plan, Policy};

/// Decisions an animation shows at most, as the command line's reports.
pub(crate) const ANIMATION_DECISIONS: u32 = 300;

/// Frames a second where the env's `metadata` gives no `render_fps`.
const DEFAULT_FPS: f64 = 30.0;

/// The GIF of `who` (an algorithm's name, or `expert`) in run folder `folder`.
pub(crate) fn animation_path(folder: &Path, who: &str) -> PathBuf {
    folder
        .join(dagger_lab::ANIMATION_FOLDER)
        .join(format!("{}.gif", dagger_lab::file_stem(who)))
}

/// Plays test episode 0 of `seed` with `policy` (the expert where `None`) on an env of the
/// plan's, a frame a decision, into the GIF at `path`: `false` (nothing written) where the
/// env does not render RGB arrays.
pub(crate) fn animate(
    py: Python<'_>,
    plan: &Plan,
    seed: u64,
    policy: Option<&Policy>,
    path: &Path,
) -> PyResult<bool> {
    let episode = EpisodeSpec::new(seed, Split::Test, 0, 0);
    let played = plan.env().with_single_env(py, |env| -> PyResult<bool> {
        let mode = env.getattr(py, "render_mode")?;
        if mode.extract::<Option<String>>(py)?.as_deref() != Some("rgb_array") {
            return Ok(false);
        }
        let fps = env
            .getattr(py, "metadata")
            .and_then(|m| m.call_method1(py, "get", ("render_fps",)))
            .and_then(|v| v.extract::<Option<f64>>(py))
            .ok()
            .flatten()
            .filter(|f| f.is_finite() && *f > 0.0)
            .unwrap_or(DEFAULT_FPS);
        let fail = |e| PyRuntimeError::new_err(format!("{}: {e:#}", path.display()));
        let mut gif = dagger_lab::Animation::at_rate(fps).map_err(fail)?;
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("seed", episode.seed)?;
        let (mut obs, _info): (Py<PyAny>, Py<PyAny>) = env
            .call_method(py, "reset", (), Some(&kwargs))?
            .extract(py)?;
        for step in 0..ANIMATION_DECISIONS as usize {
            push_frame(py, env, &mut gif)?;
            let action = match policy {
                Some(policy) => policy.predict(py, obs.bind(py), step)?,
                None => plan.expert_answer(py, &obs, env)?,
            };
            type Stepped = (Py<PyAny>, f64, bool, bool, Py<PyAny>);
            let (next, _reward, terminated, truncated, _info): Stepped =
                env.call_method1(py, "step", (action,))?.extract(py)?;
            obs = next;
            if terminated || truncated {
                push_frame(py, env, &mut gif)?;
                break;
            }
        }
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder)
                .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", folder.display())))?;
        }
        gif.finish(path).map_err(fail)?;
        Ok(true)
    });
    played.unwrap_or(Ok(false))
}

/// The env's `render()` as the GIF's next frame.
fn push_frame(py: Python<'_>, env: &Py<PyAny>, gif: &mut dagger_lab::Animation) -> PyResult<()> {
    let frame = env.call_method0(py, "render")?;
    let frame: PyReadonlyArray3<'_, u8> = frame.extract(py).map_err(|_| {
        PyValueError::new_err(
            "env.render() returned no height x width x 3 array of uint8 (render_mode=\"rgb_array\")",
        )
    })?;
    let shape = frame.shape().to_vec();
    if shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "env.render() returned frames of shape {shape:?}, not height x width x 3"
        )));
    }
    let pixels: Vec<u8> = frame.as_array().iter().copied().collect();
    gif.push_rgb(shape[1] as u32, shape[0] as u32, &pixels)
        .map_err(|e| PyValueError::new_err(format!("env.render(): {e:#}")))
}
