//! mDBC boundary normals (`<normals><norgeometry>`, format spec §3.8 `BoundNor`).
//!
//! For every boundary particle (array positions 0…CaseNbound−1) the normal is the vector from
//! the particle to the nearest point of the shapes of the geometry file (the polygons of a
//! `<shapeout>` of the same case, `_Actual` variant), among the shapes whose plane lies within
//! `distanceh·h` of the particle (GenCase's "maximum orthogonal distance"); zero when no shape is
//! that close. Stored as f32 (the f64 difference rounded once).
//!
//! [EXP] This rule reproduces GenCase's `BoundNor` of the official VRes dam break (both zones)
//! bit for bit: walls give (±d, 0, 0) / (0, 0, d), particles beyond a corner point at the
//! corner (length √2·d), particles above the open top of a wall point down to its edge. The
//! orientation of the shapes (`<setnormalinvert>`) does not enter: a particle behind a face
//! gets the same vector whichever way the face is oriented. Curved shapes and particles on the
//! fluid side of a face were not verified.
use super::shapes_out::ShapeFile;
use crate::case::normals::NormalsDef;
use crate::error::{Error, Result};

type P3 = [f64; 3];

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A planar polygon prepared for distance queries.
struct Poly {
    v: Vec<P3>,
    /// Unit normal (Newell's method).
    n: P3,
}

impl Poly {
    fn new(v: Vec<P3>) -> Option<Poly> {
        let mut n = [0.0; 3];
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            n[0] += (a[1] - b[1]) * (a[2] + b[2]);
            n[1] += (a[2] - b[2]) * (a[0] + b[0]);
            n[2] += (a[0] - b[0]) * (a[1] + b[1]);
        }
        let l = dot(n, n).sqrt();
        (l > 0.0).then(|| Poly {
            n: n.map(|c| c / l),
            v,
        })
    }

    /// Distance from p to the polygon's plane.
    fn plane_distance(&self, p: P3) -> f64 {
        dot(sub(p, self.v[0]), self.n).abs()
    }

    /// Nearest point of the (convex) polygon to p.
    fn nearest(&self, p: P3) -> P3 {
        let d = dot(sub(p, self.v[0]), self.n);
        let q = [0, 1, 2].map(|a| {
            if self.n[a] == 0.0 {
                p[a]
            } else {
                p[a] - d * self.n[a]
            }
        });
        let m = self.v.len();
        let inside = (0..m).all(|i| {
            let (a, b) = (self.v[i], self.v[(i + 1) % m]);
            dot(cross(sub(b, a), sub(q, a)), self.n) >= 0.0
        });
        if inside {
            return q;
        }
        let mut best = q;
        let mut bd = f64::INFINITY;
        for i in 0..m {
            let (a, b) = (self.v[i], self.v[(i + 1) % m]);
            let e = sub(b, a);
            let ee = dot(e, e);
            let t = if ee > 0.0 {
                (dot(sub(p, a), e) / ee).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let c = [0, 1, 2].map(|k| if e[k] == 0.0 { a[k] } else { a[k] + t * e[k] });
            let dd = dot(sub(p, c), sub(p, c));
            if dd < bd {
                bd = dd;
                best = c;
            }
        }
        best
    }
}

/// The shape file `<geometryfile>` names: `[CaseName]_<name>_Actual.vtk` written by a
/// `<shapeout file="name">` of this case.
pub fn find_geometry<'a>(def: &NormalsDef, files: &'a [ShapeFile]) -> Result<&'a ShapeFile> {
    let want = def.geometryfile.trim();
    let suffix = want.strip_prefix("[CaseName]").ok_or_else(|| {
        Error::case(
            &def.loc,
            format!(
                "<geometryfile file=\"{want}\">: surge computes normals only from a <shapeout> of this case, named [CaseName]_<name>_Actual.vtk (or _Dp.vtk)"
            ),
        )
    })?;
    files.iter().find(|f| f.suffix() == suffix).ok_or_else(|| {
        Error::case(
            &def.loc,
            format!(
                "<geometryfile file=\"{want}\">: no <shapeout> of this case writes [CaseName]{suffix} (made: {})",
                files
                    .iter()
                    .map(|f| format!("[CaseName]{}", f.suffix()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })
}

/// Distance from `p` to the nearest point of the shapes (infinite without shapes).
pub fn surface_distance(shapes: &ShapeFile, p: P3) -> f64 {
    shapes
        .polys
        .iter()
        .filter_map(|ids| Poly::new(ids.iter().map(|&i| shapes.points[i as usize]).collect()))
        .map(|poly| {
            let d = sub(poly.nearest(p), p);
            dot(d, d).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Normals of the boundary particles `bound` (see the module comment).
pub fn compute(shapes: &ShapeFile, bound: &[P3], maxdist: f64) -> Vec<[f32; 3]> {
    compute_each(shapes, bound, |_| maxdist)
}

/// [`compute`] with the maximum orthogonal distance `maxdist(i)` of each particle: distanceh
/// times its own h, where h varies (the variable-resolution generation, src/vr/generate.rs).
pub fn compute_each(
    shapes: &ShapeFile,
    bound: &[P3],
    maxdist: impl Fn(usize) -> f64,
) -> Vec<[f32; 3]> {
    let polys: Vec<Poly> = shapes
        .polys
        .iter()
        .filter_map(|ids| Poly::new(ids.iter().map(|&i| shapes.points[i as usize]).collect()))
        .collect();
    bound
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let maxdist = maxdist(i);
            let mut best: Option<(f64, P3)> = None;
            for poly in &polys {
                if poly.plane_distance(p) > maxdist {
                    continue;
                }
                let q = poly.nearest(p);
                let d = sub(q, p);
                let dd = dot(d, d);
                if best.is_none_or(|(b, _)| dd < b) {
                    best = Some((dd, d));
                }
            }
            best.map(|(_, d)| d.map(|c| c as f32)).unwrap_or([0.0; 3])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(v: [P3; 4]) -> Poly {
        Poly::new(v.to_vec()).unwrap()
    }

    #[test]
    fn nearest_point_on_a_face_its_edge_and_corner() {
        // The bottom face z = 0 of a tank 0 ≤ x ≤ 4 (y from −1 to 1).
        let f = quad([
            [0.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
            [4.0, 1.0, 0.0],
            [4.0, -1.0, 0.0],
        ]);
        assert_eq!(f.nearest([1.0, 0.0, -0.02]), [1.0, 0.0, 0.0]);
        assert_eq!(f.nearest([-0.03, 0.0, -0.02]), [0.0, 0.0, 0.0]);
        assert_eq!(f.nearest([5.0, 0.0, 0.5]), [4.0, 0.0, 0.0]);
        assert_eq!(f.plane_distance([1.0, 0.0, -0.02]), 0.02);
    }
}
