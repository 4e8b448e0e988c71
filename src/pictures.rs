//! Moving pictures of an episode: who plays it (a saved policy or the task's expert), the
//! episode played and drawn decision by decision, and where the pictures go: numbered PNG
//! frames with a contact sheet (`frames`), and an animated GIF (`frames`, `report.html`).

use std::path::Path;

use anyhow::{Context, Result};
use image::codecs::gif::{GifEncoder, Repeat};
use image::ImageEncoder as _;
use imitation::{Action, Env, EpisodeSpec, Expert, Features, LearnedPolicy, Progress, Split};
use learners::{model_file, SavedModel};

use crate::tasks::{Drawing, Frame, State, Task};

/// Who plays a frames episode: a saved policy (on the features it sees) or the game's expert.
pub struct Player<'a, E: Env> {
    env: &'a E,
    policy: Option<(String, LearnedPolicy<SavedModel>)>,
    expert: &'a dyn Expert<E>,
    features: Features,
    rng: imitation::seed::Rng,
}

impl<'a, E: Env> Player<'a, E> {
    /// The policy at `policy` if given (checked against `env`), else `expert`; `seed` seeds a
    /// mixture policy's draws.
    pub fn new(
        env: &'a E,
        policy: Option<&Path>,
        expert: &'a dyn Expert<E>,
        seed: u64,
    ) -> Result<Self> {
        Ok(Player {
            env,
            policy: policy.map(|p| load_policy(p, env)).transpose()?,
            expert,
            features: env.feature_space().buffer(),
            rng: imitation::seed::rng(seed, &[imitation::seed::salt::FRAMES]),
        })
    }

    /// The episode a frames run plays: the first training episode of `seed` (a stage
    /// generated from it; the kart at the start line).
    pub fn start(&self, seed: u64) -> E::State {
        self.env.reset(&EpisodeSpec {
            split: Split::Train,
            iteration: 1,
            index: 0,
            seed,
        })
    }

    /// The action in `state` at decision `step`.
    pub fn act(&mut self, state: &E::State, step: usize) -> Action {
        match &self.policy {
            Some((_, p)) => {
                self.env.observe(state, &mut self.features);
                p.act(self.features.row(), step, &mut self.rng)
            }
            None => self.expert.act(self.env, state, &mut self.rng),
        }
    }

    /// Who played, for the report.
    pub fn name(&self, expert: &'a str) -> &str {
        self.policy.as_ref().map_or(expert, |(a, _)| a.as_str())
    }
}

/// Plays `state` on with `player` for at most `decisions` decisions, giving `sink` a picture
/// before each decision (and, `every_step`, of the game steps inside it) and one of where the
/// episode ended; returns the last state.
pub fn play<T: Task>(
    drawing: &Drawing<T>,
    env: &T::Env,
    player: &mut Player<'_, T::Env>,
    mut state: State<T>,
    decisions: u32,
    every_step: bool,
    sink: &mut dyn FnMut(Frame) -> Result<()>,
) -> Result<State<T>> {
    for step in 0..decisions as usize {
        sink((drawing.picture)(env, &state)?)?;
        let action = player.act(&state, step);
        if every_step {
            for picture in (drawing.between)(env, &state, &action)? {
                sink(picture)?;
            }
        }
        if env.step(&mut state, action) == Progress::Done {
            break;
        }
    }
    sink((drawing.picture)(env, &state)?)?;
    Ok(state)
}

/// A saved policy, checked to fit the game's features and actions.
pub fn load_policy(path: &Path, env: &impl Env) -> Result<(String, LearnedPolicy<SavedModel>)> {
    let saved = model_file::load_policy(path)?;
    let policy = saved.to_policy();
    let (dim, actions) = (env.feature_space().dim(), env.action_space());
    for (_, model) in policy.models() {
        let found = model.features();
        if found != dim {
            anyhow::bail!(
                "{}: a model of {found} features, this game has {dim} (a policy of another game?)",
                path.display()
            );
        }
        if model.action_space() != actions {
            anyhow::bail!(
                "{}: a model that chooses {:?}, this game takes {actions:?}",
                path.display(),
                model.action_space()
            );
        }
    }
    Ok((saved.algorithm, policy))
}

/// Writes frames as they come (`frame-0000.png`, ...) and keeps a thinning sample of them for
/// the contact sheet, so a long episode never sits in memory.
pub struct FrameWriter<'a> {
    out: &'a Path,
    written: usize,
    /// Every `stride`-th frame so far, with its number.
    kept: Vec<(usize, Frame)>,
    stride: usize,
}

/// Frames kept for the sheet at most (it shows up to 16 of them).
const KEPT: usize = 32;

impl FrameWriter<'_> {
    pub fn new(out: &Path) -> FrameWriter<'_> {
        FrameWriter {
            out,
            written: 0,
            kept: Vec::new(),
            stride: 1,
        }
    }

    pub fn push(&mut self, frame: Frame) -> Result<()> {
        let path = self.out.join(format!("frame-{:04}.png", self.written));
        write_png(&path, &frame)?;
        if self.written.is_multiple_of(self.stride) {
            self.kept.push((self.written, frame));
            if self.kept.len() > KEPT {
                self.stride *= 2;
                let stride = self.stride;
                self.kept.retain(|(k, _)| k % stride == 0);
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Writes `sheet.png`: up to 16 of the frames, evenly spaced, 4 a row, quartered when large.
    pub fn finish(self) -> Result<usize> {
        let path = self.out.join("sheet.png");
        let Some((_, first)) = self.kept.first() else {
            return Ok(0);
        };
        let (w, h) = first.dimensions();
        let shrink = if w > 400 { 4 } else { 1 };
        let picked: Vec<&Frame> = self
            .kept
            .iter()
            .step_by(self.kept.len().div_ceil(16).max(1))
            .map(|(_, f)| f)
            .collect();
        let (fw, fh) = (w / shrink, h / shrink);
        let columns = 4.min(picked.len()) as u32;
        let rows = (picked.len() as u32).div_ceil(columns);
        let mut sheet = image::RgbaImage::from_pixel(
            columns * (fw + 2),
            rows * (fh + 2),
            image::Rgba([0, 0, 0, 255]),
        );
        for (k, frame) in picked.iter().enumerate() {
            let small =
                image::imageops::resize(*frame, fw, fh, image::imageops::FilterType::Triangle);
            let (x0, y0) = (
                k as u32 % columns * (fw + 2) + 1,
                k as u32 / columns * (fh + 2) + 1,
            );
            image::imageops::replace(&mut sheet, &small, i64::from(x0), i64::from(y0));
        }
        write_png(&path, &sheet)?;
        Ok(self.written)
    }
}

/// Writes a frame as a PNG file, atomically.
pub fn write_png(path: &Path, frame: &Frame) -> Result<()> {
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(
            frame.as_raw(),
            frame.width(),
            frame.height(),
            image::ColorType::Rgba8,
        )
        .and_then(|()| {
            imitation::files::write_atomically(path, &bytes).map_err(image::ImageError::IoError)
        })
        .with_context(|| format!("cannot write {}", path.display()))
}

/// An animated GIF of an episode at real game speed (a frame a decision), built as the frames
/// come: the `image` crate's encoder quantises each frame to its own palette (NeuQuant), and
/// frames wider than [`GIF_MAX_WIDTH`] are halved until they fit, so that a 60 s Mario stage
/// (320 x 256) stays well under 5 MB and a kart lap (800 x 600) is drawn at 400 x 300.
pub struct GifWriter {
    encoder: GifEncoder<SharedBytes>,
    bytes: SharedBytes,
    frames: usize,
    /// Frames a second it shows.
    rate: f64,
}

/// A byte buffer the GIF encoder writes into and [`GifWriter::finish`] reads back (the
/// encoder keeps its writer until it is dropped, when it writes the GIF's trailer).
#[derive(Clone, Default)]
struct SharedBytes(std::rc::Rc<std::cell::RefCell<Vec<u8>>>);

impl std::io::Write for SharedBytes {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(data);
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The widest frame a GIF keeps (wider ones are halved).
pub const GIF_MAX_WIDTH: u32 = 400;

/// `frame` at half its width and height, each pixel the mean of the 2x2 it covers (rounded
/// half up; an odd last row or column is dropped): a GIF frame's downscale, several times
/// faster than a general resampling filter.
fn halve(frame: &Frame) -> Frame {
    let (w, h) = (frame.width() / 2, frame.height() / 2);
    let (stride, src) = (frame.width() as usize * 4, frame.as_raw());
    let mut out = vec![0u8; w as usize * h as usize * 4];
    for (y, row) in out.chunks_exact_mut(w as usize * 4).enumerate() {
        let (top, bottom) = (&src[2 * y * stride..], &src[(2 * y + 1) * stride..]);
        for (x, pixel) in row.chunks_exact_mut(4).enumerate() {
            for (c, value) in pixel.iter_mut().enumerate() {
                let at = 8 * x + c;
                let sum = u16::from(top[at])
                    + u16::from(top[at + 4])
                    + u16::from(bottom[at])
                    + u16::from(bottom[at + 4]);
                *value = ((sum + 2) / 4) as u8;
            }
        }
    }
    Frame::from_raw(w, h, out).expect("a buffer of the frame's size")
}

impl GifWriter {
    /// An empty animation of `rate` frames a second (a game's
    /// [`decisions_per_second`](imitation::Env::decisions_per_second) for one a decision) that
    /// loops forever.
    pub fn at_rate(rate: f64) -> Result<GifWriter> {
        if !(rate.is_finite() && rate > 0.0) {
            anyhow::bail!("a GIF of {rate} frames a second cannot be played");
        }
        // Speed 10 of 1..=30: NeuQuant samples every 10th pixel, the `gif` crate's default.
        let bytes = SharedBytes::default();
        let mut encoder = GifEncoder::new_with_speed(bytes.clone(), 10);
        encoder
            .set_repeat(Repeat::Infinite)
            .context("cannot start a GIF")?;
        Ok(GifWriter {
            encoder,
            bytes,
            frames: 0,
            rate,
        })
    }

    /// Adds a frame, shown for one frame of the GIF's rate.
    pub fn push(&mut self, frame: &Frame) -> Result<()> {
        let mut buffer = frame.clone();
        while buffer.width() > GIF_MAX_WIDTH {
            buffer = halve(&buffer);
        }
        // GIF delays count hundredths of a second: frame k ends at round(100 (k+1) / rate),
        // so that 30 frames a second alternate 3, 3 and 4 and keep time (and the framework's
        // 6 a 210 ms decision 4 and 3).
        // (A hair above: a half that the rate's own rounding put just below rounds up, as it
        // would in exact arithmetic.)
        let end = |k: usize| (100.0 * k as f64 / self.rate + 1e-9).round() as u64;
        let hundredths = end(self.frames + 1) - end(self.frames);
        let delay = image::Delay::from_numer_denom_ms(10 * hundredths as u32, 1);
        self.encoder
            .encode_frame(image::Frame::from_parts(buffer, 0, 0, delay))
            .context("cannot encode a GIF frame")?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the animation to `path` (atomically); returns its number of frames.
    pub fn finish(self, path: &Path) -> Result<usize> {
        let GifWriter {
            encoder,
            bytes,
            frames,
            ..
        } = self;
        drop(encoder);
        let bytes = bytes.0.take();
        imitation::files::write_atomically(path, &bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(frames)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halving_averages_each_two_by_two_block_rounding_half_up() {
        // 4 x 2 pixels: the left block's red 0, 1, 2, 3 (mean 1.5: 2), the right one's 10s.
        let mut frame = Frame::new(5, 3);
        for (x, y, pixel) in frame.enumerate_pixels_mut() {
            let red = if x < 2 { (x + 2 * y) as u8 } else { 10 };
            *pixel = image::Rgba([red, 7, 255, 255]);
        }
        let half = halve(&frame);
        assert_eq!(
            half.dimensions(),
            (2, 1),
            "the odd column and row are dropped"
        );
        assert_eq!(half.get_pixel(0, 0).0, [2, 7, 255, 255]);
        assert_eq!(half.get_pixel(1, 0).0, [10, 7, 255, 255]);
    }
}
