//! Lidar: horizontal ray casts from the robot against the maze walls only (parry, through
//! Rapier's query pipeline).

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::WALL_GROUP;
use crate::check::{self, InvalidValue};
use crate::sim::World;

/// The frame the ray directions are fixed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RayFrame {
    /// Directions fixed in the world (the authors' layout: the ant's heading is ignored).
    World,
    /// Directions turn with the torso's yaw (a body-mounted scanner kept level).
    Yaw,
}

/// Ray layout: `rays` directions evenly spaced in the floor plane, ray k at angle
/// 2πk/rays counter-clockwise from +x (for 4 rays: E, N, W, S, the authors' 4 world-axis
/// rays), in `frame`, cast at height `height` above the floor from the robot's (x, y).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarConfig {
    /// Number of rays.
    pub rays: usize,
    /// Frame of the ray directions.
    pub frame: RayFrame,
    /// Maximum range (m): a ray that hits nothing within it reads this value.
    pub max_range: f32,
    /// Height of the scan plane above the floor (m). The scan is planar (walls are
    /// vertical), so it is cast at a fixed height that every wall reaches.
    pub height: f32,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self {
            rays: 4,
            frame: RayFrame::World,
            max_range: 50.0,
            height: 0.4,
        }
    }
}

impl LidarConfig {
    /// Checks every field's range: 1-360 rays, a range of at most 10 km, a scan height of
    /// at most 10 m.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("rays", self.rays, 1, 360)?;
        check::positive("max_range", self.max_range, 1e4)?;
        check::positive("height", self.height, 10.0)
    }
}

/// A lidar with precomputed ray directions.
#[derive(Clone, Debug)]
pub struct Lidar {
    config: LidarConfig,
    /// Unit directions (cos θ_k, sin θ_k) in the scan frame.
    directions: Vec<[f32; 2]>,
}

impl Lidar {
    /// A lidar with `config`'s ray layout.
    pub fn new(config: &LidarConfig) -> Self {
        let n = config.rays;
        let directions = (0..n)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / n as f32;
                // Snap the axis directions exactly (cos(π/2) is not 0 in f32).
                let snap = |x: f32| if x.abs() < 1e-6 { 0.0 } else { x };
                [snap(a.cos()), snap(a.sin())]
            })
            .collect();
        Self {
            config: config.clone(),
            directions,
        }
    }

    /// The layout.
    pub fn config(&self) -> &LidarConfig {
        &self.config
    }

    /// Number of rays (the length of a scan).
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// Whether the layout has no ray.
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// The query filter the lidar casts with: colliders in [`WALL_GROUP`] only.
    pub fn wall_filter() -> QueryFilter<'static> {
        QueryFilter::new().groups(InteractionGroups::new(
            Group::ALL,
            WALL_GROUP,
            InteractionTestMode::And,
        ))
    }

    /// Casts every ray from `origin_xy` (m, world) with the scanner's yaw `yaw` (rad)
    /// (ignored in the world frame) and writes the distance to the nearest wall (m) (or
    /// `max_range`) into `out[k]`. `out` has [`Lidar::len`] entries. A ray starting inside
    /// a wall reads 0.
    pub fn scan(&self, world: &World, origin_xy: [f32; 2], yaw: f32, out: &mut [f32]) {
        let query = world
            .physics
            .query_pipeline_with_filter(Self::wall_filter());
        self.scan_query(&query, origin_xy, yaw, out);
    }

    /// [`Lidar::scan`] in any Rapier world: `query` is that world's query pipeline (for a
    /// `PhysicsWorld`, `physics.query_pipeline_with_filter(Lidar::wall_filter())`), and
    /// the rays see whatever its filter lets through. Queries see colliders as of the
    /// world's last step or collision detection.
    pub fn scan_query(
        &self,
        query: &QueryPipeline<'_>,
        origin_xy: [f32; 2],
        yaw: f32,
        out: &mut [f32],
    ) {
        debug_assert_eq!(out.len(), self.directions.len());
        let (s, c) = match self.config.frame {
            RayFrame::World => (0.0, 1.0),
            RayFrame::Yaw => yaw.sin_cos(),
        };
        let origin = Vector::new(origin_xy[0], origin_xy[1], self.config.height);
        for (d, o) in self.directions.iter().zip(out.iter_mut()) {
            let dir = Vector::new(c * d[0] - s * d[1], s * d[0] + c * d[1], 0.0);
            let ray = Ray::new(origin, dir);
            *o = query
                .cast_ray(&ray, self.config.max_range, true)
                .map_or(self.config.max_range, |(_, toi)| toi);
        }
    }
}
