//! A shear cell's state as numpy arrays, and its controls. Read between two `run` calls of
//! the simulation (where the ECS components hold the exact state): grains by id, contacts by
//! (id_i, id_j), the two walls, the latest measurements. Units are SI, two-dimensional
//! (m, kg per metre of depth, s, N per metre of depth).

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use polydem::prelude::*;
use polydem::shear::ShearGeometry;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The entities of the two walls of a shear cell.
#[derive(Clone, Copy, Debug)]
pub struct Walls {
    /// The top wall (moves at −v/2 in x, free in y under F_n).
    pub top: Entity,
    /// The bottom wall (moves at +v/2 in x, fixed in y).
    pub bottom: Entity,
}

impl Walls {
    /// The walls in the order of the grains' `wall` codes: 1 bottom, 2 top.
    pub fn coded(&self) -> [Entity; 2] {
        [self.bottom, self.top]
    }

    fn named(&self, wall: &str) -> PyResult<Entity> {
        match wall {
            "top" => Ok(self.top),
            "bottom" => Ok(self.bottom),
            _ => Err(PyValueError::new_err(format!("wall `{wall}`: the shear cell's walls are `top` and `bottom`"))),
        }
    }
}

fn array<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyAny> {
    v.into_pyarray(py).into_any()
}

/// An (n, 2) array of vectors.
fn vectors<'py>(py: Python<'py>, v: &[DVec2]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y]).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([v.len(), 2])?.into_any())
}

/// The grains, sorted by id: `id`, `position` (m, (n, 2)), `angle` (rad, rotation since the
/// sample was made), `velocity` (m/s), `angular_velocity` (rad/s), `force` (N, contact forces
/// of the last step), `torque` (N m), `mass` (kg), `wall` (0 free, else 1 + the index of the
/// grain's wall in `walls`) and `vertices` (a list of (k, 2) arrays in the world frame, m).
pub fn grains<'py>(py: Python<'py>, world: &mut World, walls: &[Entity]) -> PyResult<Bound<'py, PyDict>> {
    let mut q = world.query::<(
        &ParticleId,
        &Shape,
        &Position,
        &Angle,
        &Velocity,
        &AngularVelocity,
        &Force,
        &Torque,
        &Mass,
        Option<&WallMember>,
    )>();
    let mut rows: Vec<_> = q.iter(world).collect();
    rows.sort_by_key(|r| r.0.0);
    let wall = |m: Option<&WallMember>| polydem::record::snapshots::wall_code(m, walls);
    let d = PyDict::new(py);
    d.set_item("id", array(py, rows.iter().map(|r| r.0.0).collect()))?;
    d.set_item("position", vectors(py, &rows.iter().map(|r| r.2.0).collect::<Vec<_>>())?)?;
    d.set_item("angle", array(py, rows.iter().map(|r| r.3.0).collect()))?;
    d.set_item("velocity", vectors(py, &rows.iter().map(|r| r.4.0).collect::<Vec<_>>())?)?;
    d.set_item("angular_velocity", array(py, rows.iter().map(|r| r.5.0).collect()))?;
    d.set_item("force", vectors(py, &rows.iter().map(|r| r.6.0).collect::<Vec<_>>())?)?;
    d.set_item("torque", array(py, rows.iter().map(|r| r.7.0).collect()))?;
    d.set_item("mass", array(py, rows.iter().map(|r| r.8.0).collect()))?;
    d.set_item("wall", array(py, rows.iter().map(|r| wall(r.9)).collect()))?;
    let mut vertices = Vec::with_capacity(rows.len());
    for r in &rows {
        let rot = DVec2::from_angle(r.3.0);
        let world_frame: Vec<DVec2> = r.1.0.vertices.iter().map(|p| r.2.0 + rot.rotate(*p)).collect();
        vertices.push(vectors(py, &world_frame)?);
    }
    d.set_item("vertices", vertices)?;
    Ok(d)
}

/// The contacts of the last step, sorted by (`id_i`, `id_j`): the columns of
/// `contacts_end.csv` (`polydem::record::contacts`) as arrays.
pub fn contacts<'py>(py: Python<'py>, world: &World) -> PyResult<Bound<'py, PyDict>> {
    let rows = polydem::record::contacts::contact_rows(world);
    let d = PyDict::new(py);
    d.set_item("id_i", array(py, rows.iter().map(|r| r.id_i).collect()))?;
    d.set_item("id_j", array(py, rows.iter().map(|r| r.id_j).collect()))?;
    d.set_item("wall_i", array(py, rows.iter().map(|r| r.wall_i).collect()))?;
    d.set_item("wall_j", array(py, rows.iter().map(|r| r.wall_j).collect()))?;
    d.set_item("centre_i", vectors(py, &rows.iter().map(|r| r.centre_i).collect::<Vec<_>>())?)?;
    d.set_item("centre_j", vectors(py, &rows.iter().map(|r| r.centre_j).collect::<Vec<_>>())?)?;
    d.set_item("point", vectors(py, &rows.iter().map(|r| r.point).collect::<Vec<_>>())?)?;
    d.set_item("normal", vectors(py, &rows.iter().map(|r| r.normal).collect::<Vec<_>>())?)?;
    d.set_item("force_normal", array(py, rows.iter().map(|r| r.force_normal).collect()))?;
    d.set_item("force_tangential", array(py, rows.iter().map(|r| r.force_tangential).collect()))?;
    d.set_item("sliding", array(py, rows.iter().map(|r| r.sliding).collect()))?;
    Ok(d)
}

fn control<'py>(py: Python<'py>, c: AxisControl) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match c {
        AxisControl::Velocity(v) => {
            d.set_item("mode", "velocity")?;
            d.set_item("velocity", v)?;
        }
        AxisControl::Force(f) => {
            d.set_item("mode", "force")?;
            d.set_item("force", f)?;
        }
    }
    Ok(d)
}

/// The walls: for `top` and `bottom`, `velocity` (m/s), `displacement` (m, since the cell was
/// built), `force` (N, contact forces on the wall's grains in the last step) as `[x, y]`, and
/// the control of each axis (`x`, `y`: `{"mode": "velocity", "velocity": v}` or
/// `{"mode": "force", "force": F}`, the applied force in N).
pub fn walls<'py>(py: Python<'py>, world: &World, walls: Walls) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, e) in [("top", walls.top), ("bottom", walls.bottom)] {
        let w = world.get::<Wall>(e).ok_or_else(|| PyValueError::new_err("the cell has lost a wall"))?;
        let one = PyDict::new(py);
        one.set_item("velocity", [w.velocity.x, w.velocity.y])?;
        one.set_item("displacement", [w.displacement.x, w.displacement.y])?;
        one.set_item("force", [w.force.x, w.force.y])?;
        one.set_item("x", control(py, w.x)?)?;
        one.set_item("y", control(py, w.y)?)?;
        d.set_item(name, one)?;
    }
    Ok(d)
}

/// The latest sample's series row (the columns of `series.csv`, with `step`), or an empty
/// dict before the first sample.
pub fn measurements<'py>(py: Python<'py>, world: &World) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some(row) = world.get_resource::<polydem::experiment::LatestRow>() {
        for (name, v) in row.names.iter().zip(&row.values) {
            d.set_item(name, *v)?;
        }
        d.set_item("step", row.step)?;
    }
    Ok(d)
}

/// The clock: `step` (steps completed), `time` (s), `dt` (s).
pub fn clock<'py>(py: Python<'py>, world: &World) -> PyResult<Bound<'py, PyDict>> {
    let c = world.resource::<Clock>();
    let d = PyDict::new(py);
    d.set_item("step", c.step)?;
    d.set_item("time", c.time)?;
    d.set_item("dt", c.dt)?;
    Ok(d)
}

/// The shear strain γ now, from the walls' x displacements (0 before shearing begins).
pub fn strain(world: &World, walls: Walls) -> f64 {
    match (world.get::<Wall>(walls.top), world.get::<Wall>(walls.bottom)) {
        (Some(top), Some(bottom)) => world.resource::<ShearGeometry>().strain(top, bottom),
        _ => 0.0,
    }
}

/// Drive `wall`'s x axis at `velocity` (m/s) from the next step.
pub fn set_wall_velocity(world: &mut World, walls: Walls, wall: &str, velocity: f64) -> PyResult<()> {
    if !velocity.is_finite() {
        return Err(PyValueError::new_err(format!("velocity = {velocity}: must be a finite number of m/s")));
    }
    let e = walls.named(wall)?;
    world.get_mut::<Wall>(e).expect("the cell's walls are walls").x = AxisControl::Velocity(velocity);
    Ok(())
}

/// The normal force F_n on the top wall, N.
pub fn normal_force(world: &World) -> f64 {
    world.resource::<ShearGeometry>().normal_force
}

/// Set the normal force F_n on the top wall (N, > 0) from the next step; the measurements'
/// F_s/F_n divide by it.
pub fn set_normal_force(world: &mut World, walls: Walls, force: f64) -> PyResult<()> {
    if !(force.is_finite() && force > 0.0) {
        return Err(PyValueError::new_err(format!("normal_force = {force}: must be a positive number of N")));
    }
    world.resource_mut::<ShearGeometry>().normal_force = force;
    let mut top = world.get_mut::<Wall>(walls.top).expect("the cell's walls are walls");
    if let AxisControl::Force(_) = top.y {
        top.y = AxisControl::Force(-force);
    }
    Ok(())
}

/// The interparticle friction coefficient μ (of the first material).
pub fn friction(world: &World) -> f64 {
    world.resource::<Materials>().0.first().map_or(0.0, |m| m.friction)
}

/// Set μ (≥ 0) of every material from the next step.
pub fn set_friction(world: &mut World, mu: f64) -> PyResult<()> {
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(PyValueError::new_err(format!("friction = {mu}: must be a number ≥ 0")));
    }
    for m in &mut world.resource_mut::<Materials>().0 {
        m.friction = mu;
    }
    Ok(())
}
