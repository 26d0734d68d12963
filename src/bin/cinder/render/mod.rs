//! `cinder render`: plays checkpoints' deterministic evaluation episodes exactly as
//! `cinder eval` does, prints their returns, and writes what they look like as a GIF, an MP4
//! or numbered PNG frames; several checkpoints are tiled side by side on the same start states.
//!
//! The pieces: [`record`] plays the episodes through the library's evaluation and keeps each
//! step's state; [`scene`] draws a state as Gymnasium does (Pendulum-v1 in pure Rust,
//! Walker2d-v4 through MuJoCo's renderer with the `render` feature); [`canvas`] tiles and
//! labels the frames; [`encode`] writes them, atomically.

mod canvas;
mod encode;
mod palette;
mod pendulum;
mod record;
mod scene;
#[cfg(feature = "render")]
mod walker2d;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::{Duration, Instant};

use clap::Args;

use crate::eval::{chosen_eval_seed, eval_line};
use canvas::{Image, text_scale};
use cinder::checkpoint::Checkpoint;
use encode::{FrameSink, Output};
use record::Played;
use scene::Scene;

/// `cinder render`'s command line.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A checkpoint folder (RUN/best, RUN/last, RUN/checkpoints/step_N); repeat it to tile
    /// several policies side by side, left to right, all on the same start states.
    #[arg(long = "checkpoint", value_name = "PATH", required = true)]
    checkpoints: Vec<PathBuf>,
    /// Episodes, played one after another.
    #[arg(long, value_name = "N", default_value_t = 1)]
    episodes: usize,
    /// Evaluation seed [default: the first checkpoint's run's own, as `cinder eval`'s].
    #[arg(long, value_name = "N", conflicts_with = "episodes_of_run_seed")]
    seed: Option<u64>,
    /// Play the evaluation episodes of the run with this train.seed.
    #[arg(long, value_name = "N")]
    episodes_of_run_seed: Option<u64>,
    /// Width of one tile in pixels [default: Gymnasium's, 500 for Pendulum-v1, 480 for
    /// Walker2d-v4].
    #[arg(long, value_name = "W", requires = "height")]
    width: Option<u32>,
    /// Height of one tile in pixels [default: Gymnasium's].
    #[arg(long, value_name = "H", requires = "width")]
    height: Option<u32>,
    /// Frames per second of the output [default: the env's real time, 30 for Pendulum-v1,
    /// 125 for Walker2d-v4]; a GIF keeps every k-th frame to play at most 30 per second.
    #[arg(long, value_name = "F")]
    fps: Option<f64>,
    /// Walker2d-v4: draw with a 1024-pixel shadow map and no multisampling instead of
    /// Gymnasium's 4096 pixels and 4 samples, about three times as fast (0.12 / 255 mean
    /// difference from Gymnasium's frame; docs/benchmarks.md).
    #[arg(long)]
    fast: bool,
    /// OUT.gif, OUT.mp4 (encoded by ffmpeg) or DIR/ (numbered PNG frames).
    #[arg(short = 'o', long = "out", value_name = "OUT")]
    out: PathBuf,
}

/// One tile: a checkpoint's label and its played episodes.
struct Tile {
    label: String,
    played: Played,
}

/// Runs `cinder render`; the error is one line for the user.
pub fn run(args: RenderArgs) -> Result<(), String> {
    // Cheap checks first, so that bad input fails before any episode is played.
    let output = Output::parse(&args.out)?;
    output.check()?;
    if args.episodes == 0 {
        return Err("--episodes must be at least 1".into());
    }
    if let Some(fps) = args.fps.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(format!("--fps {fps}: give a positive frame rate"));
    }
    let mut opened = Vec::new();
    for dir in &args.checkpoints {
        opened.push((dir, Checkpoint::open(dir).map_err(|e| e.to_string())?));
    }
    let env_id = opened[0].1.config.env.id.clone();
    if let Some((dir, other)) = opened.iter().find(|(_, c)| c.config.env.id != env_id) {
        return Err(format!(
            "{} is a {} checkpoint, {} is {env_id}: tiles must show one env; render them apart",
            dir.display(),
            other.config.env.id,
            opened[0].0.display()
        ));
    }
    let look = gymnasium_look(&env_id)?;
    let (width, height) = (args.width.unwrap_or(look.width), args.height.unwrap_or(look.height));
    let mut scene = scene_for(&env_id, width, height, args.fast)?;
    let seed = chosen_eval_seed(&opened[0].1.config, args.seed, args.episodes_of_run_seed);
    let mut tiles = Vec::new();
    for (dir, ckpt) in &opened {
        let played = record::play(dir, ckpt, args.episodes, seed)?;
        println!("{}", eval_line(dir, ckpt, &played.result, seed));
        let returns: Vec<String> =
            played.result.returns.iter().map(|r| format!("{r:.2}")).collect();
        println!("  returns: {}", returns.join(", "));
        tiles.push(Tile { label: dir.display().to_string(), played });
    }
    let movie = Movie { tiles: &tiles, env_id, width, height, fast: args.fast };
    movie.write(scene.as_mut(), &output, args.fps.unwrap_or(look.fps))
}

/// Threads that draw frames (software rendering: one per core, up to this many).
const DRAW_THREADS: usize = 2;

/// Why drawing stopped early.
enum Stop {
    /// Ctrl-C or SIGTERM.
    Interrupted,
    /// A frame could not be drawn or encoded.
    Failed(String),
}

/// Tiles drawn side by side, frame after frame, by scenes of `env_id`.
struct Movie<'a> {
    tiles: &'a [Tile],
    env_id: String,
    width: u32,
    height: u32,
    /// `--fast`.
    fast: bool,
}

impl Movie<'_> {
    /// `(episode, frame)` of every frame: per episode, as many frames as its longest tile has.
    fn timeline(&self) -> Vec<(usize, usize)> {
        let episodes = self.tiles[0].played.episodes.len();
        (0..episodes)
            .flat_map(|e| {
                let frames = self.tiles.iter().map(|t| t.played.episodes[e].len()).max();
                (0..frames.unwrap_or(0)).map(move |k| (e, k))
            })
            .collect()
    }

    /// Frame `k` of episode `episode`, every tile drawn and labelled; a tile whose episode
    /// ended holds its last frame.
    fn compose(&self, scene: &mut dyn Scene, episode: usize, k: usize) -> Result<Image, String> {
        let mut canvas = Image::new(self.width * self.tiles.len() as u32, self.height);
        let mut tile_image = Image::new(self.width, self.height);
        let episodes = self.tiles[0].played.episodes.len();
        for (i, tile) in self.tiles.iter().enumerate() {
            let frames = &tile.played.episodes[episode];
            let frame = &frames[k.min(frames.len() - 1)];
            scene.draw(&frame.state, frame.action.as_deref(), &mut tile_image)?;
            let done = if k + 1 >= frames.len() { " (done)" } else { "" };
            let lines = [
                tile.label.clone(),
                format!("episode {}/{episodes} step {}", episode + 1, frame.step),
                format!("return {:.1}{done}", frame.return_so_far),
            ];
            tile_image.overlay(&lines, text_scale(self.width));
            canvas.blit(&tile_image, i as u32 * self.width);
        }
        Ok(canvas)
    }

    /// Draws and encodes every kept frame of a `fps` stream into `output`, and says what it
    /// wrote and how fast.
    fn write(&self, scene: &mut dyn Scene, output: &Output, fps: f64) -> Result<(), String> {
        let stride = output.stride(fps);
        let out_fps = fps / stride as f64;
        let frames: Vec<(usize, usize)> = self.timeline().into_iter().step_by(stride).collect();
        let canvas_width = self.width * self.tiles.len() as u32;
        let mut sink = output.open(canvas_width, self.height, out_fps)?;
        let interrupted = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&interrupted);
        ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
            .map_err(|e| format!("installing the Ctrl-C handler: {e}"))?;
        let (drawing, mut encoding) = self
            .draw_into(scene, &frames, sink.as_mut(), &interrupted)
            .map_err(|e| match e {
            Stop::Interrupted => format!("interrupted: {} not written", output.path().display()),
            Stop::Failed(e) => e,
        })?;
        let start = Instant::now();
        sink.finish()?;
        encoding += start.elapsed();
        let kept = if stride > 1 {
            let nth = match stride {
                2 => "2nd".to_string(),
                3 => "3rd".to_string(),
                n => format!("{n}th"),
            };
            format!(" (every {nth} frame of {fps} fps: GIF delays are whole 1/100 s)")
        } else {
            String::new()
        };
        let per_second = |d: Duration| frames.len() as f64 / d.as_secs_f64().max(1e-9);
        println!(
            "wrote {}: {} frames of {canvas_width}x{} at {out_fps} fps{kept}; drawing {:.1} s \
             ({:.0} frames/s), encoding {:.1} s ({:.0} frames/s)",
            output.path().display(),
            frames.len(),
            self.height,
            drawing.as_secs_f64(),
            per_second(drawing),
            encoding.as_secs_f64(),
            per_second(encoding)
        );
        Ok(())
    }

    /// Draws `frames` and pushes them to `sink` in order; returns the time spent drawing (or
    /// waiting for drawn frames) and encoding. Frames are dealt round robin to this thread
    /// (with `scene`) and [`DRAW_THREADS`]` - 1` more, each with a scene of its own.
    fn draw_into(
        &self,
        scene: &mut dyn Scene,
        frames: &[(usize, usize)],
        sink: &mut dyn FrameSink,
        interrupted: &AtomicBool,
    ) -> Result<(Duration, Duration), Stop> {
        let lanes = std::thread::available_parallelism().map_or(1, |n| n.get()).min(DRAW_THREADS);
        std::thread::scope(|threads| {
            let mut helpers = Vec::new();
            for lane in 1..lanes {
                let (sender, receiver) = sync_channel(2);
                helpers.push(receiver);
                threads.spawn(move || self.draw_lane(frames, lane, lanes, sender));
            }
            let (mut drawing, mut encoding) = (Duration::ZERO, Duration::ZERO);
            for (i, &(episode, k)) in frames.iter().enumerate() {
                if interrupted.load(Ordering::Relaxed) {
                    return Err(Stop::Interrupted);
                }
                let start = Instant::now();
                let image = match i % lanes {
                    0 => self.compose(scene, episode, k),
                    lane => helpers[lane - 1]
                        .recv()
                        .unwrap_or_else(|_| Err("a drawing thread stopped".into())),
                }
                .map_err(Stop::Failed)?;
                drawing += start.elapsed();
                let start = Instant::now();
                sink.push(&image).map_err(Stop::Failed)?;
                encoding += start.elapsed();
            }
            Ok((drawing, encoding))
        })
    }

    /// On a helper thread: draws every `lanes`-th frame from `lane` on with a scene of its own
    /// and sends them in order, until done, failed, or the receiver is gone.
    fn draw_lane(
        &self,
        frames: &[(usize, usize)],
        lane: usize,
        lanes: usize,
        sender: SyncSender<Result<Image, String>>,
    ) {
        let mut scene = match scene_for(&self.env_id, self.width, self.height, self.fast) {
            Ok(scene) => scene,
            Err(e) => return drop(sender.send(Err(e))),
        };
        for &(episode, k) in frames.iter().skip(lane).step_by(lanes) {
            let image = self.compose(scene.as_mut(), episode, k);
            let failed = image.is_err();
            if sender.send(image).is_err() || failed {
                return;
            }
        }
    }
}

/// How Gymnasium 1.1.1 shows an env: its `rgb_array` frame size and `render_fps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Frames per second of simulated time (one frame a step).
    pub fps: f64,
}

/// Gymnasium's look of `env_id`, for the envs `cinder render` draws.
pub fn gymnasium_look(env_id: &str) -> Result<Look, String> {
    match env_id {
        "Pendulum-v1" => Ok(Look { width: 500, height: 500, fps: 30.0 }),
        // dt = 0.002 s × frame_skip 4: 125 steps a second.
        "Walker2d-v4" => Ok(Look { width: 480, height: 480, fps: 125.0 }),
        other => Err(cannot_draw(other)),
    }
}

/// A scene drawing `env_id` into `width × height` frames; `fast` trades MuJoCo's shadow and
/// anti-aliasing quality for speed (Pendulum-v1 is fast as it is).
pub fn scene_for(
    env_id: &str,
    width: u32,
    height: u32,
    fast: bool,
) -> Result<Box<dyn Scene>, String> {
    match env_id {
        "Pendulum-v1" => Ok(Box::new(pendulum::PendulumScene::new(width, height)?)),
        #[cfg(feature = "render")]
        "Walker2d-v4" => Ok(Box::new(walker2d::Walker2dScene::new(width, height, fast)?)),
        #[cfg(not(feature = "render"))]
        "Walker2d-v4" => {
            let _ = fast;
            Err("Walker2d-v4 frames need MuJoCo's renderer: build cinder with the `render` cargo \
                 feature (on by default)"
                .into())
        }
        other => Err(cannot_draw(other)),
    }
}

fn cannot_draw(env_id: &str) -> String {
    format!("cinder render cannot draw {env_id} (it draws Pendulum-v1 and Walker2d-v4)")
}
