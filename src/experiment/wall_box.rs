//! A box of four rigid walls with named walls and a drive per pair (sides, ends): a
//! velocity, a force, or a stress servo ([`StressServo`]).
//!
//! Each wall is one long rectangle grain (thickness `t`, m), the only member of its
//! [`Wall`]. The side walls (left, right) move in x and are held in y, the ends (bottom,
//! top) move in y and are held in x. Each wall spans its side plus an overhang beyond both
//! corners (default `t`), so the walls overlap at the corners as long as no wall moves
//! outwards by more than the overhang, and no grain escapes; a box whose sides move out
//! (a dilating biaxial test) needs a longer overhang ([`WallBox::overhang`]). Walls never
//! interact with each other (the broad phase skips wall–wall pairs).
//!
//! ```no_run
//! use polydem::prelude::*;
//! use polydem::experiment::{Drive, WallBox};
//! let mut b = SimulationBuilder::new(SimParams::default());
//! // … grains inside [0, 0.05] × [0, 0.03] …
//! let walls = WallBox::around(DVec2::ZERO, DVec2::new(0.05, 0.03))
//!     .sides(Drive::Stress { sigma: 1.6e5, relax_speed: 0.5 })
//!     .ends(Drive::Velocity(0.01))
//!     .spawn(&mut b);
//! ```

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::geometry::rectangle;
use crate::prelude::*;

/// How a pair of walls is driven along its axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// Each wall moves inwards at this speed, m/s (negative: outwards).
    Velocity(f64),
    /// Each wall is free along its axis with this inward applied force, N.
    Force(f64),
    /// Each wall is a stress servo at `sigma` (N/m) with relaxation speed `relax_speed`
    /// (m/s) ([`StressServo`]).
    Stress {
        /// Target stress, N/m.
        sigma: f64,
        /// Relaxation speed, m/s.
        relax_speed: f64,
    },
}

/// Which pair of walls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallPair {
    /// Left and right (they move in x).
    Sides,
    /// Bottom and top (they move in y).
    Ends,
}

/// Inward unit normal of each wall: left, right, bottom, top.
pub const INWARD: [DVec2; 4] = [DVec2::X, DVec2::NEG_X, DVec2::Y, DVec2::NEG_Y];

/// The names of the walls, in the order of [`BoxWalls::walls`].
pub const WALL_NAMES: [&str; 4] = ["left", "right", "bottom", "top"];

/// The four walls of a box (a resource of its simulation).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct BoxWalls {
    /// Left wall entity.
    pub left: Entity,
    /// Right wall entity.
    pub right: Entity,
    /// Bottom wall entity.
    pub bottom: Entity,
    /// Top wall entity.
    pub top: Entity,
    /// Member rectangle grains: left, right, bottom, top.
    pub members: [Entity; 4],
    /// Wall thickness `t`, m.
    pub thickness: f64,
}

/// Faces, size and wall pressures of a box.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoxState {
    /// Inner face positions, m: left x, right x, bottom y, top y.
    pub faces: [f64; 4],
    /// Width `x_right − x_left` between the inner faces, m.
    pub width: f64,
    /// Height `y_top − y_bottom`, m.
    pub height: f64,
    /// Pressure of the grains on each wall (left, right, bottom, top), N/m: the contact
    /// force along the wall's outward normal over the side length.
    pub pressures: [f64; 4],
}

impl BoxState {
    /// Area between the inner faces, m².
    pub fn area(&self) -> f64 {
        self.width * self.height
    }

    /// Largest `|P_k / p − 1|` over the four walls for target `p` (N/m).
    pub fn worst_relative_error(&self, p: f64) -> f64 {
        self.pressures.iter().map(|q| (q / p - 1.0).abs()).fold(0.0, f64::max)
    }
}

/// Side length each wall pushes (left/right: the height; bottom/top: the width), m.
pub fn side_lengths(f: &[f64; 4]) -> [f64; 4] {
    let (w, h) = (f[1] - f[0], f[3] - f[2]);
    [h, h, w, w]
}

impl BoxWalls {
    /// The wall entities: left, right, bottom, top.
    pub fn walls(&self) -> [Entity; 4] {
        [self.left, self.right, self.bottom, self.top]
    }

    /// The inner faces from the members' centroids `pos(member)`: left x, right x, bottom y,
    /// top y (m).
    pub fn faces_with(&self, pos: impl Fn(Entity) -> DVec2) -> [f64; 4] {
        let h = 0.5 * self.thickness;
        let m = self.members;
        [pos(m[0]).x + h, pos(m[1]).x - h, pos(m[2]).y + h, pos(m[3]).y - h]
    }

    /// Faces, size and wall pressures now ([`Wall::force`] holds the members' contact forces).
    pub fn state(&self, world: &World) -> BoxState {
        let faces = self.faces_with(|e| world.get::<Position>(e).map_or(DVec2::ZERO, |p| p.0));
        let len = side_lengths(&faces);
        let mut pressures = [0.0; 4];
        for (k, w) in self.walls().into_iter().enumerate() {
            let f = world.get::<Wall>(w).map_or(DVec2::ZERO, |w| w.force);
            pressures[k] = -f.dot(INWARD[k]) / len[k];
        }
        BoxState { faces, width: faces[1] - faces[0], height: faces[3] - faces[2], pressures }
    }

    /// Drive the pair `pair` with `drive` from the next step on.
    pub fn drive(&self, world: &mut World, pair: WallPair, drive: Drive) {
        let ks = match pair {
            WallPair::Sides => [0, 1],
            WallPair::Ends => [2, 3],
        };
        for k in ks {
            let servo = self.servo(k, drive);
            let wall = self.walls()[k];
            let mut e = world.entity_mut(wall);
            match servo {
                Some(s) => {
                    e.insert(s);
                }
                None => {
                    e.remove::<StressServo>();
                }
            }
            let mut w = e.get_mut::<Wall>().expect("a box wall");
            let n = INWARD[k];
            let control = match drive {
                Drive::Velocity(v) => AxisControl::Velocity((n * v)[k / 2]),
                Drive::Force(f) => AxisControl::Force((n * f)[k / 2]),
                Drive::Stress { .. } => AxisControl::Force(0.0),
            };
            if k < 2 {
                w.x = control;
            } else {
                w.y = control;
            }
        }
    }

    /// The servo of wall `k` under `drive` (`None` unless a stress drive).
    fn servo(&self, k: usize, drive: Drive) -> Option<StressServo> {
        let Drive::Stress { sigma, relax_speed } = drive else { return None };
        // The side a wall pushes lies between the two walls of the other pair.
        let span = if k < 2 { [self.members[2], self.members[3]] } else { [self.members[0], self.members[1]] };
        let h = 0.5 * self.thickness;
        Some(StressServo { inward: INWARD[k], sigma, span, inset: [h, h], relax_speed, reference_speed: None })
    }
}

/// A box of four walls around a rectangle, to be spawned into a builder (see the module
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallBox {
    lo: DVec2,
    hi: DVec2,
    thickness: f64,
    overhang: Option<f64>,
    mass: f64,
    material: u16,
    smooth: bool,
    first_id: Option<u32>,
    sides: Drive,
    ends: Drive,
}

impl WallBox {
    /// Walls whose inner faces are the rectangle `[lo, hi]` (m); thickness a tenth of the
    /// smaller side, mass 0 (the member's own), material 0, all walls held at rest.
    pub fn around(lo: DVec2, hi: DVec2) -> Self {
        let t = 0.1 * (hi - lo).min_element();
        Self {
            lo,
            hi,
            thickness: t,
            overhang: None,
            mass: 0.0,
            material: 0,
            smooth: false,
            first_id: None,
            sides: Drive::Velocity(0.0),
            ends: Drive::Velocity(0.0),
        }
    }

    /// Wall thickness, m.
    pub fn thickness(mut self, t: f64) -> Self {
        self.thickness = t;
        self
    }

    /// How far each wall reaches beyond the corners of the box, m (default: the thickness).
    pub fn overhang(mut self, o: f64) -> Self {
        self.overhang = Some(o);
        self
    }

    /// Mass of each wall, kg (0: its member's).
    pub fn mass(mut self, m: f64) -> Self {
        self.mass = m;
        self
    }

    /// Material index of the walls.
    pub fn material(mut self, m: u16) -> Self {
        self.material = m;
        self
    }

    /// Walls without friction: their material is the wall material's with μ = 0, appended to
    /// the builder's materials (contacts mix friction geometrically, [`Material::combine`], so
    /// every grain–wall contact is frictionless: smooth platens).
    pub fn smooth(mut self) -> Self {
        self.smooth = true;
        self
    }

    /// Grain ids of the four members: `first .. first + 4` (default: the next free ids).
    pub fn first_id(mut self, first: u32) -> Self {
        self.first_id = Some(first);
        self
    }

    /// How the side walls (left, right) are driven.
    pub fn sides(mut self, d: Drive) -> Self {
        self.sides = d;
        self
    }

    /// How the ends (bottom, top) are driven.
    pub fn ends(mut self, d: Drive) -> Self {
        self.ends = d;
        self
    }

    /// Spawn the four walls (left, right, bottom, top) and insert [`BoxWalls`].
    pub fn spawn(self, b: &mut SimulationBuilder) -> BoxWalls {
        let (lo, hi, t) = (self.lo, self.hi, self.thickness);
        let o = self.overhang.unwrap_or(t);
        let size = hi - lo;
        let mid = 0.5 * (lo + hi);
        // (centre, width, height, moves in x?)
        let specs = [
            (DVec2::new(lo.x - 0.5 * t, mid.y), t, size.y + 2.0 * o, true),
            (DVec2::new(hi.x + 0.5 * t, mid.y), t, size.y + 2.0 * o, true),
            (DVec2::new(mid.x, lo.y - 0.5 * t), size.x + 2.0 * o, t, false),
            (DVec2::new(mid.x, hi.y + 0.5 * t), size.x + 2.0 * o, t, false),
        ];
        let mut material = self.material;
        if self.smooth {
            let mut all = b.world.resource::<Materials>().0.clone();
            all.push(Material { friction: 0.0, ..all.get(material as usize).copied().unwrap_or_default() });
            material = (all.len() - 1) as u16;
            b.materials(all);
        }
        let mut walls = [Entity::PLACEHOLDER; 4];
        let mut members = [Entity::PLACEHOLDER; 4];
        for (k, (c, w, h, moves_x)) in specs.into_iter().enumerate() {
            let mut spec = GrainSpec::new(rectangle(w, h).vertices).translated(c).with_material(material);
            spec.id = self.first_id.map(|f| f + k as u32);
            members[k] = b.spawn_grain(spec);
            let (x, y) = if moves_x {
                (AxisControl::Force(0.0), AxisControl::Velocity(0.0))
            } else {
                (AxisControl::Velocity(0.0), AxisControl::Force(0.0))
            };
            walls[k] = b.spawn_wall(Wall::new(x, y, self.mass), &[members[k]]);
        }
        let [left, right, bottom, top] = walls;
        let bw = BoxWalls { left, right, bottom, top, members, thickness: t };
        bw.drive(&mut b.world, WallPair::Sides, self.sides);
        bw.drive(&mut b.world, WallPair::Ends, self.ends);
        b.world.insert_resource(bw);
        bw
    }
}
