//! The classic-control scenes (CartPole-v1, Acrobot-v1, MountainCar-v0,
//! MountainCarContinuous-v0) against the frames Gymnasium 1.1.1 itself draws (pygame 2.6.1) of
//! the same states: `tests/fixtures/classic_frames/`, recorded by
//! `scripts/reference/render_classic_frames.py`. Each frame must have Gymnasium's size, lie
//! within 2/255 mean absolute difference per channel of Gymnasium's with at most 100 pixels off
//! by more than a quarter of full scale (which a scene one pixel off exceeds), and be much
//! nearer to the frame of its own state than to the env's other recorded frames.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cinder::envs::render::{Frame, SceneOptions};
use cinder::envs::{drawable_ids, find_env};
use serde_json::Value;

/// The goal: mean absolute difference per channel, in 1/255.
const GOAL: f64 = 2.0;
/// Pixels allowed to differ by more than [`FAR`] in some channel. The mean alone forgives a
/// whole scene drawn a pixel off (0.04 to 0.27 / 255 on these frames); such a scene has 123 to
/// 646 far pixels on most frames, and cinder's frames at most 69 (MountainCar's hill line).
const FAR_PIXELS: usize = 100;
/// A channel difference that is more than anti-aliasing's rounding: a quarter of full scale.
const FAR: u8 = 64;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/classic_frames")
}

/// A recorded frame: its env, state and Gymnasium's RGB image.
struct Recorded {
    env: String,
    state: Vec<f64>,
    name: String,
    gymnasium: Frame,
}

fn read_png(path: &Path) -> Frame {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgb).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    rgb.truncate(info.buffer_size());
    Frame { width: info.width, height: info.height, rgb }
}

fn recorded() -> Vec<Recorded> {
    let json = std::fs::read_to_string(fixtures().join("states.json")).unwrap();
    let json: Value = serde_json::from_str(&json).unwrap();
    let frames = json["frames"].as_array().unwrap();
    frames
        .iter()
        .map(|frame| {
            let name = frame["png"].as_str().unwrap().to_string();
            Recorded {
                env: frame["env"].as_str().unwrap().to_string(),
                state: frame["state"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect(),
                gymnasium: read_png(&fixtures().join(&name)),
                name,
            }
        })
        .collect()
}

/// cinder's frame of `state`, at the registry entry's size.
fn drawn(env: &str, state: &[f64]) -> Frame {
    let look = find_env(env).and_then(|entry| entry.render).expect("drawable");
    let options = SceneOptions { width: look.width, height: look.height, fast: false };
    let mut scene = look.scene(env, &options).unwrap();
    let mut frame = Frame::new(look.width, look.height);
    scene.draw(state, None, &mut frame).unwrap();
    frame
}

/// Mean absolute difference per channel, in 1/255.
fn mean_difference(a: &Frame, b: &Frame) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let sum: u64 = a.rgb.iter().zip(&b.rgb).map(|(&x, &y)| u64::from(x.abs_diff(y))).sum();
    sum as f64 / a.rgb.len() as f64
}

/// Pixels of which some channel differs by more than [`FAR`].
fn far_pixels(a: &Frame, b: &Frame) -> usize {
    let far = |(p, q): (&[u8], &[u8])| p.iter().zip(q).any(|(x, y)| x.abs_diff(*y) > FAR);
    a.rgb.chunks_exact(3).zip(b.rgb.chunks_exact(3)).filter(|&pair| far(pair)).count()
}

#[test]
fn classic_frames_match_gymnasium_within_two_255ths() {
    let recorded = recorded();
    assert_eq!(recorded.len(), 20, "frames in states.json");
    let mut worst: BTreeMap<&str, f64> = BTreeMap::new();
    let mut failed = Vec::new();
    for frame in &recorded {
        let look = find_env(&frame.env).and_then(|entry| entry.render).unwrap();
        let size = (frame.gymnasium.width, frame.gymnasium.height);
        assert_eq!((look.width, look.height), size, "{}: Gymnasium's frame size", frame.name);
        let ours = drawn(&frame.env, &frame.state);
        let (diff, far) =
            (mean_difference(&ours, &frame.gymnasium), far_pixels(&ours, &frame.gymnasium));
        println!(
            "{} {:?}: mean |difference| {diff:.4} / 255, {far} pixels off by more than {FAR}",
            frame.name, frame.state
        );
        if diff > GOAL || far > FAR_PIXELS {
            failed.push(format!("{}: {diff:.4} / 255, {far} pixels far off", frame.name));
        }
        let max = worst.entry(&frame.env).or_default();
        *max = max.max(diff);
    }
    for (env, max) in &worst {
        println!("{env}: max over its frames {max:.4} / 255");
    }
    assert_eq!(worst.len(), 4, "all four envs recorded: {worst:?}");
    assert!(
        failed.is_empty(),
        "above {GOAL} / 255 or {FAR_PIXELS} pixels off by more than {FAR}: {failed:?}"
    );
}

/// The checks above catch a scene one pixel off: the cart drawn one pixel (1/125 m) right of
/// Gymnasium's upright cart.
#[test]
fn a_cart_one_pixel_off_fails_the_far_pixels_check() {
    let upright = recorded().into_iter().find(|f| f.name == "cartpole_0.png").unwrap();
    let shifted = drawn("CartPole-v1", &[1.0 / 125.0, 0.0, 0.0, 0.0]);
    let far = far_pixels(&shifted, &upright.gymnasium);
    assert!(far > FAR_PIXELS, "only {far} pixels off by more than {FAR}");
    assert!(far_pixels(&drawn("CartPole-v1", &upright.state), &upright.gymnasium) <= FAR_PIXELS);
}

/// The comparison tells states apart: a scene drawing the wrong place or angle would be nearer
/// to another state's frame than to its own.
#[test]
fn each_classic_frame_is_nearest_gymnasiums_frame_of_its_own_state() {
    let recorded = recorded();
    for frame in &recorded {
        let ours = drawn(&frame.env, &frame.state);
        let own = mean_difference(&ours, &frame.gymnasium);
        for other in recorded.iter().filter(|o| o.env == frame.env && o.name != frame.name) {
            let theirs = mean_difference(&ours, &other.gymnasium);
            assert!(
                own * 4.0 < theirs,
                "{}: {own:.4} / 255 from its own frame, only {theirs:.4} from {}",
                frame.name,
                other.name
            );
        }
    }
}

/// The registry says how each looks: Gymnasium's frame size and `metadata["render_fps"]`.
#[test]
fn the_classic_envs_are_drawable_at_gymnasiums_size_and_rate() {
    let ids = drawable_ids();
    let envs = [
        ("CartPole-v1", (600, 400), 50.0),
        ("Acrobot-v1", (500, 500), 15.0),
        ("MountainCar-v0", (600, 400), 30.0),
        ("MountainCarContinuous-v0", (600, 400), 30.0),
    ];
    for (id, (width, height), fps) in envs {
        assert!(ids.contains(&id), "{id} is drawable: {ids:?}");
        let look = find_env(id).and_then(|entry| entry.render).unwrap();
        assert_eq!((look.width, look.height, look.fps), (width, height, fps), "{id}");
    }
}
