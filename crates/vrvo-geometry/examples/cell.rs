//! Builds the buffered Voronoi cells of the paper's 25-agent antipodal circle and prints them.
//!
//! `cargo run --release -p vrvo-geometry --example cell`

use vrvo_geometry::{bvc, Bounds, DVec2, Disc, GeometryError};

fn main() -> Result<(), GeometryError> {
    let (n, circle_radius, radius) = (25, 5.0, 0.25);
    let discs: Vec<Disc> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            Disc::new(circle_radius * DVec2::from_angle(a), radius)
        })
        .collect();
    for (i, agent) in discs.iter().enumerate() {
        let neighbours: Vec<Disc> = discs
            .iter()
            .enumerate()
            .filter(|(j, d)| *j != i && d.center.distance(agent.center) < 5.0)
            .map(|(_, d)| *d)
            .collect();
        let cell = bvc(agent, &neighbours, &[], &Bounds::Local { half_extent: 5.0 })?;
        println!(
            "agent {i:2} at ({:6.3}, {:6.3}): {} neighbours, cell of {:2} vertices, area {:7.3} m²",
            agent.center.x,
            agent.center.y,
            neighbours.len(),
            cell.polygon.len(),
            cell.polygon.area()
        );
    }
    Ok(())
}
