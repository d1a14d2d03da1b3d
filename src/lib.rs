//! # mphrl
//!
//! Model Primitive Hierarchical Lifelong Reinforcement Learning (Wu, Gupta, Kochenderfer,
//! AAMAS 2019) in pure Rust, with its worlds simulated in Rapier: MuJoCo's ant quadruped
//! in generated mazes (and a fast point-mass version of the same mazes).
//!
//! Data flows one way: robot and maze files → [`sim`] world → [`env`](mod@env) → [`env::VecEnv`].
//!
//! The paper's mazes are compiled in ([`maze::shipped`]): `Maze::shipped("10-maze/01")`
//! needs no file, whatever the working directory; `Maze::from_file` reads your own.
//!
//! ```
//! use mphrl::env::{AntMaze, AntMazeConfig, Env};
//! use mphrl::maze::Maze;
//!
//! let maze = Maze::shipped("l-maze").expect("a shipped maze");
//! let mut env = AntMaze::new(maze, AntMazeConfig::default());
//! let mut obs = vec![0.0; env.observation_dim()];
//! env.reset(0, &mut obs);
//! let step = env.step(&[0.0; 8], &mut obs); // torques in Gymnasium's Ant order
//! println!("reward {} in corridor {:?}", step.reward, step.info.labels.hard(mphrl::env::LabelScheme::Corridor));
//! let world = &env.ant().world().physics; // the Rapier world, to query or render
//! println!("{} rigid bodies", world.bodies.len());
//! ```

pub mod bench;
pub mod check;
pub mod env;
pub mod evaluation;
pub mod experiment;
pub mod expert;
pub mod interrupt;
pub mod io;
pub mod maze;
pub mod motion_reference;
pub mod mphrl;

pub mod nn;
pub mod render;
pub mod replay;
pub mod robot;
pub mod sim;
pub mod tensorboard;
