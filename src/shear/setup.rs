//! From a packing to a running shear cell.
//!
//! The cell is periodic in x with period `L` = the packing's box width (a sample
//! compressed between four walls is made periodic by joining its left and right faces).
//! Grains reaching within `wall_layer · d` of the packing's lowest point form the bottom
//! wall, those within `wall_layer · d` of its highest point the top wall (a packing's
//! `wall` tags, when present, take precedence). Each wall is rigid: its grains translate
//! together and never rotate. The bottom wall moves at `+v/2` and is fixed in y; the top
//! wall moves at `−v/2` (mirrored with `top_moves_positive_x`) and obeys `M ÿ = F_contacts,y − F_n` with `M` the mass of its grains.

use bevy_ecs::prelude::*;
use glam::{DMat2, DVec2};

use super::config::ShearConfig;
use super::measure::{ShearGeometry, ShearMeasurePlugin};
use crate::measure::{MicroMeasurePlugin, TessellationNeighbours};
use crate::prelude::*;
use crate::sample::{Domain, GrainRecord, Packing};

/// A built shear cell.
pub struct ShearCell {
    /// The simulation (not yet stepped).
    pub sim: Simulation,
    /// The top wall entity.
    pub top: Entity,
    /// The bottom wall entity.
    pub bottom: Entity,
    /// Fixed geometry and loading.
    pub geometry: ShearGeometry,
}

/// Why a shear cell could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The packing has too few grains in a wall layer or in between.
    #[error("wall layers: {0}")]
    Layers(String),
    /// The simulation could not be built.
    #[error("{0}")]
    Build(BuildError),
}

/// Which layer a grain belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Layer {
    Bottom,
    Top,
    Free,
}

fn classify(packing: &Packing, layer: f64) -> Vec<Layer> {
    let tagged = packing.grains.iter().any(|g| g.wall.is_some());
    if tagged {
        return packing
            .grains
            .iter()
            .map(|g| match g.wall.as_deref() {
                Some("bottom") => Layer::Bottom,
                Some("top") => Layer::Top,
                _ => Layer::Free,
            })
            .collect();
    }
    let lo = packing.grains.iter().flat_map(|g| g.vertices.iter().map(|p| p.y)).fold(f64::INFINITY, f64::min);
    let hi = packing.grains.iter().flat_map(|g| g.vertices.iter().map(|p| p.y)).fold(f64::NEG_INFINITY, f64::max);
    packing
        .grains
        .iter()
        .map(|g| {
            let (a, b) =
                g.vertices.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.y), b.max(p.y)));
            if a < lo + layer {
                Layer::Bottom
            } else if b > hi - layer {
                Layer::Top
            } else {
                Layer::Free
            }
        })
        .collect()
}

/// Build the shear cell from `packing` with `config`'s material and loading. Walls start at
/// rest (the driver settles the packing first, then sets the wall velocities).
pub fn build_shear_cell(config: &ShearConfig, packing: &Packing) -> Result<ShearCell, SetupError> {
    build_shear_cell_with(config, packing, SimulationBuilder::new)
}

/// [`build_shear_cell`] on a builder of one's own making from the cell's parameters (the
/// tests build the cell on an independent step to compare).
pub fn build_shear_cell_with(
    config: &ShearConfig,
    packing: &Packing,
    builder: impl FnOnce(SimParams) -> SimulationBuilder,
) -> Result<ShearCell, SetupError> {
    let d = packing.mean_diameter;
    let width = packing.domain.width;
    let params = SimParams {
        dt: config.dt,
        dt_fraction: config.dt_fraction,
        integrator: config.integrator,
        gravity: DVec2::ZERO,
        background_damping: config.background_damping,
        periodic_x: Some(PeriodicX { x_min: 0.0, width }),
        threads: config.threads,
    };
    let mut b = builder(params);
    let mut material = config.material();
    material.density = packing.density;
    b.materials(vec![material]);
    if let Some(pairs) = &packing.tessellation_neighbours {
        b.world.insert_resource(TessellationNeighbours::new(pairs.iter().copied()));
    }
    let layers = classify(packing, config.wall_layer * d);
    let (mut top, mut bottom) = (Vec::new(), Vec::new());
    let (mut area_free, mut area_wall) = (0.0, 0.0);
    for (g, layer) in packing.grains.iter().zip(&layers) {
        let mut spec = GrainSpec::new(g.vertices.clone());
        spec.id = Some(g.id as u32);
        if *layer == Layer::Free {
            spec.velocity = g.velocity.unwrap_or(DVec2::ZERO);
            spec.angular_velocity = g.angular_velocity.unwrap_or(0.0);
        }
        let area = polygon_area(&g.vertices);
        let e = b.spawn_grain(spec);
        match layer {
            Layer::Top => {
                top.push(e);
                area_wall += area;
            }
            Layer::Bottom => {
                bottom.push(e);
                area_wall += area;
            }
            Layer::Free => area_free += area,
        }
    }
    let free = layers.iter().filter(|l| **l == Layer::Free).count();
    if top.len() < 3 || bottom.len() < 3 || free < 10 {
        return Err(SetupError::Layers(format!(
            "{} top, {} bottom and {free} free grains; need at least 3, 3 and 10 (wall_layer = {} d)",
            top.len(),
            bottom.len(),
            config.wall_layer
        )));
    }
    let normal_force = config.pressure * width;
    let top_wall = b.spawn_wall(Wall::new(AxisControl::Velocity(0.0), AxisControl::Force(-normal_force), 0.0), &top);
    let bottom_wall = b.spawn_wall(Wall::fixed(0.0), &bottom);
    let geometry = ShearGeometry {
        width,
        normal_force,
        velocity: config.velocity,
        area_free,
        area_wall,
        mean_diameter: d,
        top: top_wall,
        bottom: bottom_wall,
        h0: 0.0,
        shear_origin: 0.0,
        sense: if config.top_moves_positive_x { 1.0 } else { -1.0 },
    };
    install_measurements(&mut b, config, &geometry);
    let sim = b.build().map_err(SetupError::Build)?;
    Ok(ShearCell { sim, top: top_wall, bottom: bottom_wall, geometry })
}

/// The shear cell's measurements (macroscopic, micro-mechanical, per-layer), its series and
/// the recorder.
fn install_measurements(b: &mut SimulationBuilder, config: &ShearConfig, geometry: &ShearGeometry) {
    b.world.insert_resource(geometry.clone());
    b.add_systems(super::settle::damp_top_wall.in_set(ForceSystems::Control));
    b.add_plugin(ShearMeasurePlugin);
    b.add_plugin(MicroMeasurePlugin {
        every: 0,
        layers: config.layers,
        strain_unit: config.profile_increment,
        strain_window: (config.steady_from, config.strain),
        ..MicroMeasurePlugin::default()
    });
    b.world.insert_resource(super::layers::LayerSeries { layers: config.layers, ..Default::default() });
    b.at(crate::schedule::Cadence::Measurements, super::layers::measure_layers.in_set(MeasureSystems::Derive));
    b.add_plugin(crate::experiment::SeriesPlugin::new(
        super::series::shear_series(),
        crate::experiment::SeriesCadence::Measurements,
    ));
    b.add_plugin(crate::record::RecordPlugin);
    if config.energy {
        b.add_plugin(crate::measure::energy::EnergyPlugin);
    }
}

/// Rebuild a shear cell from a saved `state` (see [`crate::state`]): `top` and `bottom` are the
/// indices of the walls in `state.walls`; `geometry` is the saved [`ShearGeometry`] (its
/// entities are replaced by the rebuilt walls'). The clock is restored; the measurement
/// resources are the plugins' fresh ones (the caller restores saved ones).
pub fn rebuild_shear_cell(
    config: &ShearConfig,
    state: &crate::state::SimState,
    top: usize,
    bottom: usize,
    mut geometry: ShearGeometry,
) -> Result<ShearCell, String> {
    let (mut b, walls) = state.builder_with_walls().map_err(|e| e.to_string())?;
    let (Some(&top_wall), Some(&bottom_wall)) = (walls.get(top), walls.get(bottom)) else {
        return Err(format!("the state has {} walls; the cell's are number {top} and {bottom}", walls.len()));
    };
    geometry.top = top_wall;
    geometry.bottom = bottom_wall;
    install_measurements(&mut b, config, &geometry);
    let mut sim = b.build().map_err(|e| e.to_string())?;
    state.restore_clock(&mut sim);
    Ok(ShearCell { sim, top: top_wall, bottom: bottom_wall, geometry })
}

/// The state of `cell` as a packing file: world-frame vertices, velocities, angles (since
/// spawn), wall grains tagged `top` and `bottom`, the period as the box width; `sample` is
/// the mean diameter (m) and areal density (kg/m²).
pub fn end_packing(cell: &mut ShearCell, config: &ShearConfig, sample: (f64, f64)) -> Packing {
    let (top, bottom) = (cell.top, cell.bottom);
    let world = &mut cell.sim.world;
    let width = world.resource::<SimParams>().periodic_x.map_or(0.0, |p| p.width);
    let mut q =
        world.query::<(&ParticleId, &Shape, &Position, &Angle, &Velocity, &AngularVelocity, Option<&WallMember>)>();
    let mut grains: Vec<GrainRecord> = q
        .iter(world)
        .map(|(id, shape, x, a, v, w, member)| {
            let rot = DMat2::from_angle(a.0);
            GrainRecord {
                id: id.0 as u64,
                vertices: shape.0.vertices.iter().map(|p| x.0 + rot * *p).collect(),
                velocity: Some(v.0),
                angular_velocity: Some(w.0),
                angle: Some(a.0),
                wall: member.and_then(|m| {
                    if m.0 == top {
                        Some("top".to_string())
                    } else if m.0 == bottom {
                        Some("bottom".to_string())
                    } else {
                        None
                    }
                }),
            }
        })
        .collect();
    grains.sort_by_key(|g| g.id);
    let height = grains.iter().flat_map(|g| g.vertices.iter().map(|p| p.y)).fold(0.0, f64::max);
    let domain = Domain { width, height, periodic_x: true, periodic_y: false };
    let mut packing = Packing::new(domain, sample.0, sample.1, config.seed, &[]);
    packing.material = Some(config.material()).map(|mut m| {
        m.density = sample.1;
        m
    });
    packing.grains = grains;
    packing.tessellation_neighbours = world.get_resource::<TessellationNeighbours>().map(TessellationNeighbours::pairs);
    packing
}
