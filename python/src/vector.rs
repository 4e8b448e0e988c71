//! A `gymnasium.vector` env as the lab's episodes' envs: each of its `n` sub-envs is a slot an
//! episode leases, and the episodes that hold slots step together, one `step` of the vector
//! env for all of them (its sub-envs, in processes of their own for an `AsyncVectorEnv`, step
//! side by side).
//!
//! The roll-outs play an episode on one thread, a decision at a time; an episode that holds a
//! slot hands its action in and waits until every leased slot has one, and the last to hand
//! one in steps the vector env. A slot without an episode plays a fixed action (its result
//! unused). Every sub-env that ended is reset at once (with `reset_mask`), so that the vector
//! env's autoreset never plays a part, whatever its mode: an episode starts with a reset of
//! its own slot to its own seed, and so plays exactly as it would on a single env of its own.
//! Every call into the vector env is made holding one lock: it is not made for two threads.

use std::sync::{Condvar, Mutex};

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// One sub-env's step, as the episode holding its slot reads it.
pub(crate) struct SlotStep {
    pub(crate) obs: Py<PyAny>,
    pub(crate) reward: f64,
    pub(crate) terminated: bool,
    pub(crate) truncated: bool,
}

/// Who holds the slots and what they have handed in.
struct Slots {
    leased: Vec<bool>,
    /// The action each leased slot handed in for the coming step.
    pending: Vec<Option<Py<PyAny>>>,
    /// The last step's result of each slot, until its episode takes it.
    results: Vec<Option<Result<SlotStep, String>>>,
}

/// A vector env's sub-envs as slots (see the module's comment).
pub(crate) struct VectorSlots {
    pub(crate) venv: Py<PyAny>,
    n: usize,
    /// A batch of observations into a list of single ones (`gymnasium.vector.utils.iterate`).
    split: Py<PyAny>,
    /// A list of single actions into a batch (`gymnasium.vector.utils.concatenate`).
    stack: Py<PyAny>,
    /// The action a slot without an episode plays.
    filler: Py<PyAny>,
    slots: Mutex<Slots>,
    stepped: Condvar,
}

impl VectorSlots {
    /// The slots of `venv` (`n` sub-envs), every sub-env reset so that each can be stepped.
    pub(crate) fn new(
        py: Python<'_>,
        venv: Py<PyAny>,
        n: usize,
        split: Py<PyAny>,
        stack: Py<PyAny>,
        filler: Py<PyAny>,
    ) -> PyResult<VectorSlots> {
        let seeds: Vec<u64> = (0..n as u64).collect();
        let kwargs = PyDict::new(py);
        kwargs.set_item("seed", seeds)?;
        venv.call_method(py, "reset", (), Some(&kwargs))?;
        Ok(VectorSlots {
            venv,
            n,
            split,
            stack,
            filler,
            slots: Mutex::new(Slots {
                leased: vec![false; n],
                pending: (0..n).map(|_| None).collect(),
                results: (0..n).map(|_| None).collect(),
            }),
            stepped: Condvar::new(),
        })
    }

    /// A free slot, waiting for one (with the GIL released) while every slot is held.
    pub(crate) fn lease(&self, py: Python<'_>) -> usize {
        py.detach(|| {
            let mut slots = self.slots.lock().expect("slots lock");
            loop {
                if let Some(k) = slots.leased.iter().position(|held| !held) {
                    slots.leased[k] = true;
                    return k;
                }
                slots = self.stepped.wait(slots).expect("slots lock");
            }
        })
    }

    /// Gives slot `k` back (its episode ended, or was dropped). Whoever holds the GIL may
    /// call it: the lock is taken without it (the stepping thread holds the lock and wants
    /// the GIL).
    pub(crate) fn release(&self, k: usize) {
        Python::attach(|py| {
            py.detach(|| {
                let mut slots = self.slots.lock().expect("slots lock");
                slots.leased[k] = false;
                slots.pending[k] = None;
                slots.results[k] = None;
                drop(slots);
                // A free slot, and one fewer to wait for before the next step.
                self.stepped.notify_all();
                self.step_if_ready();
            })
        })
    }

    /// Resets slot `k`'s sub-env to `seed`: its first observation.
    pub(crate) fn reset(&self, py: Python<'_>, k: usize, seed: u64) -> PyResult<Py<PyAny>> {
        py.detach(|| {
            let _slots = self.slots.lock().expect("slots lock");
            Python::attach(|py| {
                let obs = self.reset_masked(py, &[(k, Some(seed))])?;
                Ok(obs.bind(py).get_item(k)?.unbind())
            })
        })
    }

    /// Resets the sub-envs `which` names (each to its seed, if it has one) and returns every
    /// sub-env's observation, split. Called holding the lock.
    fn reset_masked(&self, py: Python<'_>, which: &[(usize, Option<u64>)]) -> PyResult<Py<PyList>> {
        let mut mask = vec![false; self.n];
        let mut seeds: Vec<Option<u64>> = vec![None; self.n];
        for &(k, seed) in which {
            mask[k] = true;
            seeds[k] = seed;
        }
        let options = PyDict::new(py);
        options.set_item("reset_mask", numpy::PyArray1::from_vec(py, mask))?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("seed", seeds)?;
        kwargs.set_item("options", options)?;
        let (obs, _info): (Py<PyAny>, Py<PyAny>) = self
            .venv
            .call_method(py, "reset", (), Some(&kwargs))?
            .extract(py)?;
        Ok(self.split.call1(py, (obs,))?.extract(py)?)
    }

    /// Hands in slot `k`'s action and waits for the step that plays it: its result.
    pub(crate) fn step(
        &self,
        py: Python<'_>,
        k: usize,
        action: Py<PyAny>,
    ) -> Result<SlotStep, String> {
        py.detach(|| {
            self.slots.lock().expect("slots lock").pending[k] = Some(action);
            self.step_if_ready();
            let mut slots = self.slots.lock().expect("slots lock");
            loop {
                if let Some(result) = slots.results[k].take() {
                    return result;
                }
                slots = self.stepped.wait(slots).expect("slots lock");
            }
        })
    }

    /// Steps the vector env if every leased slot has handed its action in (called without
    /// the GIL).
    fn step_if_ready(&self) {
        let mut slots = self.slots.lock().expect("slots lock");
        let played: Vec<usize> = (0..self.n).filter(|&k| slots.leased[k]).collect();
        let ready = !played.is_empty()
            && played
                .iter()
                .all(|&k| slots.pending[k].is_some() && slots.results[k].is_none());
        if !ready {
            return;
        }
        let outcome = Python::attach(|py| self.step_all(py, &mut slots));
        if let Err(message) = outcome {
            // Every episode that handed an action in hears of the failure.
            for k in played {
                slots.pending[k] = None;
                slots.results[k] = Some(Err(message.clone()));
            }
        }
        drop(slots);
        self.stepped.notify_all();
    }

    /// One step of the vector env with the slots' actions (the filler where a slot has none),
    /// every ended sub-env reset after it. Called holding the lock.
    fn step_all(&self, py: Python<'_>, slots: &mut Slots) -> Result<(), String> {
        let fail = |what: &str, e: PyErr| format!("the vector env's {what} raised: {e}");
        let actions: Vec<Py<PyAny>> = (0..self.n)
            .map(|k| match slots.pending[k].take() {
                Some(action) => action,
                None => self.filler.clone_ref(py),
            })
            .collect();
        let batch = self
            .stack
            .call1(py, (actions,))
            .map_err(|e| fail("actions' concatenation", e))?;
        type Batch = (Py<PyAny>, Vec<f64>, Vec<bool>, Vec<bool>, Py<PyAny>);
        let (obs, rewards, terminated, truncated, _info): Batch = self
            .venv
            .call_method1(py, "step", (batch,))
            .and_then(|out| out.extract(py))
            .map_err(|e| fail("step", e))?;
        let obs: Vec<Py<PyAny>> = self
            .split
            .call1(py, (obs,))
            .and_then(|o| o.extract(py))
            .map_err(|e| fail("observations' split", e))?;
        for (k, obs) in obs.into_iter().enumerate() {
            if slots.leased[k] {
                slots.results[k] = Some(Ok(SlotStep {
                    obs,
                    reward: rewards[k],
                    terminated: terminated[k],
                    truncated: truncated[k],
                }));
            }
        }
        let ended: Vec<(usize, Option<u64>)> = (0..self.n)
            .filter(|&k| terminated[k] || truncated[k])
            .map(|k| (k, None))
            .collect();
        if !ended.is_empty() {
            self.reset_masked(py, &ended)
                .map_err(|e| fail("reset of its ended sub-envs", e))?;
        }
        Ok(())
    }
}
