//! One page's render thread: progressive refinement of the newest view.
//!
//! The connection hands every [`Input`] to [`Session::submit`], which
//! replaces the pending one and cancels the frame in progress (the
//! renderer checks its cancel flag before every 16² tile, so a new input
//! stops the old frame within one tile's time). The thread renders, for
//! the newest input:
//! * while the user drags: a quarter-resolution frame, then a half;
//! * when the input stopped: the full-resolution frame with one ray per
//!   pixel, then the scene's anti-aliasing (its `samples` and `antialias`)
//!   as the `final` frame. A scene with `samples = 1` has no second pass:
//!   its full-resolution frame is final.
//!
//! The first view of a connection starts with a quarter-resolution frame
//! so the page shows something at once. Cell classes and blocks carry from
//! frame to frame ([`PrepCache`]): a camera move classifies nothing, an
//! isovalue change only its surface.

use crate::protocol::{frame_message, FrameHeader, Input};
use crate::state::Source;
use dsr::scene::Antialias;
use dsr::{Control, PrepCache, Prepared, Scene};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Instant;
use tokio::sync::mpsc;

/// What the render thread sends to the connection.
#[derive(Debug)]
pub enum Outgoing {
    /// A frame ([`frame_message`]).
    Frame(Vec<u8>),
    /// A JSON text message (a reply or an error).
    Text(String),
}

/// A request answered between frames.
#[derive(Clone, Debug)]
pub enum Request {
    /// The first hit under (x, y) in [0, 1]², from the top-left.
    Pick(f64, f64),
    /// The current view as a scene file.
    Toml,
}

#[derive(Default)]
struct Pending {
    input: Option<Input>,
    generation: u64,
    requests: Vec<Request>,
    quit: bool,
}

struct Shared {
    pending: Mutex<Pending>,
    wake: Condvar,
    cancel: AtomicBool,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, Pending> {
        // a panic while holding the lock leaves plain data behind: go on with it
        self.pending.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// A render thread serving one connection; told to stop when dropped.
///
/// The drop does not wait for the thread: it ends at its next tile (the
/// frame in progress is cancelled) or when its next send finds the
/// connection gone, so a connection task is never blocked on a frame that
/// the task itself would have to receive.
pub struct Session {
    shared: Arc<Shared>,
}

impl Session {
    /// Starts the render thread for `source`, sending to `out`.
    ///
    /// # Errors
    /// If the thread cannot be spawned.
    pub fn start(source: Arc<Source>, out: mpsc::Sender<Outgoing>) -> std::io::Result<Self> {
        let shared =
            Arc::new(Shared { pending: Mutex::default(), wake: Condvar::new(), cancel: AtomicBool::new(false) });
        let s = shared.clone();
        std::thread::Builder::new().name("dsr-view render".into()).spawn(move || {
            Renderer { source, shared: s, out, cache: PrepCache::default(), frame: AtomicU64::new(0) }.run()
        })?;
        Ok(Self { shared })
    }

    /// Makes `input` the view to render, cancelling the frame in progress.
    pub fn submit(&self, input: Input) {
        let mut p = self.shared.lock();
        p.input = Some(input);
        p.generation += 1;
        self.shared.cancel.store(true, Ordering::Relaxed);
        self.shared.wake.notify_one();
    }

    /// Queues `r`, answered before the next frame.
    pub fn request(&self, r: Request) {
        self.shared.lock().requests.push(r);
        self.shared.wake.notify_one();
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.shared.lock().quit = true;
        self.shared.cancel.store(true, Ordering::Relaxed);
        self.shared.wake.notify_one();
    }
}

/// A refinement stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Quarter,
    Half,
    Full,
    AntiAliased,
}

impl Stage {
    fn name(self) -> &'static str {
        match self {
            Stage::Quarter => "1/4",
            Stage::Half => "1/2",
            Stage::Full => "full",
            Stage::AntiAliased => "anti-aliased",
        }
    }
}

/// The stages for an input: while dragging, previews; else full
/// resolution then anti-aliasing (one of them if the scene has one ray per
/// pixel). Adaptive anti-aliasing renders the full-resolution frame as its
/// own first pass, so it is one stage that sends two frames. The
/// connection's first view starts with a quarter frame.
fn stages(drag: bool, first: bool, samples: u32, antialias: Antialias) -> Vec<Stage> {
    let mut v = Vec::new();
    if drag || first {
        v.push(Stage::Quarter);
    }
    if drag {
        v.push(Stage::Half);
    } else if samples == 1 {
        v.push(Stage::Full);
    } else {
        if antialias == Antialias::Grid {
            v.push(Stage::Full);
        }
        v.push(Stage::AntiAliased);
    }
    v
}

/// The scene of a stage: reduced size, and one ray per pixel (one light
/// sample and at most four occlusion rays while previewing) before the
/// anti-aliased stage.
fn stage_scene(full: &Scene, stage: Stage) -> Scene {
    let mut s = full.clone();
    let div = match stage {
        Stage::Quarter => 4,
        Stage::Half => 2,
        Stage::Full | Stage::AntiAliased => 1,
    };
    s.width = full.width.div_ceil(div);
    s.height = full.height.div_ceil(div);
    if stage != Stage::AntiAliased {
        s.samples = 1;
        s.antialias = Antialias::Grid;
    }
    if matches!(stage, Stage::Quarter | Stage::Half) {
        s.settings.light_samples = 1;
        if let Some(ao) = &mut s.settings.ambient_occlusion {
            ao.samples = ao.samples.min(4);
        }
    }
    s
}

struct Renderer {
    source: Arc<Source>,
    shared: Arc<Shared>,
    out: mpsc::Sender<Outgoing>,
    cache: PrepCache,
    frame: AtomicU64,
}

impl Renderer {
    fn run(mut self) {
        let mut current: Option<Input> = None;
        let mut done = 0u64;
        let mut first = true;
        loop {
            let (fresh, requests) = {
                let mut p = self.shared.lock();
                while !p.quit && p.generation == done && p.requests.is_empty() {
                    p = self.shared.wake.wait(p).unwrap_or_else(std::sync::PoisonError::into_inner);
                }
                if p.quit {
                    return;
                }
                let fresh = p.generation != done;
                if fresh {
                    done = p.generation;
                    current = p.input.clone();
                    self.shared.cancel.store(false, Ordering::Relaxed);
                }
                (fresh, std::mem::take(&mut p.requests))
            };
            let Some(input) = current.clone() else {
                for _ in requests {
                    self.error("no view yet: send an input first");
                }
                continue;
            };
            let scene = match self.source.scene_for(&input) {
                Ok(s) => s,
                Err(e) => {
                    self.error(&e);
                    continue;
                }
            };
            for r in requests {
                if !self.answer(&r, &input, &scene) {
                    return;
                }
            }
            if fresh {
                for stage in stages(input.drag, first, scene.samples, scene.antialias) {
                    if self.shared.lock().generation != done {
                        break;
                    }
                    match self.render(&scene, stage) {
                        Ok(true) => {}
                        Ok(false) => return,
                        Err(dsr::Error::Cancelled) => break,
                        Err(e) => {
                            self.error(&e.to_string());
                            break;
                        }
                    }
                }
                first = false;
            }
        }
    }

    /// Renders and sends one stage; `Ok(false)`: the connection is gone.
    fn render(&mut self, full: &Scene, stage: Stage) -> dsr::Result<bool> {
        let scene = stage_scene(full, stage);
        let t = Instant::now();
        let prep = Prepared::with_cache(&scene, &mut self.cache)?;
        // adaptive anti-aliasing: its first pass is the full-resolution frame
        let sent = AtomicBool::new(true);
        let first_pass = |img: &dsr::Image| {
            let rays = u64::from(img.width) * u64::from(img.height);
            let header = self.header(Stage::Full, false, img, t, rays, None);
            let ok = img.to_png().is_ok_and(|png| self.send(Outgoing::Frame(frame_message(&header, &png))));
            sent.store(ok, Ordering::Relaxed);
        };
        let control = Control { cancel: Some(&self.shared.cancel), progress: None, first_pass: Some(&first_pass) };
        let out = dsr::render(&prep, &control)?;
        if !sent.load(Ordering::Relaxed) {
            return Ok(false);
        }
        let png = out.image.to_png()?;
        let last = stage == Stage::AntiAliased || (stage == Stage::Full && full.samples == 1);
        let header = self.header(stage, last, &out.image, t, out.stats.primary_rays, Some(out.stats.primary_hits));
        Ok(self.send(Outgoing::Frame(frame_message(&header, &png))))
    }

    /// The header of the next frame.
    fn header(
        &self,
        stage: Stage,
        last: bool,
        img: &dsr::Image,
        t: Instant,
        rays: u64,
        hits: Option<u64>,
    ) -> FrameHeader {
        FrameHeader {
            frame: self.frame.fetch_add(1, Ordering::Relaxed) + 1,
            quality: if last { "final" } else { "preview" },
            stage: stage.name(),
            width: img.width,
            height: img.height,
            ms: t.elapsed().as_secs_f64() * 1e3,
            rays,
            hits,
        }
    }

    /// Sends `o`; false: the connection is gone.
    fn send(&self, o: Outgoing) -> bool {
        self.out.blocking_send(o).is_ok()
    }

    /// Answers `r`; false: the connection is gone.
    fn answer(&mut self, r: &Request, input: &Input, scene: &Scene) -> bool {
        let reply = match r {
            Request::Toml => match self.source.toml_for(input) {
                Ok(text) => serde_json::json!({ "type": "toml", "text": text }),
                Err(e) => serde_json::json!({ "type": "error", "message": e }),
            },
            Request::Pick(x, y) => match self.pick(scene, *x, *y) {
                Ok(p) => serde_json::json!({ "type": "pick", "point": p }),
                Err(e) => serde_json::json!({ "type": "error", "message": e.to_string() }),
            },
        };
        self.send(Outgoing::Text(reply.to_string()))
    }

    /// The world point first hit under (x, y) of the full-size image.
    fn pick(&mut self, scene: &Scene, x: f64, y: f64) -> dsr::Result<Option<[f64; 3]>> {
        if !(0.0..=1.0).contains(&x) || !(0.0..=1.0).contains(&y) {
            return Err(dsr::Error::invalid(format!("pick ({x}, {y}) is outside the image [0, 1]²")));
        }
        let (fx, fy) = (x * scene.width as f64, y * scene.height as f64);
        let (px, py) = ((fx as u32).min(scene.width - 1), (fy as u32).min(scene.height - 1));
        let ray = scene.camera.ray(px, py, fx - px as f64, fy - py as f64, scene.width, scene.height);
        let prep = Prepared::with_cache(scene, &mut self.cache)?;
        Ok(prep.intersect(&ray, 0.0, f64::INFINITY).map(|h| h.point.to_array()))
    }

    fn error(&self, message: &str) {
        let _ = self
            .out
            .blocking_send(Outgoing::Text(serde_json::json!({ "type": "error", "message": message }).to_string()));
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn stages_preview_while_dragging_and_end_final() {
        let (grid, adaptive) = (Antialias::Grid, Antialias::Adaptive);
        assert_eq!(stages(true, false, 3, grid), [Stage::Quarter, Stage::Half]);
        assert_eq!(stages(false, false, 3, grid), [Stage::Full, Stage::AntiAliased]);
        assert_eq!(stages(false, true, 3, grid), [Stage::Quarter, Stage::Full, Stage::AntiAliased]);
        assert_eq!(stages(false, false, 1, grid), [Stage::Full]);
        assert_eq!(stages(false, false, 1, adaptive), [Stage::Full]);
        // the adaptive pass sends its first pass as the full frame
        assert_eq!(stages(false, false, 3, adaptive), [Stage::AntiAliased]);
        assert_eq!(stages(true, false, 3, adaptive), [Stage::Quarter, Stage::Half]);
    }
}
