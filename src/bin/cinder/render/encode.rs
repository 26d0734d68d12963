//! Writing frames: a GIF (pure Rust), an MP4 (through `ffmpeg` on the PATH) or a folder of
//! numbered PNGs. Every output is written under a temporary name beside its destination and
//! renamed into place once complete, so a failed or interrupted render leaves no half-written
//! file.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use super::palette::Palette;
use cinder::envs::render::Frame;

/// GIFs play at most this many frames per second (their delays are whole 1/100 s, and many
/// viewers slow down delays under 2/100 s): faster envs keep every k-th frame.
const GIF_MAX_FPS: f64 = 30.0;

/// Where frames go, chosen by the output path.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// `OUT.gif`.
    Gif(PathBuf),
    /// `OUT.mp4`, H.264 through ffmpeg.
    Mp4(PathBuf),
    /// `DIR/`: `frame_000000.png`, `frame_000001.png`, ...
    PngDir(PathBuf),
}

impl Output {
    /// The output `path` names: `.gif`, `.mp4`, or a folder (a path ending in `/`).
    pub fn parse(path: &Path) -> Result<Self, String> {
        let text = path.to_string_lossy();
        if text.ends_with('/') || path.is_dir() {
            let dir = PathBuf::from(text.trim_end_matches('/'));
            if std::fs::read_dir(&dir).is_ok_and(|mut entries| entries.next().is_some()) {
                return Err(format!(
                    "{}: folder already holds files; pick another -o",
                    dir.display()
                ));
            }
            return Ok(Output::PngDir(dir));
        }
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("gif") => Ok(Output::Gif(path.to_path_buf())),
            Some("mp4") => Ok(Output::Mp4(path.to_path_buf())),
            _ => Err(format!(
                "-o {}: unknown output type; give OUT.gif, OUT.mp4 or a folder DIR/ for PNG frames",
                path.display()
            )),
        }
    }

    /// Checks, before any episode is played, that the output's folder exists and that the
    /// encoder can run (ffmpeg for MP4).
    pub fn check(&self) -> Result<(), String> {
        let parent = self.path().parent().filter(|p| !p.as_os_str().is_empty());
        if let Some(parent) = parent.filter(|p| !p.is_dir()) {
            return Err(format!(
                "-o {}: folder {} does not exist; create it or pick another -o",
                self.path().display(),
                parent.display()
            ));
        }
        if let Output::Mp4(_) = self {
            let found = Command::new("ffmpeg")
                .arg("-version")
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success());
            if !found {
                return Err("MP4 needs ffmpeg on the PATH: install it (Debian: apt-get install \
                            ffmpeg), or write a .gif"
                    .into());
            }
        }
        Ok(())
    }

    /// Keep every how-many-th frame of a `fps` stream: GIFs drop frames down to
    /// [`GIF_MAX_FPS`], the others keep all.
    pub fn stride(&self, fps: f64) -> usize {
        match self {
            Output::Gif(_) => (fps / GIF_MAX_FPS).ceil().max(1.0) as usize,
            Output::Mp4(_) | Output::PngDir(_) => 1,
        }
    }

    /// Where the output goes.
    pub fn path(&self) -> &Path {
        match self {
            Output::Gif(p) | Output::Mp4(p) | Output::PngDir(p) => p,
        }
    }

    /// Starts writing `width × height` frames played at `fps` frames per second.
    pub fn open(&self, width: u32, height: u32, fps: f64) -> Result<Box<dyn FrameSink>, String> {
        let staged = Staged::new(self.path(), matches!(self, Output::PngDir(_)))?;
        Ok(match self {
            Output::Gif(_) => Box::new(GifSink::new(staged, width, height, fps)?),
            Output::Mp4(_) => Box::new(Mp4Sink::new(staged, width, height, fps)?),
            Output::PngDir(_) => Box::new(PngSink { staged, next: 0 }),
        })
    }
}

/// Takes frames one at a time; [`FrameSink::finish`] puts the output in place.
pub trait FrameSink {
    /// Appends a frame (all frames have the size the sink was opened with).
    fn push(&mut self, frame: &Frame) -> Result<(), String>;
    /// Completes the output and renames it to its destination.
    fn finish(self: Box<Self>) -> Result<(), String>;
}

/// An output under construction at a temporary path beside its destination; removed if
/// dropped before [`Staged::commit`].
struct Staged {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl Staged {
    fn new(dest: &Path, is_dir: bool) -> Result<Self, String> {
        let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // The extension stays last, so that ffmpeg also knows the format from the name.
        let tmp = dest.with_file_name(format!(".{}.partial-{name}", std::process::id()));
        let made = if is_dir { std::fs::create_dir(&tmp) } else { File::create(&tmp).map(drop) };
        made.map_err(|e| format!("-o {}: cannot write beside it ({e})", dest.display()))?;
        Ok(Staged { tmp, dest: dest.to_path_buf(), committed: false })
    }

    fn commit(mut self) -> Result<(), String> {
        if self.dest.is_dir() {
            // Output::parse let only an empty folder through.
            std::fs::remove_dir(&self.dest).map_err(|e| format!("{}: {e}", self.dest.display()))?;
        }
        std::fs::rename(&self.tmp, &self.dest)
            .map_err(|e| format!("{}: {e}", self.dest.display()))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Numbered PNG frames in a folder.
struct PngSink {
    staged: Staged,
    next: usize,
}

impl FrameSink for PngSink {
    fn push(&mut self, frame: &Frame) -> Result<(), String> {
        let path = self.staged.tmp.join(format!("frame_{:06}.png", self.next));
        let failed = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = File::create(&path).map_err(|e| failed(&e))?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), frame.width, frame.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(|e| failed(&e))?;
        writer.write_image_data(&frame.rgb).map_err(|e| failed(&e))?;
        writer.finish().map_err(|e| failed(&e))?;
        self.next += 1;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), String> {
        self.staged.commit()
    }
}

/// An endlessly looping GIF in one palette, learnt from its first frame.
struct GifSink {
    staged: Staged,
    encoder: gif::Encoder<BufWriter<File>>,
    /// Learnt from the first frame.
    palette: Option<Palette>,
    fps: f64,
    frames: usize,
}

impl GifSink {
    fn new(staged: Staged, width: u32, height: u32, fps: f64) -> Result<Self, String> {
        let size = |n: u32| {
            u16::try_from(n).map_err(|_| format!("a GIF is at most 65535 pixels wide, not {n}"))
        };
        let file =
            File::create(&staged.tmp).map_err(|e| format!("{}: {e}", staged.tmp.display()))?;
        let mut encoder = gif::Encoder::new(BufWriter::new(file), size(width)?, size(height)?, &[])
            .map_err(|e| format!("GIF: {e}"))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| format!("GIF: {e}"))?;
        Ok(GifSink { staged, encoder, palette: None, fps, frames: 0 })
    }
}

impl FrameSink for GifSink {
    fn push(&mut self, frame: &Frame) -> Result<(), String> {
        // Delays in 1/100 s, rounded without drift: frame i starts at round(100 i / fps).
        let start = |i: usize| (100.0 * i as f64 / self.fps).round() as u64;
        let delay = start(self.frames + 1) - start(self.frames);
        let palette = self.palette.get_or_insert_with(|| Palette::learn(frame));
        let (width, height) = (frame.width as u16, frame.height as u16);
        let indices = palette.indices(frame);
        let mut gif_frame =
            gif::Frame::from_palette_pixels(width, height, indices, palette.rgb(), None);
        gif_frame.delay = delay.clamp(1, u16::MAX as u64) as u16;
        self.encoder.write_frame(&gif_frame).map_err(|e| format!("GIF: {e}"))?;
        self.frames += 1;
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), String> {
        let GifSink { staged, encoder, .. } = *self;
        let mut file = encoder.into_inner().map_err(|e| format!("GIF: {e}"))?;
        file.flush().map_err(|e| format!("{}: {e}", staged.tmp.display()))?;
        drop(file);
        staged.commit()
    }
}

/// H.264 in MP4 by `ffmpeg`, fed raw RGB frames on its standard input.
struct Mp4Sink {
    // Declared first, so dropped first: ffmpeg stops before the staged file is removed.
    ffmpeg: Ffmpeg,
    staged: Staged,
}

/// A running ffmpeg; killed if dropped before [`Ffmpeg::wait`].
struct Ffmpeg {
    child: Child,
    stdin: Option<ChildStdin>,
    waited: bool,
}

impl Mp4Sink {
    fn new(staged: Staged, width: u32, height: u32, fps: f64) -> Result<Self, String> {
        let mut child = Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
            .args(["-pix_fmt", "rgb24", "-video_size", &format!("{width}x{height}")])
            .args(["-framerate", &fps.to_string(), "-i", "-"])
            // The output rate too: else ffmpeg 5 writes 125 fps input at 120 fps, dropping frames.
            .args(["-r", &fps.to_string()])
            // yuv420p (what players expect) needs an even width and height.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "fast"])
            .args(["-crf", "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"])
            .arg(&staged.tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                format!("cannot start ffmpeg ({e}): install it (apt-get install ffmpeg)")
            })?;
        let stdin = child.stdin.take();
        Ok(Mp4Sink { ffmpeg: Ffmpeg { child, stdin, waited: false }, staged })
    }
}

impl Ffmpeg {
    /// Closes its input, waits for it, and turns a failure into one line with its last word.
    fn wait(&mut self) -> Result<(), String> {
        drop(self.stdin.take());
        let mut stderr = String::new();
        if let Some(mut pipe) = self.child.stderr.take() {
            let _ = pipe.read_to_string(&mut stderr);
        }
        let status = self.child.wait().map_err(|e| format!("ffmpeg: {e}"))?;
        self.waited = true;
        if status.success() {
            return Ok(());
        }
        let why = stderr.lines().rfind(|l| !l.trim().is_empty()).unwrap_or("no message");
        Err(format!("ffmpeg failed ({status}): {why}"))
    }
}

impl Drop for Ffmpeg {
    fn drop(&mut self) {
        if !self.waited {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

impl FrameSink for Mp4Sink {
    fn push(&mut self, frame: &Frame) -> Result<(), String> {
        let written = match self.ffmpeg.stdin.as_mut() {
            Some(stdin) => stdin.write_all(&frame.rgb).is_ok(),
            None => false,
        };
        if written {
            return Ok(());
        }
        self.ffmpeg.wait()?;
        Err("ffmpeg stopped reading frames".into())
    }

    fn finish(self: Box<Self>) -> Result<(), String> {
        let Mp4Sink { mut ffmpeg, staged } = *self;
        ffmpeg.wait()?;
        staged.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_type_follows_the_path() {
        let gif = Output::parse(Path::new("x/out.gif")).unwrap();
        assert_eq!(gif, Output::Gif("x/out.gif".into()));
        assert!(matches!(Output::parse(Path::new("out.MP4")), Ok(Output::Mp4(_))));
        assert!(matches!(Output::parse(Path::new("frames/")), Ok(Output::PngDir(_))));
        let err = Output::parse(Path::new("out.avi")).unwrap_err();
        assert!(err.contains("unknown output type") && err.contains(".gif"), "{err}");
    }

    #[test]
    fn gifs_keep_every_fifth_walker_frame_and_every_pendulum_frame() {
        let gif = Output::Gif("a.gif".into());
        assert_eq!(gif.stride(125.0), 5);
        assert_eq!(gif.stride(30.0), 1);
        assert_eq!(Output::Mp4("a.mp4".into()).stride(125.0), 1);
    }
}
