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
mod record;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::{Duration, Instant};

use clap::Args;

use crate::eval::{chosen_eval_seed, eval_line};
use canvas::{Canvas, text_scale};
use cinder::checkpoint::Checkpoint;
use cinder::config::EnvBackend;
use cinder::envs::render::{Frame, RenderEntry, Scene, SceneOptions, kwargs_frame_size};
use encode::{FrameSink, Output};
use record::Played;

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
    /// Width of one tile in pixels [default: Gymnasium's, e.g. 500 for Pendulum-v1, 600 for
    /// CartPole-v1, 480 for Walker2d-v4].
    #[arg(long, value_name = "W", requires = "height")]
    width: Option<u32>,
    /// Height of one tile in pixels [default: Gymnasium's].
    #[arg(long, value_name = "H", requires = "width")]
    height: Option<u32>,
    /// Frames per second of the output [default: the env's real time, e.g. 30 for
    /// Pendulum-v1, 50 for CartPole-v1, 125 for Walker2d-v4]; a GIF keeps every k-th frame to
    /// play at most 30 per second.
    #[arg(long, value_name = "F")]
    fps: Option<f64>,
    /// MuJoCo envs: draw with a 1024-pixel shadow map and no multisampling instead of
    /// Gymnasium's 4096 pixels and 4 samples, about three times as fast on Walker2d-v4
    /// (0.04-0.37 / 255 mean difference from Gymnasium's frames; docs/benchmarks.md).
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
    let kwargs = opened[0].1.config.env.kwargs.clone();
    if let Some((dir, other)) = opened.iter().find(|(_, c)| c.config.env.id != env_id) {
        return Err(format!(
            "{} is a {} checkpoint, {} is {env_id}: tiles must show one env; render them apart",
            dir.display(),
            other.config.env.id,
            opened[0].0.display()
        ));
    }
    if let Some((dir, _)) = opened.iter().find(|(_, c)| c.config.env.kwargs != kwargs) {
        return Err(format!(
            "{} and {} are of {env_id} with other env.kwargs: tiles must show one env; render \
             them apart",
            dir.display(),
            opened[0].0.display()
        ));
    }
    let seed = chosen_eval_seed(&opened[0].1.config, args.seed, args.episodes_of_run_seed);
    let config = &opened[0].1.config.env;
    let (mut scene, scenes, options, default_fps, tiles) =
        if config.backend == EnvBackend::Gymnasium {
            let (scenes, options, fps, tiles) = filmed(&args, &opened, seed)?;
            (scenes()?, scenes, options, fps, tiles)
        } else {
            let look = env_look(&env_id)?;
            let (kwargs_width, kwargs_height) = kwargs_frame_size(&kwargs);
            let width = args.width.or(kwargs_width).unwrap_or(look.width);
            let height = args.height.or(kwargs_height).unwrap_or(look.height);
            let options = SceneOptions { width, height, fast: args.fast };
            // Made here first, so that a scene that cannot be made fails before any episode.
            let scene = look.scene_with(&env_id, &options, &kwargs).map_err(|e| e.to_string())?;
            let fps = scene.fps().unwrap_or(look.fps);
            let scenes: SceneMaker = Box::new(move || {
                look.scene_with(&env_id, &options, &kwargs).map_err(|e| e.to_string())
            });
            let mut tiles = Vec::new();
            for (dir, ckpt) in &opened {
                tiles.push(tile(dir, ckpt, record::play(dir, ckpt, args.episodes, seed)?, seed));
            }
            (scene, scenes, options, fps, tiles)
        };
    let movie = Movie { tiles: &tiles, scenes, options };
    movie.write(scene.as_mut(), &output, args.fps.unwrap_or(default_fps))
}

/// Makes a scene of the env (one per drawing thread).
type SceneMaker = Box<dyn Fn() -> Result<Box<dyn Scene>, String> + Sync>;

/// Prints a checkpoint's returns, as `cinder eval` does, and makes its tile.
fn tile(dir: &Path, ckpt: &Checkpoint, played: Played, seed: u64) -> Tile {
    println!("{}", eval_line(dir, ckpt, &played.result, seed));
    let returns: Vec<String> = played.result.returns.iter().map(|r| format!("{r:.2}")).collect();
    println!("  returns: {}", returns.join(", "));
    Tile { label: dir.display().to_string(), played }
}

/// A Gymnasium env draws itself: each step's `render()` is kept as it is played, and the
/// scene shows the kept frames, at the env's own size and `render_fps` (30 if it has none).
#[cfg(feature = "gymnasium")]
fn filmed(
    args: &RenderArgs,
    opened: &[(&PathBuf, Checkpoint)],
    seed: u64,
) -> Result<(SceneMaker, SceneOptions, f64, Vec<Tile>), String> {
    if args.width.is_some() || args.fast {
        return Err(format!(
            "--width, --height and --fast are for the envs cinder draws: a Gymnasium env ({}) \
             draws its own frames, at the size its constructor arguments give",
            opened[0].1.config.env.id
        ));
    }
    let film = std::sync::Arc::new(record::Film::default());
    let mut tiles = Vec::new();
    let mut fps = None;
    for (dir, ckpt) in opened {
        let (played, env_fps) = record::play_filmed(dir, ckpt, args.episodes, seed, &film)?;
        fps = fps.or(env_fps);
        tiles.push(tile(dir, ckpt, played, seed));
    }
    let film = std::sync::Arc::try_unwrap(film).map_err(|_| "the env copies are still held")?;
    let film = std::sync::Arc::new(film.into_frames());
    let first = film.first().ok_or("the env gave no frame")?;
    let options = SceneOptions { width: first.width, height: first.height, fast: false };
    let scenes: SceneMaker = Box::new(move || {
        Ok(Box::new(record::FilmScene::new(std::sync::Arc::clone(&film))) as Box<dyn Scene>)
    });
    Ok((scenes, options, fps.unwrap_or(30.0), tiles))
}

#[cfg(not(feature = "gymnasium"))]
fn filmed(
    _: &RenderArgs,
    opened: &[(&PathBuf, Checkpoint)],
    _: u64,
) -> Result<(SceneMaker, SceneOptions, f64, Vec<Tile>), String> {
    Err(cinder::envs::EnvError::FeatureDisabled {
        id: opened[0].1.config.env.id.clone(),
        feature: "gymnasium",
    }
    .to_string())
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

/// Tiles drawn side by side, frame after frame, by scenes of one env.
struct Movie<'a> {
    tiles: &'a [Tile],
    /// A scene for each drawing thread.
    scenes: SceneMaker,
    /// What each tile's scene draws.
    options: SceneOptions,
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
    fn compose(&self, scene: &mut dyn Scene, episode: usize, k: usize) -> Result<Frame, String> {
        let mut canvas =
            Frame::new(self.options.width * self.tiles.len() as u32, self.options.height);
        let mut tile_image = Frame::new(self.options.width, self.options.height);
        let episodes = self.tiles[0].played.episodes.len();
        for (i, tile) in self.tiles.iter().enumerate() {
            let frames = &tile.played.episodes[episode];
            let frame = &frames[k.min(frames.len() - 1)];
            scene
                .draw(&frame.state, frame.action.as_deref(), &mut tile_image)
                .map_err(|e| e.to_string())?;
            let done = if k + 1 >= frames.len() { " (done)" } else { "" };
            let lines = [
                tile.label.clone(),
                format!("episode {}/{episodes} step {}", episode + 1, frame.step),
                format!("return {:.1}{done}", frame.return_so_far),
            ];
            tile_image.overlay(&lines, text_scale(self.options.width));
            canvas.blit(&tile_image, i as u32 * self.options.width);
        }
        Ok(canvas)
    }

    /// Draws and encodes every kept frame of a `fps` stream into `output`, and says what it
    /// wrote and how fast.
    fn write(&self, scene: &mut dyn Scene, output: &Output, fps: f64) -> Result<(), String> {
        let stride = output.stride(fps);
        let out_fps = fps / stride as f64;
        let frames: Vec<(usize, usize)> = self.timeline().into_iter().step_by(stride).collect();
        let canvas_width = self.options.width * self.tiles.len() as u32;
        let mut sink = output.open(canvas_width, self.options.height, out_fps)?;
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
            self.options.height,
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
        sender: SyncSender<Result<Frame, String>>,
    ) {
        let mut scene = match (self.scenes)() {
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

/// How `env_id` looks, from its registry entry.
fn env_look(env_id: &str) -> Result<RenderEntry, String> {
    let entry = cinder::envs::find_env(env_id).and_then(|entry| entry.render);
    entry.ok_or_else(|| {
        format!(
            "cinder render cannot draw {env_id} (it draws {})",
            cinder::envs::drawable_ids().join(", ")
        )
    })
}
