//! Builds the walls of the shipped L-Maze into this program's own Rapier `PhysicsWorld`
//! and casts mphrl's lidar there: the 4 world-axis rays of the paper at the maze's
//! waypoints, and an 8-ray scan that turns with a heading.
//!
//! Run: `cargo run --release --example maze_walls`

use mphrl::maze::Maze;
use mphrl::sim::{insert_walls, Lidar, LidarConfig, RayFrame};
use rapier3d::prelude::*;

fn main() -> Result<(), mphrl::maze::MazeError> {
    let maze = Maze::shipped("l-maze")?;
    println!(
        "{}: {} corridors, {} walls, {:.1} m from start to goal along the corridors",
        maze.name(),
        maze.corridors().len(),
        maze.walls().len(),
        maze.path_distance(maze.start())
    );

    // Our own world, Z up. The walls go in on one fixed body, friction 1, no skin.
    let mut physics = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -9.81),
        ..PhysicsWorld::default()
    };
    let walls = insert_walls(
        &mut physics.bodies,
        &mut physics.colliders,
        maze.walls(),
        1.0,
        0.0,
    );
    println!("wall colliders: {:?} ...", &walls[..2]);
    // Scene queries see colliders once collision detection (or a step) has run.
    physics.detect_collisions(&(), &());
    let query = physics.query_pipeline_with_filter(Lidar::wall_filter());

    let lidar = Lidar::new(&LidarConfig::default());
    let mut d = vec![0.0; lidar.len()];
    println!("4 world-axis rays (E, N, W, S) [m]:");
    for &p in maze.waypoints() {
        lidar.scan_query(&query, p, 0.0, &mut d);
        println!("  at ({:5.1}, {:5.1}): {d:.2?}", p[0], p[1]);
    }

    let ring = Lidar::new(&LidarConfig {
        rays: 8,
        frame: RayFrame::Yaw,
        max_range: 10.0,
        ..LidarConfig::default()
    });
    let mut d = vec![0.0; ring.len()];
    let yaw = std::f32::consts::FRAC_PI_4;
    ring.scan_query(&query, [12.0, 6.0], yaw, &mut d);
    println!("8 rays from (12, 6) turned by 45 deg, range 10 m: {d:.2?}");
    Ok(())
}
