//! Spatial algebra in the compact form the algorithms need: motion and force vectors as pairs
//! of 3-vectors, rigid transforms as (rotation, translation), rigid-body inertia as
//! (mass, first moment, rotational inertia about the frame origin).

use nalgebra::{Matrix3, Vector3};

/// A 3-vector (m, m/s, N, …).
pub type Vec3 = Vector3<f64>;
/// A 3 × 3 matrix.
pub type Mat3 = Matrix3<f64>;

/// `[v]×`, the cross-product matrix.
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation about x by an angle with cosine `c` and sine `s`.
pub fn rot_x(c: f64, s: f64) -> Mat3 {
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about z by an angle with cosine `c` and sine `s`.
pub fn rot_z(c: f64, s: f64) -> Mat3 {
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// A spatial motion vector at a frame origin: angular velocity `w`, linear velocity `v` of
/// the body point at the origin (or their accelerations).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Angular part (rad/s or rad/s²).
    pub w: Vec3,
    /// Linear part (m/s or m/s²).
    pub v: Vec3,
}

/// A spatial force at a frame origin: moment `n`, force `f`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Moment about the origin (N·m).
    pub n: Vec3,
    /// Force (N).
    pub f: Vec3,
}

impl Motion {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::default()
    }

    /// `self + k · other`.
    #[inline(always)]
    pub fn add_scaled(&self, other: &Motion, k: f64) -> Motion {
        Motion { w: self.w + other.w * k, v: self.v + other.v * k }
    }

    /// Motion cross product `self × m`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion { w: self.w.cross(&m.w), v: self.w.cross(&m.v) + self.v.cross(&m.w) }
    }

    /// Force cross product `self ×* f`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { n: self.w.cross(&f.n) + self.v.cross(&f.f), f: self.w.cross(&f.f) }
    }
}

impl Force {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::default()
    }
}

impl core::ops::Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }
}

impl core::ops::Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force { n: self.n + o.n, f: self.f + o.f }
    }
}

impl core::ops::AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

impl core::ops::Sub for Force {
    type Output = Force;
    #[inline(always)]
    fn sub(self, o: Force) -> Force {
        Force { n: self.n - o.n, f: self.f - o.f }
    }
}

/// The pose of a child frame in its parent: axes `e` (columns, in parent coordinates) and
/// origin `r` (parent coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation: child axes in parent coordinates.
    pub e: Mat3,
    /// Child origin in parent coordinates (m).
    pub r: Vec3,
}

impl Default for Transform {
    #[inline(always)]
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity.
    #[inline(always)]
    pub fn identity() -> Self {
        Self { e: Mat3::identity(), r: Vec3::zeros() }
    }

    /// `self · other` (other's pose expressed through self).
    #[inline(always)]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform { e: self.e * other.e, r: self.r + self.e * other.r }
    }

    /// The inverse transform.
    #[inline(always)]
    pub fn inverse(&self) -> Transform {
        let et = self.e.transpose();
        Transform { e: et, r: -(et * self.r) }
    }

    /// A point given in child coordinates, in parent coordinates.
    #[inline(always)]
    pub fn point(&self, p: &Vec3) -> Vec3 {
        self.e * p + self.r
    }

    /// Motion in parent coordinates → child coordinates.
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        let et = self.e.transpose();
        Motion { w: et * m.w, v: et * (m.v + m.w.cross(&self.r)) }
    }

    /// Force in child coordinates → parent coordinates.
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let fp = self.e * f.f;
        Force { n: self.e * f.n + self.r.cross(&fp), f: fp }
    }

    /// As a row-major 4 × 4 homogeneous matrix.
    #[inline(always)]
    pub fn to_homogeneous(&self) -> [[f64; 4]; 4] {
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().take(3).enumerate() {
            for (j, x) in row.iter_mut().take(3).enumerate() {
                *x = self.e[(i, j)];
            }
            row[3] = self.r[i];
        }
        m[3][3] = 1.0;
        m
    }
}

/// Rigid-body inertia about a frame origin: mass `m` (kg), first moment `h = m c` (kg·m), and
/// rotational inertia about the origin `io` (kg·m²). Additive, and well defined for massless
/// bodies with rotational inertia.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inertia {
    /// Mass (kg).
    pub m: f64,
    /// First moment of mass `m c` (kg·m).
    pub h: Vec3,
    /// Rotational inertia about the frame origin (kg·m²).
    pub io: Mat3,
}

impl Inertia {
    /// From mass, centre of mass `c` and inertia `i_com` about the centre of mass.
    #[inline(always)]
    pub fn from_com(m: f64, c: &Vec3, i_com: &Mat3) -> Self {
        let parallel = (Mat3::identity() * c.norm_squared() - c * c.transpose()) * m;
        Self { m, h: c * m, io: i_com + parallel }
    }

    /// Centre of mass (undefined for a massless body: returns the origin).
    #[inline(always)]
    pub fn com(&self) -> Vec3 {
        if self.m > 0.0 { self.h / self.m } else { Vec3::zeros() }
    }

    /// Rotational inertia about the centre of mass.
    #[inline(always)]
    pub fn inertia_about_com(&self) -> Mat3 {
        if self.m > 0.0 {
            let c = self.com();
            self.io - (Mat3::identity() * c.norm_squared() - c * c.transpose()) * self.m
        } else {
            self.io
        }
    }

    /// Momentum `I · (w, v)`: angular `io w + h × v`, linear `m v + w × h`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force { n: self.io * m.w + self.h.cross(&m.v), f: m.v * self.m + m.w.cross(&self.h) }
    }

    /// This inertia (given in child coordinates) expressed in parent coordinates.
    #[inline(always)]
    pub fn to_parent(&self, x: &Transform) -> Inertia {
        let eh = x.e * self.h;
        let r = x.r;
        let rot = x.e * self.io * x.e.transpose();
        let diag = 2.0 * eh.dot(&r) + self.m * r.norm_squared();
        let outer = eh * r.transpose() + r * eh.transpose() + r * r.transpose() * self.m;
        Inertia { m: self.m, h: eh + r * self.m, io: rot + Mat3::identity() * diag - outer }
    }
}

impl core::ops::Add for Inertia {
    type Output = Inertia;
    #[inline(always)]
    fn add(self, o: Inertia) -> Inertia {
        Inertia { m: self.m + o.m, h: self.h + o.h, io: self.io + o.io }
    }
}

impl core::ops::AddAssign for Inertia {
    #[inline(always)]
    fn add_assign(&mut self, o: Inertia) {
        self.m += o.m;
        self.h += o.h;
        self.io += o.io;
    }
}
