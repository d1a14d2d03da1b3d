//! The native half of the Python package `mphrl` (module `mphrl._mphrl`): one environment
//! ([`PyEnv`], Python `Env`) and a vector of them stepped on Rust threads with the GIL
//! released ([`PyVecEnv`], Python `VecEnv`). The Gymnasium classes in `mphrl/` wrap these;
//! this file only converts between numpy and the `mphrl` crate, which knows nothing of Python.
//!
//! Arrays are float32 and batch-first: observations `(num_envs, observation_dim)`, actions
//! `(num_envs, action_dim)`. Each array a step returns is one buffer written by the Rust
//! threads and handed to numpy without a copy.

use mphrl::env::{
    AntMaze, AntMazeConfig, Env, EnvSpec, EnvStateError, Info, LabelScheme, Labels, PickPlace,
    PickPlaceConfig, PickPlaceTask, PointMaze, PointMazeConfig, Step, VecEnv,
};
use mphrl::maze::Maze;
use mphrl::render::{self, RgbImage};
use mphrl::sim::Shape;
use numpy::ndarray::{Array2, Array3};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// One world: a maze (with the point mass or the ant) or a pick-and-place task.
enum World {
    /// The point mass in a maze.
    Point(PointMaze),
    /// The ant in a maze.
    Ant(AntMaze),
    /// The stacker arm's task.
    Arm(PickPlace),
}

/// Runs `$body` with `$e` bound to the world's environment, whatever its kind.
macro_rules! each {
    ($world:expr, $e:ident => $body:expr) => {
        match $world {
            World::Point($e) => $body,
            World::Ant($e) => $body,
            World::Arm($e) => $body,
        }
    };
}

impl Env for World {
    fn spec(&self) -> &EnvSpec {
        each!(self, e => e.spec())
    }
    fn labels(&self) -> Labels {
        each!(self, e => e.labels())
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        each!(self, e => e.reset(seed, obs))
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Step {
        each!(self, e => e.step(action, obs))
    }
    fn save_state(&self) -> Vec<u8> {
        each!(self, e => e.save_state())
    }
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), EnvStateError> {
        each!(self, e => e.load_state(bytes))
    }
    fn shapes(&self) -> Vec<Shape> {
        each!(self, e => e.shapes())
    }
}

/// `defaults` with the keys of the JSON object `overrides` put over it, recursively (an
/// unknown key or a value of the wrong type is an error naming it), then validated.
fn configure<C: Serialize + DeserializeOwned>(
    defaults: C,
    overrides: Option<&str>,
    validate: impl Fn(&C) -> Result<(), mphrl::check::InvalidValue>,
) -> Result<C, String> {
    let config = match overrides {
        None => defaults,
        Some(text) => {
            let overrides: serde_json::Value =
                serde_json::from_str(text).map_err(|e| format!("config: {e}"))?;
            let mut value = serde_json::to_value(defaults).map_err(|e| e.to_string())?;
            merge(&mut value, overrides);
            serde_path_to_error::deserialize(value).map_err(|e| match e.path().to_string() {
                p if p == "." => format!("config: {}", e.inner()),
                p => format!("config.{p}: {}", e.inner()),
            })?
        }
    };
    validate(&config).map_err(|e| format!("config.{e}"))?;
    Ok(config)
}

/// Puts `over` onto `base`: objects key by key, anything else replaced.
fn merge(base: &mut serde_json::Value, over: serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(base), serde_json::Value::Object(over)) => {
            for (k, v) in over {
                match base.get_mut(&k) {
                    Some(b) => merge(b, v),
                    None => {
                        base.insert(k, v);
                    }
                }
            }
        }
        (base, over) => *base = over,
    }
}

/// The environment kinds, as Python names them.
const KINDS: &str = "\"point-maze\", \"ant-maze\" or \"pick-place\"";

impl World {
    /// A world of `kind` on `task` (a maze reference, or a pick-and-place task name) with
    /// its default configuration (the presets' for the ant: `mujoco-motion`) under the
    /// JSON `overrides`.
    fn new(kind: &str, task: &str, overrides: Option<&str>) -> Result<World, String> {
        let maze = || Maze::load(task).map_err(|e| e.to_string());
        Ok(match kind {
            "point-maze" => {
                let c = configure(
                    PointMazeConfig::default(),
                    overrides,
                    PointMazeConfig::validate,
                )?;
                World::Point(PointMaze::new(maze()?, c))
            }
            "ant-maze" => {
                let defaults = mphrl::experiment::presets::ant_maze_config();
                let c = configure(defaults, overrides, AntMazeConfig::validate)?;
                World::Ant(AntMaze::new(maze()?, c))
            }
            "pick-place" => {
                let c = configure(
                    PickPlaceConfig::default(),
                    overrides,
                    PickPlaceConfig::validate,
                )?;
                let task = PickPlaceTask::from_name(task).map_err(|e| e.to_string())?;
                World::Arm(PickPlace::new(task, c))
            }
            _ => {
                return Err(format!(
                    "unknown environment kind {kind:?}: expected {KINDS}"
                ))
            }
        })
    }

    /// The whole environment configuration as JSON.
    fn config_json(&self) -> String {
        let json = match self {
            World::Point(e) => serde_json::to_string(e.config()),
            World::Ant(e) => serde_json::to_string(e.config()),
            World::Arm(e) => serde_json::to_string(e.config()),
        };
        json.expect("configurations serialize")
    }

    /// Simulated time of one environment step (s).
    fn control_dt(&self) -> f32 {
        match self {
            World::Point(e) => e.config().dt * e.config().substeps as f32,
            World::Ant(e) => e.config().sim.dt * e.config().sim.substeps as f32,
            World::Arm(e) => e.config().sim.dt * e.config().sim.substeps as f32,
        }
    }

    /// The world as it is now, as an RGB image.
    fn frame(&self, caption: &str) -> Result<RgbImage, render::RenderError> {
        match self {
            World::Point(e) => render::maze_frame(e.maze(), e, caption),
            World::Ant(e) => render::maze_frame(e.maze(), e, caption),
            World::Arm(e) => render::pick_place_frame(e, caption),
        }
    }
}

fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// Checks that `action` has `dim` finite entries, naming it `which` in the error.
fn check_action(action: &[f32], dim: usize, which: &str) -> PyResult<()> {
    mphrl::env::check_action(action, dim).map_err(|e| value_error(format!("{which}: {e}")))
}

/// The static description of a world, shared by `Env` and `VecEnv`.
fn describe<'py>(py: Python<'py>, world: &World) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("observation_dim", world.observation_dim())?;
    d.set_item("action_dim", world.action_dim())?;
    d.set_item("horizon", world.horizon())?;
    d.set_item("control_dt", world.control_dt())?;
    d.set_item("reward_terms", world.reward_terms().to_vec())?;
    let layout: Vec<(&str, usize, usize)> = world
        .observation_layout()
        .iter()
        .map(|r| (r.name, r.start, r.len))
        .collect();
    d.set_item("observation_layout", layout)?;
    d.set_item("label_schemes", scheme_names(world.label_schemes()))?;
    d.set_item("config", world.config_json())?;
    Ok(d)
}

/// A scheme's name as a Python key: `corridor`, `box_stage`, ...
fn scheme_name(s: LabelScheme) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(|n| n.replace('-', "_")))
        .unwrap_or_default()
}

fn scheme_names(schemes: &[LabelScheme]) -> Vec<String> {
    schemes.iter().copied().map(scheme_name).collect()
}

/// One step's info as a dict: `success`, `reward_<term>` per reward term, `label_<scheme>`
/// (the hard label of the state the action was taken in) per label scheme, `position` and
/// `velocity` (m, m/s, world), `path_distance` (m), and `release` at a step that ended a
/// release attempt (pick-and-place).
fn info_dict<'py>(py: Python<'py>, world: &World, info: &Info) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("success", info.success)?;
    for (name, v) in world.reward_terms().iter().zip(info.reward_terms) {
        d.set_item(format!("reward_{name}"), v)?;
    }
    for &s in world.label_schemes() {
        if let Some(k) = info.labels.hard(s) {
            d.set_item(format!("label_{}", scheme_name(s)), k)?;
        }
    }
    d.set_item("position", info.position.to_vec().into_pyarray(py))?;
    d.set_item("velocity", info.velocity.to_vec().into_pyarray(py))?;
    d.set_item("path_distance", info.path_distance)?;
    if let Some(r) = info.release {
        d.set_item("release", r)?;
    }
    if let Some(f) = info.failure {
        d.set_item("failure", format!("{f:?}"))?;
    }
    Ok(d)
}

/// `values` as a `(rows, cols)` numpy array (the buffer moves to numpy, no copy).
fn matrix<T: numpy::Element>(
    py: Python<'_>,
    values: Vec<T>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    Ok(Array2::from_shape_vec((rows, cols), values)
        .map_err(value_error)?
        .into_pyarray(py))
}

fn image<'py>(py: Python<'py>, img: RgbImage) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let shape = (img.height as usize, img.width as usize, 3);
    let a = Array3::from_shape_vec(shape, img.pixels).map_err(value_error)?;
    Ok(a.into_pyarray(py))
}

/// One environment: `Env(kind, task, config=None)`, `kind` one of "point-maze", "ant-maze",
/// "pick-place"; `task` a maze reference (a shipped name such as "10-maze/01" or a path to
/// a maze file ending in .toml) or a pick-and-place task ("task-0" .. "task-7"); `config`
/// JSON text of configuration keys to change.
#[pyclass(name = "Env", module = "mphrl._mphrl")]
struct PyEnv {
    world: World,
    obs: Vec<f32>,
    episode_steps: usize,
}

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (kind, task, config=None))]
    fn new(kind: &str, task: &str, config: Option<&str>) -> PyResult<Self> {
        let world = World::new(kind, task, config).map_err(value_error)?;
        let obs = vec![0.0; world.observation_dim()];
        Ok(Self {
            world,
            obs,
            episode_steps: 0,
        })
    }

    /// Dimensions, horizon, control step (s), reward terms, observation layout, label schemes and the whole
    /// configuration (JSON).
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, &self.world)
    }

    /// Starts an episode whose initial-state noise is drawn from `seed`; the first
    /// observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> Bound<'py, PyArray1<f32>> {
        self.world.reset(seed, &mut self.obs);
        self.episode_steps = 0;
        PyArray1::from_slice(py, &self.obs)
    }

    /// Applies `action` (float32, length action_dim, finite); returns
    /// (observation, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f32,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let action = action.as_slice().map_err(value_error)?;
        check_action(action, self.world.action_dim(), "action")?;
        let step = self.world.step(action, &mut self.obs);
        self.episode_steps += 1;
        let info = info_dict(py, &self.world, &step.info)?;
        Ok((
            PyArray1::from_slice(py, &self.obs),
            step.reward,
            step.terminated,
            step.truncated,
            info,
        ))
    }

    /// The environment as it is now: an RGB image, `(height, width, 3)` uint8.
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let caption = format!("step {}", self.episode_steps);
        image(py, self.world.frame(&caption).map_err(value_error)?)
    }
}

/// What one vector step produced, row i for env i (filled on the Rust threads).
struct Batch {
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    reward: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    stepped: Vec<bool>,
    success: Vec<bool>,
    reward_terms: Vec<f32>,
    labels: Vec<i64>,
    position: Vec<f32>,
    velocity: Vec<f32>,
    path_distance: Vec<f32>,
    episode_return: Vec<f32>,
    episode_length: Vec<i64>,
}

/// `num_envs` environments of one kind and task, stepped in parallel on `threads` Rust
/// threads with automatic resets: `VecEnv(kind, task, num_envs, threads=1, seed=0,
/// config=None)`. Env i draws its episodes' initial states from the ChaCha8 stream
/// (seed, i), so results are the same for every thread count.
#[pyclass(name = "VecEnv", module = "mphrl._mphrl")]
struct PyVecEnv {
    inner: VecEnv<World>,
    terms: usize,
    schemes: &'static [LabelScheme],
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (kind, task, num_envs, threads=1, seed=0, config=None))]
    fn new(
        kind: &str,
        task: &str,
        num_envs: usize,
        threads: usize,
        seed: u64,
        config: Option<&str>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(value_error("num_envs: at least 1"));
        }
        let envs = (0..num_envs)
            .map(|_| World::new(kind, task, config))
            .collect::<Result<Vec<_>, _>>()
            .map_err(value_error)?;
        let terms = envs[0].reward_terms().len();
        let schemes = envs[0].label_schemes();
        Ok(Self {
            inner: VecEnv::new(envs, seed).with_threads(threads),
            terms,
            schemes,
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    /// As `Env.describe`.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, self.inner.actors()[0].env())
    }

    /// Restarts every env's seed stream from `seed` (as a new VecEnv of that seed) and
    /// resets them; the observations, `(num_envs, observation_dim)`.
    fn reseed<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let inner = &mut self.inner;
        py.detach(|| inner.reseed(seed));
        self.observations(py)
    }

    /// Resets every env with the next seed of its stream; the observations.
    fn reset_all<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let inner = &mut self.inner;
        py.detach(|| inner.reset_all());
        self.observations(py)
    }

    /// The current observations, `(num_envs, observation_dim)`.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, d) = (self.inner.len(), self.inner.observation_dim());
        let mut obs = Vec::with_capacity(n * d);
        for a in self.inner.actors() {
            obs.extend_from_slice(a.observation());
        }
        matrix(py, obs, n, d)
    }

    /// Steps env i with row i of `actions` (`(num_envs, action_dim)` float32) where
    /// `mask[i]` (default: every env); an env whose episode ends is reset at once. Returns a
    /// dict of arrays, row i for env i: `obs` (the next observation: the new episode's first
    /// after an end), `final_obs` (the observation that ended an episode; zeros elsewhere),
    /// `reward`, `terminated`, `truncated`, `stepped` (the mask), `success`,
    /// `reward_terms` `(num_envs, terms)`, `labels` `(num_envs, schemes)` (hard labels of the
    /// state the action was taken in), `position`, `velocity` `(num_envs, 3)`,
    /// `path_distance`, and `episode_return`, `episode_length` of episodes that ended.
    /// Envs not stepped keep their observation and report zeros.
    #[pyo3(signature = (actions, mask=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (n, ad, od) = (
            self.inner.len(),
            self.inner.action_dim(),
            self.inner.observation_dim(),
        );
        if actions.shape() != [n, ad] {
            return Err(value_error(format!(
                "actions: shape {:?}, expected ({n}, {ad})",
                actions.shape()
            )));
        }
        let actions = actions.as_slice().map_err(value_error)?;
        let mask: Vec<bool> = match &mask {
            Some(m) => m.as_slice().map_err(value_error)?.to_vec(),
            None => vec![true; n],
        };
        if mask.len() != n {
            return Err(value_error(format!(
                "mask: {} values for {n} environments",
                mask.len()
            )));
        }
        for (i, row) in actions.chunks(ad).enumerate() {
            if mask[i] {
                check_action(row, ad, &format!("actions[{i}]"))?;
            }
        }
        let (terms, schemes) = (self.terms, self.schemes);
        let inner = &mut self.inner;
        let batch = py.detach(|| step_batch(inner, actions, &mask, terms, schemes));
        let d = PyDict::new(py);
        d.set_item("obs", matrix(py, batch.obs, n, od)?)?;
        d.set_item("final_obs", matrix(py, batch.final_obs, n, od)?)?;
        d.set_item("reward", batch.reward.into_pyarray(py))?;
        d.set_item("terminated", batch.terminated.into_pyarray(py))?;
        d.set_item("truncated", batch.truncated.into_pyarray(py))?;
        d.set_item("stepped", batch.stepped.into_pyarray(py))?;
        d.set_item("success", batch.success.into_pyarray(py))?;
        d.set_item("reward_terms", matrix(py, batch.reward_terms, n, terms)?)?;
        d.set_item("labels", matrix(py, batch.labels, n, schemes.len())?)?;
        d.set_item("position", matrix(py, batch.position, n, 3)?)?;
        d.set_item("velocity", matrix(py, batch.velocity, n, 3)?)?;
        d.set_item("path_distance", batch.path_distance.into_pyarray(py))?;
        d.set_item("episode_return", batch.episode_return.into_pyarray(py))?;
        d.set_item("episode_length", batch.episode_length.into_pyarray(py))?;
        Ok(d)
    }

    /// Steps every env `steps` times with uniform random actions in [-1, 1] drawn in Rust
    /// (ChaCha8 of `seed`) with the GIL released; the wall time (s). What the Rust env
    /// alone costs, against which the Python layer's overhead is measured.
    fn run_random(&mut self, py: Python<'_>, steps: usize, seed: u64) -> f64 {
        let inner = &mut self.inner;
        py.detach(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut actions = vec![0.0f32; inner.len() * inner.action_dim()];
            let t0 = std::time::Instant::now();
            for _ in 0..steps {
                actions
                    .iter_mut()
                    .for_each(|a| *a = rng.random_range(-1.0..=1.0));
                inner.step(&actions);
            }
            t0.elapsed().as_secs_f64()
        })
    }

    /// Env `i` as it is now: an RGB image, `(height, width, 3)` uint8.
    fn render<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let actor = self
            .inner
            .actors()
            .get(i)
            .ok_or_else(|| value_error(format!("env {i} of {}", self.inner.len())))?;
        let caption = format!("env {i}");
        image(py, actor.env().frame(&caption).map_err(value_error)?)
    }
}

/// Steps the envs of `mask` with their rows of `actions` on the VecEnv's threads and
/// gathers every output row into one buffer per quantity.
fn step_batch(
    inner: &mut VecEnv<World>,
    actions: &[f32],
    mask: &[bool],
    terms: usize,
    schemes: &[LabelScheme],
) -> Batch {
    let (n, ad, od) = (inner.len(), inner.action_dim(), inner.observation_dim());
    let mut steps = vec![None; n];
    inner.par_actors(&mut steps, |i, actor, out| {
        if mask[i] {
            *out = Some(actor.step(&actions[i * ad..(i + 1) * ad]));
        }
    });
    let mut b = Batch {
        obs: Vec::with_capacity(n * od),
        final_obs: vec![0.0; n * od],
        reward: vec![0.0; n],
        terminated: vec![false; n],
        truncated: vec![false; n],
        stepped: mask.to_vec(),
        success: vec![false; n],
        reward_terms: vec![0.0; n * terms],
        labels: vec![0; n * schemes.len()],
        position: vec![0.0; n * 3],
        velocity: vec![0.0; n * 3],
        path_distance: vec![0.0; n],
        episode_return: vec![0.0; n],
        episode_length: vec![0; n],
    };
    for (i, (actor, s)) in inner.actors().iter().zip(&steps).enumerate() {
        b.obs.extend_from_slice(actor.observation());
        let Some(s) = s else { continue };
        let (step, info) = (&s.step, &s.step.info);
        b.reward[i] = step.reward;
        b.terminated[i] = step.terminated;
        b.truncated[i] = step.truncated;
        b.success[i] = info.success;
        b.reward_terms[i * terms..(i + 1) * terms].copy_from_slice(&info.reward_terms[..terms]);
        for (j, &scheme) in schemes.iter().enumerate() {
            b.labels[i * schemes.len() + j] = info.labels.hard(scheme).map_or(-1, |k| k as i64);
        }
        b.position[i * 3..(i + 1) * 3].copy_from_slice(&info.position);
        b.velocity[i * 3..(i + 1) * 3].copy_from_slice(&info.velocity);
        b.path_distance[i] = info.path_distance;
        if let Some(e) = s.episode {
            b.final_obs[i * od..(i + 1) * od].copy_from_slice(actor.final_observation());
            b.episode_return[i] = e.episode_return;
            b.episode_length[i] = e.length as i64;
        }
    }
    b
}

/// The shipped mazes' names (`10-maze/01`, `l-maze`, ...), for `gymnasium.make`'s `maze`.
#[pyfunction]
fn shipped_mazes() -> Vec<&'static str> {
    mphrl::maze::shipped::SHIPPED
        .iter()
        .map(|m| m.name)
        .collect()
}

/// The Python module `mphrl._mphrl`.
#[pymodule]
fn _mphrl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(shipped_mazes, m)?)?;
    Ok(())
}
