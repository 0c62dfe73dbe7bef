//! Rigid transforms of a moving object (formulation spec §10.3): a rotation matrix plus a
//! translation, in f64. A pose made only of translations keeps `rotates == false`, so the
//! particles of such an object are moved by a pure displacement Δx ("linear" motion), as
//! DualSPHysics does; any rotation makes it a matrix motion.

/// x' = r·x + t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Xform {
    pub r: [[f64; 3]; 3],
    pub t: [f64; 3],
    /// False when `r` is exactly the identity (pure translation).
    pub rotates: bool,
}

impl Default for Xform {
    fn default() -> Self {
        Xform::IDENTITY
    }
}

const I3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

impl Xform {
    pub const IDENTITY: Xform = Xform {
        r: I3,
        t: [0.0; 3],
        rotates: false,
    };

    pub fn translation(t: [f64; 3]) -> Xform {
        Xform {
            r: I3,
            t,
            rotates: false,
        }
    }

    /// Rotation by `angle` (radians) about the axis through `p1` and `p2`, right-handed about
    /// the direction p1→p2 (spec §10.2, Rodrigues' formula). A zero angle gives the identity.
    pub fn rotation(p1: [f64; 3], p2: [f64; 3], angle: f64) -> Xform {
        if angle == 0.0 {
            return Xform::IDENTITY;
        }
        let d = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let u = [d[0] / n, d[1] / n, d[2] / n];
        let (s, c) = angle.sin_cos();
        let k = 1.0 - c;
        let r = [
            [
                c + u[0] * u[0] * k,
                u[0] * u[1] * k - u[2] * s,
                u[0] * u[2] * k + u[1] * s,
            ],
            [
                u[1] * u[0] * k + u[2] * s,
                c + u[1] * u[1] * k,
                u[1] * u[2] * k - u[0] * s,
            ],
            [
                u[2] * u[0] * k - u[1] * s,
                u[2] * u[1] * k + u[0] * s,
                c + u[2] * u[2] * k,
            ],
        ];
        // x' = p1 + R (x − p1)  ⇒  t = p1 − R p1.
        let rp = mat_vec(&r, p1);
        Xform {
            r,
            t: [p1[0] - rp[0], p1[1] - rp[1], p1[2] - rp[2]],
            rotates: true,
        }
    }

    #[inline]
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        if !self.rotates {
            return [x[0] + self.t[0], x[1] + self.t[1], x[2] + self.t[2]];
        }
        let y = mat_vec(&self.r, x);
        [y[0] + self.t[0], y[1] + self.t[1], y[2] + self.t[2]]
    }

    /// The rotation alone applied to a vector (a direction, e.g. a boundary normal).
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        if !self.rotates {
            return v;
        }
        mat_vec(&self.r, v)
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn then_after(&self, other: &Xform) -> Xform {
        if !self.rotates && !other.rotates {
            return Xform::translation([
                self.t[0] + other.t[0],
                self.t[1] + other.t[1],
                self.t[2] + other.t[2],
            ]);
        }
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (0..3).map(|k| self.r[i][k] * other.r[k][j]).sum();
            }
        }
        let rt = mat_vec(&self.r, other.t);
        Xform {
            r,
            t: [rt[0] + self.t[0], rt[1] + self.t[1], rt[2] + self.t[2]],
            rotates: true,
        }
    }

    /// The inverse transform (r is orthonormal).
    pub fn inverse(&self) -> Xform {
        if !self.rotates {
            return Xform::translation([-self.t[0], -self.t[1], -self.t[2]]);
        }
        let mut rt = [[0.0; 3]; 3];
        for (i, row) in rt.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = self.r[j][i];
            }
        }
        let t = mat_vec(&rt, self.t);
        Xform {
            r: rt,
            t: [-t[0], -t[1], -t[2]],
            rotates: true,
        }
    }
}

#[inline]
fn mat_vec(r: &[[f64; 3]; 3], x: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * x[0] + r[0][1] * x[1] + r[0][2] * x[2],
        r[1][0] * x[0] + r[1][1] * x[1] + r[1][2] * x[2],
        r[2][0] * x[0] + r[2][1] * x[1] + r[2][2] * x[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_right_handed_about_p1_to_p2() {
        // A quarter turn about +z through (1,0,0) takes (2,0,0) to (1,1,0).
        let m = Xform::rotation(
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            std::f64::consts::FRAC_PI_2,
        );
        let y = m.apply([2.0, 0.0, 0.0]);
        assert!((y[0] - 1.0).abs() < 1e-15 && (y[1] - 1.0).abs() < 1e-15 && y[2].abs() < 1e-15);
        let back = m.inverse().apply(y);
        assert!((back[0] - 2.0).abs() < 1e-15 && back[1].abs() < 1e-15);
        let twice = m.then_after(&m).apply([2.0, 0.0, 0.0]);
        assert!((twice[0] - 0.0).abs() < 1e-15 && twice[1].abs() < 1e-15);
    }
}
