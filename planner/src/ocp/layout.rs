//! Where each quantity lives in the OCP state `x` and input `u`.
//!
//! `x = (h̄, q_b, q_j, q_o, v_o)` with `h̄ = [v_com; L/m]` (6, world axes, `L` about the CoM), base pose
//! `q_b = (p, e)` (position, ZYX Euler yaw-pitch-roll), joint positions `q_j` (model order),
//! then, when the model carries an object, its coordinates `q_o` and velocities `v_o` (`n_o` each).
//! `u = (w_1 … w_ne, v_j)`: one contact wrench per end effector in world axes — 3 entries
//! (force) for a point contact, 6 (force, torque) for a wrench contact — then joint velocities.
//!
//! Invariant: the layout is fixed by the end-effector list and the joint count; every term,
//! the dynamics and the solver index `x` and `u` only through it.

/// The contact an end effector can make, which sets its wrench dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactKind {
    /// A point contact (foot): a 3-D force, no torque.
    Point,
    /// A surface or grasp contact (gripper): a 3-D force and a 3-D torque.
    Wrench,
}

impl ContactKind {
    /// Number of input entries the wrench takes.
    pub fn dim(self) -> usize {
        match self {
            ContactKind::Point => 3,
            ContactKind::Wrench => 6,
        }
    }
}

/// Index arithmetic for `x` and `u`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of actuated joints.
    pub nj: usize,
    /// Contact kind of each end effector, in input order.
    pub contacts: Vec<ContactKind>,
    /// Number of object coordinates `n_o` (0 without an object).
    pub no: usize,
    offsets: Vec<usize>,
    n_wrench: usize,
}

impl Layout {
    /// Offset of `h̄_lin = v_com` in `x`.
    pub const H_LIN: usize = 0;
    /// Offset of `h̄_ang = L/m` in `x`.
    pub const H_ANG: usize = 3;
    /// Offset of the base position in `x`.
    pub const BASE_POS: usize = 6;
    /// Offset of the base ZYX Euler angles (yaw, pitch, roll) in `x`.
    pub const BASE_EULER: usize = 9;
    /// Offset of the joint positions in `x`; also the offset of the configuration block
    /// `q_e = (p, e, q_j)` minus 6.
    pub const JOINTS: usize = 12;

    /// A layout for `nj` joints and the given end effectors, without an object.
    pub fn new(nj: usize, contacts: Vec<ContactKind>) -> Self {
        Self::with_object(nj, contacts, 0)
    }

    /// A layout for `nj` joints, the given end effectors and an object of `no` coordinates.
    pub fn with_object(nj: usize, contacts: Vec<ContactKind>, no: usize) -> Self {
        let mut offsets = Vec::with_capacity(contacts.len());
        let mut off = 0;
        for c in &contacts {
            offsets.push(off);
            off += c.dim();
        }
        Layout {
            nj,
            contacts,
            no,
            offsets,
            n_wrench: off,
        }
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        Self::JOINTS + self.nj + 2 * self.no
    }

    /// Offset of the object coordinates `q_o` in `x`.
    pub fn object_q(&self) -> usize {
        Self::JOINTS + self.nj
    }

    /// Offset of the object velocities `v_o` in `x`.
    pub fn object_v(&self) -> usize {
        Self::JOINTS + self.nj + self.no
    }

    /// Input dimension.
    pub fn nu(&self) -> usize {
        self.n_wrench + self.nj
    }

    /// Number of end effectors.
    pub fn n_ee(&self) -> usize {
        self.contacts.len()
    }

    /// Offset of end effector `e`'s wrench in `u` (force first, then torque for wrench contacts).
    pub fn wrench(&self, e: usize) -> usize {
        self.offsets[e]
    }

    /// Total wrench entries (the offset of `v_j` in `u`).
    pub fn joint_velocities(&self) -> usize {
        self.n_wrench
    }

    /// Offset of the configuration block `q_e = (p, e, q_j)` in `x` (its length is `6 + nj`).
    pub fn configuration(&self) -> usize {
        Self::BASE_POS
    }
}
