//! `cinder render` end to end on a tiny Pendulum-v1 run: its returns are `cinder eval`'s; the
//! GIF, MP4 and PNG frames it writes decode to the right count and size, are not blank, and
//! hold every tile in its place; bad input fails in one line and leaves no output behind.
//! The MP4 test needs ffmpeg and ffprobe on the PATH (scripts/setup_render.sh installs them).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_pendulum_no_sde.toml");
/// Pendulum-v1's time limit: an episode is a reset frame and 200 steps.
const FRAMES: usize = 201;
/// Gymnasium's rod colour.
const ROD: [u8; 3] = [204, 77, 77];

fn cinder(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cinder")).args(args).output().expect("cinder runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-render-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok(out: &Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// A 4096-step PPO Pendulum run, trained once for all the tests here.
fn run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tmp("run").join("ppo");
        let d = dir.to_str().unwrap();
        let args =
            ["train", "--config", CONFIG, "--total-steps", "4096", "--quiet", "--run-dir", d];
        ok(&cinder(&args));
        dir
    })
}

fn checkpoint(which: &str) -> String {
    run().join(which).to_str().unwrap().to_string()
}

/// Whether `rgb` (3 bytes a pixel) holds a pixel within 8 of `colour` in every channel.
fn has_colour(rgb: &[u8], colour: [u8; 3]) -> bool {
    rgb.chunks(3).any(|p| p.iter().zip(colour).all(|(&a, b)| a.abs_diff(b) <= 8))
}

/// The first `width`-pixel-wide column block `tile` of a `canvas_width`-wide RGB image.
fn tile(rgb: &[u8], canvas_width: usize, width: usize, tile: usize) -> Vec<u8> {
    rgb.chunks(canvas_width * 3)
        .flat_map(|row| &row[tile * width * 3..][..width * 3])
        .copied()
        .collect()
}

#[test]
fn render_returns_are_eval_returns_and_the_gif_decodes() {
    let best = checkpoint("best");
    let eval = ok(&cinder(&["eval", "--checkpoint", &best, "--episodes", "2"]));
    let json = ok(&cinder(&["eval", "--checkpoint", &best, "--episodes", "2", "--json"]));
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    let gif_path = tmp("gif").join("best.gif");
    let render = ok(&cinder(&[
        "render",
        "--checkpoint",
        &best,
        "--episodes",
        "2",
        "-o",
        gif_path.to_str().unwrap(),
    ]));
    let mut lines = render.lines();
    assert_eq!(lines.next(), eval.lines().next(), "render's result line is eval's");
    let returns: Vec<String> = json["returns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| format!("{:.2}", r.as_f64().unwrap()))
        .collect();
    assert_eq!(lines.next().unwrap(), format!("  returns: {}", returns.join(", ")));

    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(&gif_path).unwrap()).unwrap();
    assert_eq!((decoder.width(), decoder.height()), (500, 500));
    let mut frames = 0;
    let mut delays = 0u32;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        let rgb: Vec<u8> = frame.buffer.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        assert!(has_colour(&rgb, ROD), "frame {frames} shows no rod");
        delays += frame.delay as u32;
        frames += 1;
    }
    assert_eq!(frames, 2 * FRAMES, "two episodes, every frame at 30 fps");
    // 402 frames at 30 fps: 13.4 s, in whole 1/100 s without drift.
    assert_eq!(delays, 1340);
}

#[test]
fn tiles_sit_side_by_side_in_png_frames() {
    let dir = tmp("png").join("frames");
    let out = format!("{}/", dir.display());
    let (best, last) = (checkpoint("best"), checkpoint("last"));
    ok(&cinder(&[
        "render",
        "--checkpoint",
        &best,
        "--checkpoint",
        &last,
        "--width",
        "300",
        "--height",
        "200",
        "-o",
        &out,
    ]));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names.len(), FRAMES);
    assert_eq!(names[0], "frame_000000.png");
    for name in [&names[0], &names[FRAMES - 1]] {
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(dir.join(name)).unwrap(),
        ));
        let mut reader = decoder.read_info().unwrap();
        let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgb).unwrap();
        assert_eq!((info.width, info.height, info.color_type), (600, 200, png::ColorType::Rgb));
        for t in 0..2 {
            let tile = tile(&rgb, 600, 300, t);
            assert!(has_colour(&tile, ROD), "{name}: tile {t} shows no rod");
            assert!(has_colour(&tile[..300 * 3 * 20], [0, 0, 0]), "{name}: tile {t} has no label");
        }
    }
}

/// `width,height,frame rate,frames` of the MP4 at `path`, as ffprobe counts them.
fn probe(path: &str) -> String {
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args(["-show_entries", "stream=width,height,r_frame_rate,nb_read_frames"])
        .args(["-of", "csv=p=0", path])
        .output()
        .expect("ffprobe runs (scripts/setup_render.sh installs ffmpeg)");
    String::from_utf8_lossy(&probe.stdout).trim().to_string()
}

#[test]
fn mp4_holds_every_frame() {
    let dir = tmp("mp4");
    let (path, fast) = (dir.join("best.mp4"), dir.join("fast.mp4"));
    let (p, f) = (path.to_str().unwrap(), fast.to_str().unwrap());
    ok(&cinder(&["render", "--checkpoint", &checkpoint("best"), "-o", p]));
    assert_eq!(probe(p), format!("500,500,30/1,{FRAMES}"));
    let frame = Command::new("ffmpeg")
        .args([
            "-v",
            "error",
            "-i",
            p,
            "-frames:v",
            "1",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-",
        ])
        .output()
        .unwrap();
    assert_eq!(frame.stdout.len(), 500 * 500 * 3);
    assert!(has_colour(&frame.stdout, [255, 255, 255]) && has_colour(&frame.stdout, ROD));
    // Walker2d-v4's rate, on an odd frame size: no frame dropped, the size padded to even.
    ok(&cinder(&[
        "render",
        "--checkpoint",
        &checkpoint("best"),
        "--fps",
        "125",
        "--width",
        "99",
        "--height",
        "99",
        "-o",
        f,
    ]));
    assert_eq!(probe(f), format!("100,100,125/1,{FRAMES}"));
}

#[test]
fn bad_input_fails_in_one_line_and_writes_nothing() {
    let dir = tmp("bad");
    let best = checkpoint("best");
    // A Walker2d-v4 checkpoint as far as tiling can tell: the run's config says so.
    let walker = dir.join("walker");
    std::fs::create_dir(&walker).unwrap();
    for entry in std::fs::read_dir(&best).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), walker.join(entry.file_name())).unwrap();
    }
    let config = std::fs::read_to_string(walker.join("config.toml")).unwrap();
    std::fs::write(walker.join("config.toml"), config.replace("Pendulum-v1", "Walker2d-v4"))
        .unwrap();
    let w = walker.to_str().unwrap();
    let gif = dir.join("out.gif");
    let g = gif.to_str().unwrap();
    let mp4 = dir.join("out.mp4");
    let cases: &[(&[&str], &str)] = &[
        (&["render", "--checkpoint", "/no/such/run", "-o", g], "/no/such/run"),
        (&["render", "--checkpoint", &best, "-o", "out.avi"], "unknown output type"),
        (&["render", "--checkpoint", &best, "-o", "/no/such/dir/out.gif"], "does not exist"),
        (&["render", "--checkpoint", &best, "--checkpoint", w, "-o", g], "tiles must show one env"),
        (&["render", "--checkpoint", &best, "--episodes", "0", "-o", g], "--episodes"),
    ];
    for (args, want) in cases {
        let out = cinder(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
    // No ffmpeg on the PATH: MP4 says how to get it.
    let out = Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args(["render", "--checkpoint", &best, "-o", mp4.to_str().unwrap()])
        .env("PATH", &dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("apt-get install ffmpeg"), "{stderr}");
    #[cfg(all(feature = "render", feature = "mujoco"))]
    {
        // No EGL vendor for glvnd to load: Walker2d-v4 frames cannot be drawn.
        let out = Command::new(env!("CARGO_BIN_EXE_cinder"))
            .args(["render", "--checkpoint", w, "-o", g])
            .env("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent.json")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(!out.status.success() && stderr.contains("scripts/setup_render.sh"), "{stderr}");
    }
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, ["walker"], "only the fake checkpoint is left");
}
