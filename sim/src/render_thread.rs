//! A renderer on a thread of its own, fed from any thread.
//!
//! Contract: [`RenderThread::spawn`] starts one worker thread that opens the EGL context and the
//! [`Renderer`] (a bad camera or size is returned by `spawn` itself); [`RenderThread::render`]
//! sends a copy of the caller's `MjData` (and an optional [`Overlay`]) to it and blocks until
//! the RGB image comes back, the same bytes [`Renderer::render`] gives on the caller's thread.
//! Requests from several threads are served one at a time, in arrival order. Dropping the
//! `RenderThread` closes its channel and joins the worker, which frees the context on the thread
//! that made it. Why a thread: an EGL context is current on one thread, and one context per
//! calling thread grows memory with every short-lived thread that renders (Python threads).

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use mujoco_rs::prelude::*;

use crate::error::{SimError, SimResult};
use crate::overlay::Overlay;
use crate::render::{RenderOptions, Renderer};

/// One frame to draw: the state, what to draw over it, where to send the image.
struct Request {
    data: Box<MjData<Arc<MjModel>>>,
    overlay: Option<Overlay>,
    reply: Sender<SimResult<Vec<u8>>>,
}

/// A [`Renderer`] living on its own thread; see the module docs.
#[derive(Debug)]
pub struct RenderThread {
    requests: Option<Sender<Request>>,
    worker: Option<JoinHandle<()>>,
}

fn gone() -> SimError {
    SimError::Render("the render thread has stopped".into())
}

fn serve(mut renderer: Renderer, requests: Receiver<Request>) {
    for mut r in requests {
        let image = match &r.overlay {
            Some(o) => renderer.render_overlay(&mut r.data, o),
            None => renderer.render(&mut r.data),
        }
        .map(<[u8]>::to_vec);
        // The caller may have stopped waiting (its thread ended); the frame is then dropped.
        let _ = r.reply.send(image);
    }
}

impl RenderThread {
    /// Starts the worker and opens its renderer for `model` with `options`.
    pub fn spawn(model: Arc<MjModel>, options: RenderOptions) -> SimResult<Self> {
        let (requests, inbox) = channel::<Request>();
        let (ready, opened) = channel::<SimResult<()>>();
        let worker = std::thread::Builder::new()
            .name("hrigym-render".into())
            .spawn(move || match Renderer::new(&model, &options) {
                Ok(r) => {
                    let _ = ready.send(Ok(()));
                    serve(r, inbox);
                }
                Err(e) => {
                    let _ = ready.send(Err(e));
                }
            })
            .map_err(|e| SimError::Render(format!("cannot start the render thread: {e}")))?;
        match opened.recv() {
            Ok(Ok(())) => Ok(Self {
                requests: Some(requests),
                worker: Some(worker),
            }),
            Ok(Err(e)) => {
                let _ = worker.join();
                Err(e)
            }
            Err(_) => {
                let _ = worker.join();
                Err(gone())
            }
        }
    }

    /// The RGB image of `data`'s state (with `overlay` drawn in, if given).
    pub fn render(
        &self,
        data: &MjData<Arc<MjModel>>,
        overlay: Option<Overlay>,
    ) -> SimResult<Vec<u8>> {
        let (reply, answer) = channel();
        self.requests
            .as_ref()
            .ok_or_else(gone)?
            .send(Request {
                data: Box::new(data.clone()),
                overlay,
                reply,
            })
            .map_err(|_| gone())?;
        answer.recv().map_err(|_| gone())?
    }
}

impl Drop for RenderThread {
    fn drop(&mut self) {
        // Closing the channel ends the worker's loop; joining frees its context now.
        self.requests.take();
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}
