//! The rapier side of the contact path, and every conversion between gearflex's
//! numbers and rapier's types (this file only).
//!
//! Each rotating member is a rapier rigid body (f64) with translations and the x/y
//! rotations locked: a frictionless revolute joint to ground about its own z axis,
//! exact by construction (no joint drift). Shafts between coaxial members are rapier
//! revolute impulse joints whose motor, `motor_position(0, k, c)` in the force-based
//! model, is an implicit torsion spring of stiffness k [N m/rad] and damping c
//! [N m s/rad]. Bodies carry no colliders: the tooth forces are computed by gearflex
//! from parry queries ([`super::gear_solid`]) and applied as torques
//! (`add_torque`), because rapier's own contact is a velocity-level constraint that
//! cannot follow the IMPACT force law. A speed drive is a kinematic
//! (velocity-based) body. One solver substep per step (see [`World::new`]).

use rapier3d_f64::prelude::*;

/// The rapier world of a torsional chain.
pub struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad: DefaultBroadPhase,
    narrow: NarrowPhase,
    ccd: CCDSolver,
    params: IntegrationParameters,
    handles: Vec<RigidBodyHandle>,
    last_angle: Vec<f64>,
    angle: Vec<f64>,
}

/// A rotating member to create.
pub struct Member {
    /// Polar inertia [kg m^2].
    pub inertia_kg_m2: f64,
    /// Axis position in the xy plane and axial position [m].
    pub position_m: [f64; 3],
    /// Driven at a prescribed speed (kinematic body) instead of by torques.
    pub kinematic: bool,
}

impl World {
    /// Build the world: members, and torsion springs `(member a, member b, k [N m/rad],
    /// c [N m s/rad])` between coaxial members; time step `dt_s` [s].
    pub fn new(members: &[Member], springs: &[(usize, usize, f64, f64)], dt_s: f64) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut handles = Vec::new();
        for m in members {
            let builder = if m.kinematic {
                RigidBodyBuilder::kinematic_velocity_based()
            } else {
                RigidBodyBuilder::dynamic()
            };
            let j = m.inertia_kg_m2;
            let rb = builder
                .translation(vector![m.position_m[0], m.position_m[1], m.position_m[2]])
                .locked_axes(
                    LockedAxes::TRANSLATION_LOCKED
                        | LockedAxes::ROTATION_LOCKED_X
                        | LockedAxes::ROTATION_LOCKED_Y,
                )
                .additional_mass_properties(MassProperties::new(
                    point![0.0, 0.0, 0.0],
                    1.0,
                    vector![j, j, j],
                ))
                .gyroscopic_forces_enabled(false)
                .can_sleep(false)
                .build();
            handles.push(bodies.insert(rb));
        }
        let mut joints = ImpulseJointSet::new();
        for &(a, b, k, c) in springs {
            let pa = members[a].position_m;
            let pb = members[b].position_m;
            let joint = RevoluteJointBuilder::new(Vector::z_axis())
                .local_anchor1(point![0.0, 0.0, 0.0])
                .local_anchor2(point![pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]])
                .motor_model(MotorModel::ForceBased)
                .motor_position(0.0, k, c)
                .build();
            joints.insert(handles[a], handles[b], joint, true);
        }
        // one solver substep: rapier spreads a step over `num_solver_iterations`
        // substeps with the user torques held, which moves a body by
        // dt v + (1/2 + 1/(2n)) dt^2 a; for the explicit tooth and shaft torques that
        // map grows the energy of an oscillator by (1/2 - 1/(2n)) (omega dt)^2 per step
        // (n = 4: unstable within a few thousand steps at omega dt = 0.15). With one
        // substep it is the symplectic Euler rule, x += dt v_{n+1}, which conserves
        // a modified energy.
        let params = IntegrationParameters {
            dt: dt_s,
            num_solver_iterations: 1,
            ..IntegrationParameters::default()
        };
        let n = members.len();
        World {
            bodies,
            colliders: ColliderSet::new(),
            joints,
            multibody: MultibodyJointSet::new(),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad: DefaultBroadPhase::new(),
            narrow: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            params,
            handles,
            last_angle: vec![0.0; n],
            angle: vec![0.0; n],
        }
    }

    /// Angular velocity of member `i` about z [rad/s].
    pub fn speed_rad_s(&self, i: usize) -> f64 {
        self.bodies[self.handles[i]].angvel().z
    }

    /// Unwrapped angle of member `i` [rad] (accumulated over the steps).
    pub fn angle_rad(&self, i: usize) -> f64 {
        self.angle[i]
    }

    /// Set the speed of a kinematic member [rad/s].
    pub fn set_speed(&mut self, i: usize, w_rad_s: f64) {
        self.bodies[self.handles[i]].set_angvel(vector![0.0, 0.0, w_rad_s], true);
    }

    /// Apply the torques [N m] about z for the next step (replacing the last ones).
    pub fn set_torques(&mut self, torques_nm: &[f64]) {
        for (h, &t) in self.handles.iter().zip(torques_nm) {
            let b = &mut self.bodies[*h];
            b.reset_torques(false);
            if t != 0.0 {
                b.add_torque(vector![0.0, 0.0, t], true);
            }
        }
    }

    /// Advance one step and update the unwrapped angles.
    pub fn step(&mut self) {
        self.pipeline.step(
            &vector![0.0, 0.0, 0.0],
            &self.params,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody,
            &mut self.ccd,
            &(),
            &(),
        );
        for (i, h) in self.handles.iter().enumerate() {
            let r = self.bodies[*h].rotation();
            let a = r.scaled_axis().z;
            let mut d = a - self.last_angle[i];
            d = (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            self.angle[i] += d;
            self.last_angle[i] = a;
        }
    }
}
