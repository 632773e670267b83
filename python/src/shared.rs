//! State that Python calls share: one lock, waited for with the GIL released, and closable.
//!
//! Contract: [`Shared::with`] runs a closure on the state under its lock with the GIL released,
//! so calls from several Python threads run one after another instead of failing with "Already
//! borrowed", and a thread waiting for the lock never blocks the thread holding it (which may
//! need the GIL after it lets go). The closure must not touch Python objects. After
//! [`Shared::close`] every call raises `RuntimeError` naming `close()`.

use std::sync::Mutex;

use crate::convert::poisoned;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// A state behind one lock; `None` once closed.
pub(crate) struct Shared<S>(Mutex<Option<S>>);

fn closed() -> PyErr {
    PyRuntimeError::new_err("the environment is closed (close() was called)")
}

impl<S: Send> Shared<S> {
    /// Shares `state`.
    pub(crate) fn new(state: S) -> Self {
        Self(Mutex::new(Some(state)))
    }

    /// Runs `f` on the state under its lock, with the GIL released.
    pub(crate) fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut S) -> PyResult<T> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut guard = self.0.lock().map_err(poisoned)?;
            f(guard.as_mut().ok_or_else(closed)?)
        })
    }

    /// Drops the state (closing twice is allowed); later calls raise.
    pub(crate) fn close(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| {
            let state = self.0.lock().map_err(poisoned)?.take();
            // Dropped after the lock is released: freeing a renderer joins its thread.
            drop(state);
            Ok(())
        })
    }

    /// Whether [`Shared::close`] was called.
    pub(crate) fn is_closed(&self, py: Python<'_>) -> PyResult<bool> {
        py.detach(|| Ok(self.0.lock().map_err(poisoned)?.is_none()))
    }
}
