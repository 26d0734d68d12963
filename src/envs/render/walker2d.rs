//! Walker2d-v4 drawn by MuJoCo's own renderer (mujoco-rs's `MjRenderer`, offscreen on EGL),
//! set up as Gymnasium 1.1.1's `rgb_array` mode sets it up (`mujoco_env.py`,
//! `mujoco_rendering.py`):
//!
//! - the offscreen buffer is resized to the frame (`model.vis.global_.offwidth/offheight`);
//! - no camera is named, so Gymnasium renders from the model's `"track"` camera as a fixed
//!   camera (`mjCAMERA_FIXED`; that camera is `mode="trackcom"` in `walker2d.xml`). The
//!   `DEFAULT_CAMERA_CONFIG` of `walker2d_v4.py` (trackbodyid 2, distance 4, lookat z 1.15,
//!   elevation -20) sets fields of the free camera that a fixed camera does not read, so it
//!   changes nothing in these frames;
//! - default visual options and every geom category, as `mjv_updateScene(..., mjCAT_ALL)`.
//!
//! The scene is drawn from the state (qpos ++ qvel) after `mj_forward`, as after Gymnasium's
//! `set_state`. Right after `env.step`, Gymnasium's `MjData` holds body poses computed at the
//! start of the last of the step's `mj_step`s (2 ms before the state's qpos), so frames of a
//! stepped episode can differ from Gymnasium's by that much motion: 0.19 / 255 mean absolute
//! difference per channel on the step after the fixture's state
//! (`scripts/reference/render_walker2d_frame.py` prints it). The fixture's own frame is
//! Gymnasium's exactly (test `frame_matches_gymnasium`).

use std::sync::Arc;

use mujoco_rs::prelude::{MjData, MjModel, MjtCamera, MjtObjBase, MjvCamera};
use mujoco_rs::renderer::MjRenderer;

use super::{Frame, RenderError, Scene, SceneOptions, boxed};
use crate::envs::Walker2dModel;

/// Side of the shadow map of `--fast` frames (Gymnasium's, the model's, is 4096): the shadow
/// pass is most of the software renderer's time.
pub const FAST_SHADOW_SIZE: i32 = 1024;

/// Draws Walker2d-v4 states with MuJoCo.
pub struct Walker2dScene {
    data: MjData<Arc<MjModel>>,
    renderer: MjRenderer,
}

impl Walker2dScene {
    /// Opens MuJoCo's offscreen renderer for `width × height` frames of the Walker2d-v4 model;
    /// `fast` draws with a [`FAST_SHADOW_SIZE`] shadow map and no multisampling.
    pub fn new(width: u32, height: u32, fast: bool) -> Result<Self, RenderError> {
        let backend = |e: String| RenderError::Backend(e);
        let mut model =
            Walker2dModel::load_default().map_err(|e| backend(e.to_string()))?.mj_model().clone();
        let to_int =
            |n: u32| i32::try_from(n).map_err(|_| RenderError::FrameSize { width, height });
        model.vis_mut().global.offwidth = to_int(width)?;
        model.vis_mut().global.offheight = to_int(height)?;
        if fast {
            model.vis_mut().quality.shadowsize = FAST_SHADOW_SIZE;
            model.vis_mut().quality.offsamples = 0;
        }
        let track = model.name_to_id(MjtObjBase::mjOBJ_CAMERA, "track").ok_or_else(|| {
            backend(
                "the Walker2d-v4 model has no \"track\" camera: run scripts/setup_mujoco.sh".into(),
            )
        })?;
        let camera = MjvCamera {
            type_: MjtCamera::mjCAMERA_FIXED as i32,
            fixedcamid: track as i32,
            ..MjvCamera::default()
        };
        let model = Arc::new(model);
        let renderer = MjRenderer::builder()
            .width(width)
            .height(height)
            .camera(camera)
            .build(&model)
            .map_err(|e| {
                backend(format!(
                    "no EGL device for MuJoCo's offscreen renderer ({e}): run \
                     scripts/setup_render.sh to install Mesa's software EGL"
                ))
            })?;
        Ok(Walker2dScene { data: MjData::new(model), renderer })
    }

    /// The scene of a registry entry.
    pub fn make(options: &SceneOptions) -> Result<Box<dyn Scene>, RenderError> {
        boxed(Self::new(options.width, options.height, options.fast))
    }
}

impl Scene for Walker2dScene {
    fn draw(
        &mut self,
        state: &[f64],
        _action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        let nq = self.data.qpos().len();
        let nv = self.data.qvel().len();
        if state.len() != nq + nv {
            let (expected, got) = (nq + nv, state.len());
            return Err(RenderError::State { env: "Walker2d-v4", expected, got });
        }
        self.data.qpos_mut().copy_from_slice(&state[..nq]);
        self.data.qvel_mut().copy_from_slice(&state[nq..]);
        self.data.forward();
        let failed = |e: mujoco_rs::renderer::RendererError| {
            RenderError::Backend(format!("MuJoCo rendering failed: {e}"))
        };
        self.renderer.sync_data(&mut self.data).map_err(failed)?;
        self.renderer.render().map_err(failed)?;
        let rgb = self.renderer.rgb_flat().ok_or_else(|| {
            RenderError::Backend("MuJoCo's renderer returned no RGB image".into())
        })?;
        out.rgb.copy_from_slice(rgb);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    /// Gymnasium's frame of a recorded state (scripts/reference/render_walker2d_frame.py) and
    /// the state, as `[qpos ++ qvel]`.
    fn gymnasium_frame() -> (Vec<u8>, Vec<f64>) {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
        let file = std::fs::File::open(dir.join("walker2d_frame.png")).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
        let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgb).unwrap();
        assert_eq!((info.width, info.height, info.color_type), (480, 480, png::ColorType::Rgb));
        let json = std::fs::read_to_string(dir.join("walker2d_frame.json")).unwrap();
        let json: serde_json::Value = serde_json::from_str(&json).unwrap();
        let values = |key: &str| -> Vec<f64> {
            json[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
        };
        (rgb, [values("qpos"), values("qvel")].concat())
    }

    /// Mean absolute difference per channel, in 1/255, of cinder's frame of the recorded state
    /// from Gymnasium's.
    fn difference(fast: bool) -> f64 {
        let (reference, state) = gymnasium_frame();
        let mut scene = Walker2dScene::new(480, 480, fast).unwrap();
        let mut image = Frame::new(480, 480);
        scene.draw(&state, None, &mut image).unwrap();
        let total: u64 =
            image.rgb.iter().zip(&reference).map(|(&a, &b)| a.abs_diff(b) as u64).sum();
        total as f64 / reference.len() as f64
    }

    #[test]
    fn frame_matches_gymnasium() {
        let (exact, fast) = (difference(false), difference(true));
        println!(
            "Walker2d-v4 frame vs Gymnasium's: mean |difference| {exact:.4} / 255, --fast {fast:.4} / 255"
        );
        assert!(exact <= 1.0, "mean |difference| {exact:.4} / 255 is above 1 / 255");
        assert!(fast <= 1.0, "--fast: mean |difference| {fast:.4} / 255 is above 1 / 255");
    }
}
