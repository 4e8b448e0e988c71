//! `dagger_lab.Trainer`: one algorithm on one seed, an iteration at a time. The run goes on
//! in a thread of its own and waits on a channel after each iteration until Python asks for
//! the next.

use std::panic::AssertUnwindSafe;
use std::sync::{mpsc, Arc, Mutex};

use imitation::IterationRecord;
use learners::model_file::SavedPolicy;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::gym::Stopped;
use crate::train::{iteration_dict, run_dict, CheckedPlan, Plan, Policy, Run};

/// What a stepping run's thread reports.
enum Report {
    /// An iteration's record and policy.
    Iteration(Box<IterationRecord>, SavedPolicy),
    /// The run ended: its records and returned policy, or its failure's message.
    Finished(Result<Run, Option<String>>),
}

/// One algorithm on one seed, an iteration at a time: the run goes on in its own thread,
/// waiting after each iteration until `iteration()` asks for the next.
#[pyclass(module = "dagger_lab._core")]
pub(crate) struct Trainer {
    plan: Arc<Plan>,
    /// Lets the run go on for one iteration (dropped: the run stops).
    go: Option<mpsc::SyncSender<()>>,
    reports: Mutex<mpsc::Receiver<Report>>,
    records: Vec<IterationRecord>,
    policy: Option<Py<Policy>>,
    finished: Option<Py<PyDict>>,
}

#[pymethods]
impl Trainer {
    /// A stepping run of `plan`, which names one algorithm and one seed.
    #[new]
    fn new(plan: PyRef<'_, CheckedPlan>) -> PyResult<Trainer> {
        let plan = Arc::clone(&plan.0);
        if plan.algorithms.len() != 1 || plan.seeds.len() != 1 {
            return Err(PyValueError::new_err(format!(
                "a Trainer runs one algorithm on one seed, got {} and {}",
                plan.algorithms.len(),
                plan.seeds.len()
            )));
        }
        let pool = plan.pool()?;
        let (go, wait) = mpsc::sync_channel::<()>(0);
        // Shared by reference with the pool's thread, which runs the iterations.
        let wait = Mutex::new(wait);
        let (report, reports) = mpsc::sync_channel::<Report>(0);
        let shared = Arc::clone(&plan);
        std::thread::Builder::new()
            .name("dagger-lab trainer".into())
            .spawn(move || {
                let plan = shared;
                // Not a step before the first `iteration()`.
                if wait.lock().expect("wait lock").recv().is_err() {
                    return;
                }
                let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| {
                    pool.install(|| {
                        plan.run(&plan.algorithms[0], plan.seeds[0], &mut |record, policy| {
                            let told =
                                report.send(Report::Iteration(Box::new(record.clone()), policy()));
                            // The trainer dropped: stop the run here.
                            if told.is_err() || wait.lock().expect("wait lock").recv().is_err() {
                                std::panic::resume_unwind(Box::new(Stopped));
                            }
                        })
                    })
                }));
                let finished = match outcome {
                    Ok(Ok(run)) => Ok(run),
                    Ok(Err(message)) => Err(Some(message)),
                    Err(payload) if payload.is::<Stopped>() => Err(None),
                    Err(payload) => Err(Some(panic_message(&payload))),
                };
                let _ = report.send(Report::Finished(finished));
            })
            .map_err(|e| {
                PyRuntimeError::new_err(format!("cannot start the trainer's thread: {e}"))
            })?;
        Ok(Trainer {
            plan,
            go: Some(go),
            reports: Mutex::new(reports),
            records: Vec::new(),
            policy: None,
            finished: None,
        })
    }

    /// Runs the next iteration and returns its record (a dict of one-value columns), or
    /// `None` once every iteration has run (`policy` is then the one the algorithm returns).
    fn iteration(&mut self, py: Python<'_>) -> PyResult<Option<Py<PyDict>>> {
        let Some(go) = &self.go else {
            return Ok(None);
        };
        let report = py.detach(|| {
            go.send(())
                .ok()
                .and_then(|()| self.reports.lock().expect("reports lock").recv().ok())
        });
        let (algorithm, seed) = (&self.plan.algorithms[0], self.plan.seeds[0]);
        match report {
            Some(Report::Iteration(record, saved)) => {
                self.policy = Some(Py::new(py, self.plan.policy(py, saved))?);
                self.records.push(*record);
                let last = std::slice::from_ref(self.records.last().expect("just pushed"));
                Ok(Some(iteration_dict(py, last)?.unbind()))
            }
            Some(Report::Finished(Ok(run))) => {
                self.go = None;
                let name = algorithm.to_string();
                let (done, returned) = run_dict(py, &self.plan, &name, seed, &run)?;
                self.policy = Some(returned);
                self.finished = Some(done);
                Ok(None)
            }
            Some(Report::Finished(Err(message))) => {
                self.go = None;
                Err(self.plan.stopped(py, algorithm, seed, message, Vec::new()))
            }
            None => {
                self.go = None;
                Err(self.plan.stopped(
                    py,
                    algorithm,
                    seed,
                    Some("the trainer's thread ended".into()),
                    Vec::new(),
                ))
            }
        }
    }

    /// The latest iteration's policy; after the last, the one the algorithm returns (DAgger's
    /// best on validation); `None` before the first iteration.
    #[getter]
    fn policy(&self, py: Python<'_>) -> Option<Py<Policy>> {
        self.policy.as_ref().map(|p| p.clone_ref(py))
    }

    /// The records so far, as `train`'s runs give them.
    #[getter]
    fn records<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        iteration_dict(py, &self.records)
    }

    /// The finished run as `train` gives it (`None` until the last `iteration()` returned
    /// `None`).
    #[getter]
    fn run(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.finished.as_ref().map(|d| d.clone_ref(py))
    }
}

/// The text of a panic's payload.
fn panic_message(payload: &Box<dyn std::any::Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "the run panicked".into())
}
