//! The random scenes of the suites: [`random_scene`], seeded, with its agents, static obstacles
//! and moving obstacles.

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vrvo_geometry::StaticObstacle;
use vrvo_scenario::{AgentSpec, Motion, MovingObstacleSpec, PlannerKind};

use super::{Scene, Suite};

/// A convex polygon of `sides` vertices on a circle of `radius` around `center`, at jittered
/// angles (points on a circle in angular order are always in convex position).
fn random_polygon(rng: &mut ChaCha8Rng, center: DVec2, radius: f64) -> Vec<DVec2> {
    let sides = rng.random_range(3..=6usize);
    let step = std::f64::consts::TAU / sides as f64;
    let turn = rng.random_range(0.0..std::f64::consts::TAU);
    (0..sides)
        .map(|k| {
            let a = turn + step * (k as f64 + rng.random_range(-0.3..0.3));
            center + radius * DVec2::from_angle(a)
        })
        .collect()
}

/// The scene of `seed` in `suite`. Deterministic: the same seed gives the same scene.
pub fn random_scene(seed: u64, suite: Suite) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(2..=100usize);
    let density = rng.random_range(0.3..1.0);
    let radii: Vec<f64> = (0..n).map(|_| rng.random_range(0.15..0.4)).collect();
    let with_obstacles = rng.random_bool(0.5);
    let sizes: Vec<f64> = if with_obstacles {
        (0..rng.random_range(1..=4usize))
            .map(|_| rng.random_range(0.3..1.2))
            .collect()
    } else {
        Vec::new()
    };
    // Room for the agents at the density, plus the obstacles' area.
    let obstacle_area: f64 = sizes.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let half = 0.5 * (n as f64 / density + obstacle_area).sqrt();
    let shapes: Vec<(Vec<DVec2>, StaticObstacle)> = sizes
        .iter()
        .filter_map(|&r| {
            let c = DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half));
            let poly = random_polygon(&mut rng, c, r);
            StaticObstacle::new(&poly).ok().map(|o| (poly, o))
        })
        .collect();
    let starts = random_spots(&mut rng, &radii, half, &shapes);
    let goals = random_spots(&mut rng, &radii, half, &shapes);
    let dynamics = suite.dynamics();
    let agents: Vec<AgentSpec> = starts
        .iter()
        .zip(&goals)
        .zip(&radii)
        .filter_map(|((s, g), &radius)| {
            Some(AgentSpec {
                position: (*s)?,
                goal: (*g)?,
                radius,
                dynamics,
                planner: PlannerKind::Vrvo,
                ..AgentSpec::default()
            })
        })
        .collect();
    let mut agents = agents;
    if matches!(suite, Suite::DifferentialDrive | Suite::AcceleratedDrive) {
        // Drawn last, so its scenes are the single integrators' of the same seed, facing anywhere.
        for a in &mut agents {
            a.heading = Some(rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
            if suite == Suite::AcceleratedDrive {
                a.max_angular_accel = Some(super::ACCELERATED_DRIVE_ANGULAR_ACCEL);
            }
        }
    }
    let mut moving_obstacles = Vec::new();
    if suite == Suite::DoubleIntegrator && rng.random_bool(0.75) {
        moving_obstacles = random_moving_obstacles(&mut rng, half, &agents);
    }
    Scene {
        seed,
        agents,
        obstacles: shapes.into_iter().map(|(p, _)| p).collect(),
        moving_obstacles,
        steps: suite.steps(),
        deadlock_params: None,
        sensing: None,
    }
}

/// A spot for a disc of each of `radii`, in turn, in the square of half-side `half`: the first of
/// up to 10,000 random points that keeps 2 cm clear of the discs placed before it and of the
/// static obstacles of `shapes`; `None` where none does.
fn random_spots(
    rng: &mut ChaCha8Rng,
    radii: &[f64],
    half: f64,
    shapes: &[(Vec<DVec2>, StaticObstacle)],
) -> Vec<Option<DVec2>> {
    let mut placed: Vec<(DVec2, f64)> = Vec::with_capacity(radii.len());
    radii
        .iter()
        .map(|&r| {
            let spot = (0..10_000).find_map(|_| {
                let p = DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half));
                let clear = placed.iter().all(|&(q, rq)| q.distance(p) >= r + rq + 0.02)
                    && shapes
                        .iter()
                        .all(|(_, o)| o.distance_to_point(p) >= r + 0.02);
                clear.then_some(p)
            });
            if let Some(p) = spot {
                placed.push((p, r));
            }
            spot
        })
        .collect()
}

/// One to four non-reactive moving obstacles for a scene of half-side `half`, each kept only if it
/// starts 2 cm clear of every one of `agents`.
fn random_moving_obstacles(
    rng: &mut ChaCha8Rng,
    half: f64,
    agents: &[AgentSpec],
) -> Vec<MovingObstacleSpec> {
    let mut moving_obstacles = Vec::new();
    for _ in 0..rng.random_range(1..=4usize) {
        let radius = rng.random_range(0.2..0.4);
        let speed = rng.random_range(0.2..=1.0);
        let (position, motion) = random_motion(rng, half, speed);
        let clear = agents
            .iter()
            .all(|a| a.position.distance(position) >= a.radius + radius + 0.02);
        if clear {
            moving_obstacles.push(MovingObstacleSpec {
                position,
                radius,
                max_speed: speed,
                max_accel: 1.0,
                motion,
            });
        }
    }
    moving_obstacles
}

/// A moving obstacle's start and motion at `speed` (m/s) in a scene of half-side `half`: half of
/// them cross the scene from its edge, the others patrol a loop of waypoints inside it.
fn random_motion(rng: &mut ChaCha8Rng, half: f64, speed: f64) -> (DVec2, Motion) {
    if rng.random_bool(0.5) {
        // Crosses the scene from its edge, straight on, through whatever is there.
        let from = DVec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU));
        let start = from * (half + 1.0);
        let aim = DVec2::new(
            rng.random_range(-0.5 * half..0.5 * half),
            rng.random_range(-0.5 * half..0.5 * half),
        );
        (
            start,
            Motion::Constant {
                velocity: (aim - start).normalize_or_zero() * speed,
            },
        )
    } else {
        // Patrols a loop of waypoints inside the scene, from rest.
        let points: Vec<DVec2> = (0..rng.random_range(2..=4usize))
            .map(|_| DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half)))
            .collect();
        (
            points[0],
            Motion::Waypoints {
                points,
                looped: true,
            },
        )
    }
}
