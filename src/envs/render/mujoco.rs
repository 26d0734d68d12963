//! MuJoCo envs drawn by MuJoCo's own renderer (mujoco-rs's `MjRenderer`, offscreen on EGL), set
//! up as Gymnasium 1.1.1's `rgb_array` mode sets it up (`mujoco_env.py`,
//! `mujoco_rendering.py`):
//!
//! - the offscreen buffer is resized to the frame (`model.vis.global_.offwidth/offheight`);
//! - with no `camera_id` or `camera_name` argument Gymnasium looks for the model's `"track"`
//!   camera (a named camera, or `camera_id`, is used as given; -1 is the free camera). Where there is one
//!   (Walker2d, Hopper, HalfCheetah, Swimmer, Ant, Humanoid, HumanoidStandup; `mode="trackcom"`
//!   in their XML) it renders from it as a fixed camera (`mjCAMERA_FIXED`). Where there is none
//!   (InvertedPendulum, InvertedDoublePendulum, Reacher) it renders from the free camera, which
//!   its viewer aims when it is made, at the first frame: `lookat` the per-axis median of
//!   `geom_xpos`, `distance` the model's `stat.extent`, azimuth and elevation MuJoCo's defaults;
//! - then the env's `DEFAULT_CAMERA_CONFIG` ([`CameraConfig`]) sets fields of that free camera,
//!   which a fixed camera does not read;
//! - default visual options but the `visual_options` argument's, and every geom category, as
//!   `mjv_updateScene(..., mjCAT_ALL)`.
//!
//! The scene is drawn from the state (qpos ++ qvel) after `mj_forward`, as after Gymnasium's
//! `set_state`. Right after `env.step`, Gymnasium's `MjData` holds body poses computed at the
//! start of the last of the step's `mj_step`s, so frames of a stepped episode can differ from
//! Gymnasium's by that much motion: from 0.000 / 255 mean absolute difference per channel
//! (Hopper, the pendulums, Reacher, Humanoid) to 9.4 / 255 (HalfCheetah, whose camera follows
//! the body) on the step after each fixture's state
//! (`scripts/reference/render_mujoco_frames.py` prints it). The fixtures' own frames are
//! Gymnasium's (test `every_mujoco_env_frame_matches_gymnasium`).

use std::marker::PhantomData;
use std::sync::Arc;

use mujoco_rs::prelude::{MjData, MjModel, MjtCamera, MjtObjBase, MjvCamera};
use mujoco_rs::renderer::MjRenderer;

use super::{Frame, RenderError, Scene, SceneOptions, boxed};
use crate::envs::EnvKwargs;
use crate::envs::mujoco::{CameraConfig, MujocoModel, MujocoTask, RenderArgs, split_render_args};

/// Side of the shadow map of `--fast` frames (Gymnasium's, the models', is 4096): the shadow
/// pass is most of the software renderer's time.
pub const FAST_SHADOW_SIZE: i32 = 1024;

/// Draws the states of the MuJoCo task `T` with MuJoCo.
pub struct MujocoScene<T: MujocoTask> {
    /// Gymnasium's `render_fps` of the task: `round(1 / dt)`.
    fps: f64,
    data: MjData<Arc<MjModel>>,
    renderer: MjRenderer,
    /// The task's `default_camera_config`.
    camera: CameraConfig,
    /// The free camera is aimed at the first frame drawn, as Gymnasium's viewer is made then.
    aimed: bool,
    task: PhantomData<T>,
}

impl<T: MujocoTask> MujocoScene<T> {
    /// Opens MuJoCo's offscreen renderer for `width × height` frames of `task`'s model, from
    /// the camera `render` names (by default Gymnasium's); `fast` draws with a
    /// [`FAST_SHADOW_SIZE`] shadow map and no multisampling.
    pub fn new(
        task: T,
        render: &RenderArgs,
        width: u32,
        height: u32,
        fast: bool,
    ) -> Result<Self, RenderError> {
        let backend = |e: String| RenderError::Backend(e);
        let camera_config = task.camera();
        let frame_skip = task.frame_skip() as f64;
        let mut model = MujocoModel::<T>::for_task(task)
            .map_err(|e| backend(e.to_string()))?
            .mj_model()
            .clone();
        let to_int =
            |n: u32| i32::try_from(n).map_err(|_| RenderError::FrameSize { width, height });
        model.vis_mut().global.offwidth = to_int(width)?;
        model.vis_mut().global.offheight = to_int(height)?;
        if fast {
            model.vis_mut().quality.shadowsize = FAST_SHADOW_SIZE;
            model.vis_mut().quality.offsamples = 0;
        }
        render.check_model(&model).map_err(backend)?;
        let named = |name: &str| model.name_to_id(MjtObjBase::mjOBJ_CAMERA, name);
        // Gymnasium's `MujocoRenderer`: no camera named means "track", which a model without
        // one replaces with the free camera (-1).
        let camera_id = match (render.camera_id, &render.camera_name) {
            (Some(id), _) => id,
            (None, Some(name)) => named(name).map_or(-1, |id| id as i32),
            (None, None) => named("track").map_or(-1, |id| id as i32),
        };
        let camera = match camera_id {
            -1 => MjvCamera {
                type_: MjtCamera::mjCAMERA_FREE as i32,
                fixedcamid: -1,
                ..MjvCamera::default()
            },
            id => MjvCamera {
                type_: MjtCamera::mjCAMERA_FIXED as i32,
                fixedcamid: id,
                ..MjvCamera::default()
            },
        };
        // Room for `max_geom` geoms in all, as Gymnasium's scene has (never fewer than the
        // model's own).
        let ngeom = model.ffi().ngeom as usize;
        let extra = u32::try_from(render.max_geom.saturating_sub(ngeom)).unwrap_or(u32::MAX);
        let model = Arc::new(model);
        let mut renderer = MjRenderer::builder()
            .width(width)
            .height(height)
            .camera(camera)
            .num_visual_internal_geom(extra)
            .build(&model)
            .map_err(|e| {
                backend(format!(
                    "no EGL device for MuJoCo's offscreen renderer ({e}): run \
                     scripts/setup_render.sh to install Mesa's software EGL"
                ))
            })?;
        for (flag, on) in render.vis_flags() {
            renderer.opts_mut().flags[flag] = u8::from(on);
        }
        let fps = (1.0 / (model.opt().timestep * frame_skip)).round();
        let data = MjData::new(model);
        Ok(MujocoScene {
            fps,
            data,
            renderer,
            camera: camera_config,
            aimed: false,
            task: PhantomData,
        })
    }

    /// The scene of a registry entry, for the task with the constructor arguments `kwargs`.
    pub fn make(options: &SceneOptions, kwargs: &EnvKwargs) -> Result<Box<dyn Scene>, RenderError> {
        let bad = |e: String| RenderError::Backend(format!("env.kwargs of {}: {e}", T::ID));
        let (task_kwargs, render) = split_render_args(kwargs).map_err(bad)?;
        let task = T::from_kwargs(&task_kwargs).map_err(bad)?;
        boxed(Self::new(task, &render, options.width, options.height, options.fast))
    }

    /// Gymnasium's `OffScreenViewer._init_camera` on the current data, then the env's
    /// `_set_cam_config`; the camera's type stays what `new` chose.
    fn aim(&mut self) {
        let extent = self.data.model().ffi().stat.extent;
        let positions = self.data.geom_xpos();
        let camera = self.renderer.camera_mut();
        for (axis, lookat) in camera.lookat.iter_mut().enumerate() {
            *lookat = median(positions.iter().map(|p| p[axis]).collect());
        }
        camera.distance = extent;
        let CameraConfig { trackbodyid, distance, lookat, elevation, azimuth } = self.camera;
        if let Some(id) = trackbodyid {
            camera.trackbodyid = id;
        }
        if let Some(distance) = distance {
            camera.distance = distance;
        }
        if let Some(lookat) = lookat {
            camera.lookat = lookat;
        }
        if let Some(elevation) = elevation {
            camera.elevation = elevation;
        }
        if let Some(azimuth) = azimuth {
            camera.azimuth = azimuth;
        }
    }
}

/// NumPy's `median`: the middle value, or the mean of the two middle values.
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 { values[n / 2] } else { (values[n / 2 - 1] + values[n / 2]) / 2.0 }
}

impl<T: MujocoTask> Scene for MujocoScene<T> {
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
            return Err(RenderError::State { env: T::ID, expected, got });
        }
        self.data.qpos_mut().copy_from_slice(&state[..nq]);
        self.data.qvel_mut().copy_from_slice(&state[nq..]);
        self.data.forward();
        if !self.aimed {
            self.aim();
            self.aimed = true;
        }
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

    fn fps(&self) -> Option<f64> {
        Some(self.fps)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::envs::{REGISTRY, find_env};

    /// Gymnasium's frame of a recorded state (scripts/reference/render_mujoco_frames.py).
    struct Reference {
        rgb: Vec<u8>,
        width: u32,
        height: u32,
        /// Its env id.
        id: String,
        /// `qpos ++ qvel`.
        state: Vec<f64>,
        /// The constructor arguments it was drawn with (the renderer's).
        kwargs: EnvKwargs,
    }

    fn gymnasium_frame(name: &str) -> Reference {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mujoco_frames");
        let file = std::fs::File::open(dir.join(format!("{name}.png"))).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
        let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgb).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        let json = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
        let json: serde_json::Value = serde_json::from_str(&json).unwrap();
        let values = |key: &str| -> Vec<f64> {
            json[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
        };
        let kwargs = match toml::Value::try_from(&json["kwargs"]).unwrap() {
            toml::Value::Table(table) => table,
            other => panic!("{name}: kwargs {other}"),
        };
        Reference {
            rgb,
            width: info.width,
            height: info.height,
            id: json["env"].as_str().unwrap().to_string(),
            state: [values("qpos"), values("qvel")].concat(),
            kwargs,
        }
    }

    /// Mean absolute difference per channel, in 1/255, of cinder's frame of the recorded state
    /// from Gymnasium's, drawn by the scene the registry gives the env with the frame's
    /// constructor arguments, at the size they give (by default the entry's, 480 × 480).
    fn difference(name: &str, fast: bool) -> f64 {
        let reference = gymnasium_frame(name);
        let id = &reference.id;
        let entry = find_env(id).unwrap().render.unwrap();
        assert_eq!((entry.width, entry.height), (480, 480), "{id}");
        let (width, height) = super::super::kwargs_frame_size(&reference.kwargs);
        let (width, height) = (width.unwrap_or(entry.width), height.unwrap_or(entry.height));
        assert_eq!((width, height), (reference.width, reference.height), "{name}: size");
        let options = SceneOptions { width, height, fast };
        let mut scene = entry.scene_with(id, &options, &reference.kwargs).unwrap();
        let mut image = Frame::new(width, height);
        scene.draw(&reference.state, None, &mut image).unwrap();
        let total: u64 =
            image.rgb.iter().zip(&reference.rgb).map(|(&a, &b)| a.abs_diff(b) as u64).sum();
        total as f64 / reference.rgb.len() as f64
    }

    /// The fixtures' names: every MuJoCo env of the registry has one.
    const FRAMES: &[&str] = &[
        "walker2d",
        "hopper",
        "halfcheetah",
        "swimmer",
        "invertedpendulum",
        "inverteddoublependulum",
        "reacher",
        "ant",
        "humanoid",
        "humanoidstandup",
        "walker2d_v5",
        "hopper_v5",
        "halfcheetah_v5",
        "swimmer_v5",
        "invertedpendulum_v5",
        "inverteddoublependulum_v5",
        "reacher_v5",
        "ant_v5",
        "humanoid_v5",
        "humanoidstandup_v5",
        "pusher_v5",
    ];

    /// Frames drawn with the renderer's constructor arguments (`camera_id`, `width`, `height`,
    /// `visual_options`; the Reacher frame's `max_geom`, above what the scene needs, changes
    /// nothing).
    const KWARGS_FRAMES: &[&str] = &["walker2d_v5_free_camera", "reacher_v5_visual_options"];

    #[test]
    fn the_renderers_constructor_arguments_draw_as_gymnasiums() {
        for name in KWARGS_FRAMES {
            let exact = difference(name, false);
            println!("{name} frame vs Gymnasium's: mean |difference| {exact:.4} / 255");
            assert!(exact < 0.01, "{name}: {exact:.4} / 255 from Gymnasium's");
        }
        // Without its arguments, each differs from Gymnasium's frame drawn with them.
        for name in KWARGS_FRAMES {
            let mut reference = gymnasium_frame(name);
            reference.kwargs.retain(|k, _| k == "width" || k == "height");
            let entry = find_env(&reference.id).unwrap().render.unwrap();
            let options =
                SceneOptions { width: reference.width, height: reference.height, fast: false };
            let mut scene = entry.scene_with(&reference.id, &options, &reference.kwargs).unwrap();
            let mut image = Frame::new(reference.width, reference.height);
            scene.draw(&reference.state, None, &mut image).unwrap();
            assert_ne!(image.rgb, reference.rgb, "{name}: the arguments change the frame");
        }
    }

    #[test]
    fn a_scenes_frame_rate_follows_the_envs_frame_skip() {
        let entry = find_env("Walker2d-v5").unwrap().render.unwrap();
        let options = SceneOptions { width: 8, height: 8, fast: true };
        let scene = |kwargs: &str| {
            let kwargs: EnvKwargs = toml::from_str(kwargs).unwrap();
            entry.scene_with("Walker2d-v5", &options, &kwargs).unwrap().fps()
        };
        assert_eq!(scene(""), Some(entry.fps), "the entry's 125 at frame_skip 4");
        // Gymnasium's `render_fps = round(1 / dt)`, dt = 0.002 × frame_skip.
        assert_eq!(scene("frame_skip = 2"), Some(250.0));
        assert_eq!(scene("frame_skip = 3"), Some(167.0));
    }

    #[test]
    fn bad_renderer_arguments_are_errors_naming_them() {
        let entry = find_env("Walker2d-v5").unwrap().render.unwrap();
        let options = SceneOptions { width: 8, height: 8, fast: true };
        for (kwargs, want) in [
            ("camera_name = \"side\"", "`camera_name` = \"side\": the model has no such camera"),
            ("camera_id = 5", "`camera_id` = 5: must be -1 to 0"),
            ("camera_id = 0\ncamera_name = \"track\"", "give one or the other"),
            ("render_mode = \"human\"", "`render_mode`: cinder's envs draw rgb_array frames"),
            ("visual_options = { 31 = true }", "`visual_options` = \"31\": must be keys"),
            ("max_geom = 3", "`max_geom` = 3: must be >= the model's"),
            ("width = 0", "`width` = 0: must be >= 1"),
        ] {
            let kwargs: EnvKwargs = toml::from_str(kwargs).unwrap();
            let e = entry.scene_with("Walker2d-v5", &options, &kwargs).err().unwrap().to_string();
            assert!(e.contains(want), "{kwargs}: {e}");
            // The env refuses them too, before anything runs.
            let e = crate::envs::make_many_with("Walker2d-v5", &kwargs, 0).err().unwrap();
            assert!(e.to_string().contains(want), "{kwargs}: {e}");
        }
    }

    #[test]
    fn every_mujoco_env_frame_matches_gymnasium() {
        let mut failures = Vec::new();
        for name in FRAMES {
            let (exact, fast) = (difference(name, false), difference(name, true));
            println!(
                "{name} frame vs Gymnasium's: mean |difference| {exact:.4} / 255, --fast {fast:.4} / 255"
            );
            if exact > 1.0 || fast > 1.0 {
                failures.push(format!("{name}: {exact:.4} / 255, --fast {fast:.4} / 255"));
            }
        }
        assert!(failures.is_empty(), "frames more than 1 / 255 from Gymnasium's: {failures:?}");
        let drawn: Vec<String> = FRAMES.iter().map(|name| gymnasium_frame(name).id).collect();
        let mujoco_ids: Vec<&str> = REGISTRY
            .iter()
            .filter(|entry| entry.id.ends_with("-v4") || entry.id.ends_with("-v5"))
            .map(|entry| entry.id)
            .collect();
        for id in mujoco_ids {
            assert!(drawn.iter().any(|d| d == id), "{id} has no Gymnasium frame to match");
        }
    }

    /// Gymnasium's `render_fps`, `round(1 / dt)`, of task `T`'s model.
    fn render_fps<T: MujocoTask>() -> f64 {
        let model = MujocoModel::<T>::load_default().unwrap();
        (1.0 / (model.mj_model().opt().timestep * T::FRAME_SKIP as f64)).round()
    }

    /// The registry's frame rate of each MuJoCo env is one frame a step, as Gymnasium's.
    #[test]
    fn frame_rates_are_one_frame_a_step() {
        use crate::envs::*;
        let fps = [
            (Walker2dTask::ID, render_fps::<Walker2dTask>()),
            (HopperTask::ID, render_fps::<HopperTask>()),
            (HalfCheetahTask::ID, render_fps::<HalfCheetahTask>()),
            (SwimmerTask::ID, render_fps::<SwimmerTask>()),
            (InvertedPendulumTask::ID, render_fps::<InvertedPendulumTask>()),
            (InvertedDoublePendulumTask::ID, render_fps::<InvertedDoublePendulumTask>()),
            (ReacherTask::ID, render_fps::<ReacherTask>()),
            (AntTask::ID, render_fps::<AntTask>()),
            (HumanoidTask::ID, render_fps::<HumanoidTask>()),
            (HumanoidStandupTask::ID, render_fps::<HumanoidStandupTask>()),
            (Walker2dV5Task::ID, render_fps::<Walker2dV5Task>()),
            (HopperV5Task::ID, render_fps::<HopperV5Task>()),
            (HalfCheetahV5Task::ID, render_fps::<HalfCheetahV5Task>()),
            (SwimmerV5Task::ID, render_fps::<SwimmerV5Task>()),
            (InvertedPendulumV5Task::ID, render_fps::<InvertedPendulumV5Task>()),
            (InvertedDoublePendulumV5Task::ID, render_fps::<InvertedDoublePendulumV5Task>()),
            (ReacherV5Task::ID, render_fps::<ReacherV5Task>()),
            (AntV5Task::ID, render_fps::<AntV5Task>()),
            (HumanoidV5Task::ID, render_fps::<HumanoidV5Task>()),
            (HumanoidStandupV5Task::ID, render_fps::<HumanoidStandupV5Task>()),
            (PusherV5Task::ID, render_fps::<PusherV5Task>()),
        ];
        for (id, fps) in fps {
            assert_eq!(find_env(id).unwrap().render.unwrap().fps, fps, "{id}");
        }
    }
}
