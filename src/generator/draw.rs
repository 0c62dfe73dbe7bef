//! The drawing state of GenCase's command list: current mk, draw mode, active flags and the
//! transformation matrix applied to the points of later shapes (`move`, `scale`, `rotate`,
//! `matrixreset`).
use super::grid::{Cell, Grid};
use crate::case::expr::Eval;
use nalgebra::{Matrix4, Vector3, Vector4};
use std::path::Path;

/// `<setdrawmode mode>` (spec §13.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawMode {
    /// Surface and interior nodes (what the examples use).
    Full,
    /// Surface nodes only.
    Face,
    /// Nodes strictly inside the shape (GenCase's default when no setdrawmode is given).
    Solid,
    /// Edge nodes only.
    Wire,
}

#[derive(Debug, Clone)]
pub struct DrawState {
    pub mode: DrawMode,
    /// What drawing writes: void, a fluid mk or a boundary mk.
    pub cell: Cell,
    /// `<setactive drawpoints>`: when false, shapes create no particles.
    pub draw_points: bool,
    /// Transformation applied to shape points (column vectors, homogeneous coordinates).
    pub matrix: Matrix4<f64>,
}

impl Default for DrawState {
    fn default() -> Self {
        DrawState {
            mode: DrawMode::Solid,
            cell: Cell::VOID,
            draw_points: true,
            matrix: Matrix4::identity(),
        }
    }
}

impl DrawState {
    /// Applies the current transformation to a point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let v = self.matrix * Vector4::new(p[0], p[1], p[2], 1.0);
        [v[0], v[1], v[2]]
    }

    /// `true` when the matrix is the identity (most cases).
    pub fn is_identity(&self) -> bool {
        self.matrix == Matrix4::identity()
    }

    /// Scale and translation when the matrix maps axis-aligned boxes to axis-aligned boxes
    /// (no rotation or shear), `None` otherwise.
    pub fn axis_aligned(&self) -> Option<([f64; 3], [f64; 3])> {
        let m = &self.matrix;
        for r in 0..3 {
            for c in 0..3 {
                if r != c && m[(r, c)] != 0.0 {
                    return None;
                }
            }
        }
        if m[(3, 0)] != 0.0 || m[(3, 1)] != 0.0 || m[(3, 2)] != 0.0 || m[(3, 3)] != 1.0 {
            return None;
        }
        Some((
            [m[(0, 0)], m[(1, 1)], m[(2, 2)]],
            [m[(0, 3)], m[(1, 3)], m[(2, 3)]],
        ))
    }

    /// `<move x y z>`: later shapes are translated (composed after the existing transform's
    /// own frame, as a matrix stack would: M = M · T).
    pub fn translate(&mut self, d: [f64; 3]) {
        self.matrix *= Matrix4::new_translation(&Vector3::new(d[0], d[1], d[2]));
    }

    /// `<scale x y z>`.
    pub fn scale(&mut self, s: [f64; 3]) {
        self.matrix *= Matrix4::new_nonuniform_scaling(&Vector3::new(s[0], s[1], s[2]));
    }

    /// `<rotate ang x y z>`: rotation by `ang` degrees about the axis (x,y,z) through the origin.
    pub fn rotate(&mut self, ang_deg: f64, axis: [f64; 3]) {
        let ax = nalgebra::Unit::new_normalize(Vector3::new(axis[0], axis[1], axis[2]));
        let r = nalgebra::Rotation3::from_axis_angle(&ax, ang_deg.to_radians());
        self.matrix *= r.to_homogeneous();
    }
}

/// Everything a drawing primitive needs.
pub struct DrawCtx<'a> {
    pub grid: &'a mut Grid,
    pub state: &'a DrawState,
    pub eval: &'a Eval,
    /// Folder of the case definition (data files such as STL are relative to it).
    pub case_dir: &'a Path,
    /// The case has mDBC walls (`Boundary=2`): the variable-resolution generation then starts
    /// the wall layers of the refined levels on the surface (shapes/boxes.rs `layer_offsets`).
    pub mdbc: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_compose() {
        let mut s = DrawState::default();
        assert!(s.is_identity());
        s.translate([4.0, 0.0, 0.0]);
        assert_eq!(s.apply([1.0, 2.0, 3.0]), [5.0, 2.0, 3.0]);
        assert_eq!(s.axis_aligned(), Some(([1.0; 3], [4.0, 0.0, 0.0])));
        s.scale([2.0, 2.0, 2.0]);
        assert_eq!(s.apply([1.0, 1.0, 1.0]), [6.0, 2.0, 2.0]);
        s.rotate(90.0, [0.0, 0.0, 1.0]);
        assert!(s.axis_aligned().is_none());
        let p = s.apply([1.0, 0.0, 0.0]);
        assert!((p[0] - 4.0).abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12);
    }
}
