//! `<drawprism mask="...">` with 2N points: the bottom polygon (N points) then the top polygon
//! (N points, in the same order). Also the engine of `<drawbeach>`.
//!
//! Faces and `mask` (the faces NOT drawn, joined with `|`; `0` = none): 1 = bottom polygon,
//! 2 = top polygon, 3 + i = the side between points i, i+1 (and their top partners), the last
//! side closing the polygon. So on 06_Wavemaker's 5-point tank `1 | 2 | 6 | 7` drops the two end
//! walls (y = 0 and y = 2), the paddle wall (points 3–4) and the lid (points 4–0). Numbers beyond
//! the last face are ignored (09_WavesPiston masks face 7 of a 4-point prism).
//!
//! Rasterisation (reference data of GenCase v5.4):
//! * every drawn face selects the nodes within [`SURFACE_HALF_WIDTH`]·dp of it (see
//!   [`geom`]): one node layer for a face on a node plane, a band of about 1.2·dp
//!   for a sloping face;
//! * `full` mode with nothing masked also fills the interior (every node inside the prism); with
//!   any face masked the prism is open and only its drawn faces are selected (06_Wavemaker:
//!   the masked tank leaves the fluid drawn inside it untouched);
//! * `face`: the drawn faces only; `solid`: the nodes strictly inside (more than 1e-6·dp from
//!   every face); `wire`: the nodes within the half width of the prism's edges.
//!
//! A repeated point (a zero-length side, as in 09_WavesPiston) is allowed: that side degenerates
//! to a segment. The interior of a right or oblique prism (top = bottom + one vector) is tested
//! exactly by projecting along that vector; otherwise (a frustum-like solid with non-parallel
//! sides) by the winding number of its triangulated surface.
use super::geom::{
    self, Face, NodeSet, P3, SURFACE_HALF_WIDTH, TOL, cross, dot, for_each_near_face,
    for_each_near_segment, node_box, norm, point_in_polygon_2d, polygon_normal, scale, sub,
};
use crate::case::xml::Element;
use crate::error::{Error, Location, Result};
use crate::generator::draw::{DrawCtx, DrawMode};
use crate::generator::lattice::Lattice;
use crate::generator::shapes_out::ShapeGeom;

/// The transformed bottom and top polygons and the mask of a `<drawprism>`.
fn prism_input(el: &Element, ctx: &DrawCtx) -> Result<(Vec<P3>, Vec<P3>, Vec<u32>)> {
    let pts: Vec<P3> = el
        .children_named("point")
        .map(|p| ctx.eval.point(p))
        .collect::<Result<_>>()?;
    if pts.len() < 6 || !pts.len().is_multiple_of(2) {
        return Err(Error::case(
            &el.loc,
            format!(
                "<drawprism> needs an even number (at least 6) of <point>: the N points of the bottom polygon, then the N points of the top polygon; found {}",
                pts.len()
            ),
        ));
    }
    let n = pts.len() / 2;
    let mask = parse_mask(el)?;
    let (bottom, top) = pts.split_at(n);
    let bottom: Vec<P3> = bottom.iter().map(|&p| ctx.state.apply(p)).collect();
    let top: Vec<P3> = top.iter().map(|&p| ctx.state.apply(p)).collect();
    Ok((bottom, top, mask))
}

pub fn draw(el: &Element, ctx: &mut DrawCtx) -> Result<()> {
    let (bottom, top, mask) = prism_input(el, ctx)?;
    let n = bottom.len();
    // A closed prism (nothing masked) is filled in full mode; an open one is not.
    let last = 2 + n as u32;
    let closed = !mask.iter().any(|&m| m <= last);
    draw_prism(el, ctx, &bottom, &top, &mask, closed)
}

/// The surface of a prism for shape output: the faces the mask leaves, numbered as in the module
/// doc — the bottom polygon (reversed, so that a consistently wound prism faces outwards), the
/// top polygon and the side quads (`bottom[i], bottom[i+1], top[i+1], top[i]`), one polygon each.
pub fn prism_polygons(bottom: &[P3], top: &[P3], mask: &[u32]) -> Vec<Vec<P3>> {
    let n = bottom.len();
    let mut out = Vec::new();
    if !mask.contains(&1) {
        out.push(bottom.iter().rev().copied().collect());
    }
    if !mask.contains(&2) {
        out.push(top.to_vec());
    }
    for i in 0..n {
        if !mask.contains(&(3 + i as u32)) {
            let j = (i + 1) % n;
            out.push(vec![bottom[i], bottom[j], top[j], top[i]]);
        }
    }
    out
}

/// The surface of a `<drawprism>` for shape output (see [`prism_polygons`]).
pub fn surface(el: &Element, ctx: &DrawCtx) -> Result<ShapeGeom> {
    let (bottom, top, mask) = prism_input(el, ctx)?;
    Ok(ShapeGeom::Polygons(prism_polygons(&bottom, &top, &mask)))
}

/// Parses `mask="1 | 2 | 6"` (face numbers, see the module doc). An absent mask or `0` masks
/// nothing.
pub fn parse_mask(el: &Element) -> Result<Vec<u32>> {
    let Some(raw) = el.attr("mask") else {
        return Ok(Vec::new());
    };
    let mut v = Vec::new();
    for part in raw.split('|').map(str::trim) {
        if part.is_empty() {
            continue;
        }
        match part.parse::<u32>() {
            Ok(0) => {}
            Ok(k) => v.push(k),
            Err(_) => {
                return Err(Error::case(
                    &el.loc,
                    format!(
                        "attribute 'mask': expected face numbers joined with | (0 = none, 1 = bottom, 2 = top, 3… = sides), found '{raw}'"
                    ),
                ));
            }
        }
    }
    Ok(v)
}

/// The prism as faces: index 0 = bottom, 1 = top, 2 + i = side i (mask number = index + 1).
/// A non-planar side quad is split into two triangles (both carry the side's number).
fn prism_faces(bottom: &[P3], top: &[P3], dp: f64) -> Vec<(u32, Face)> {
    let n = bottom.len();
    let mut faces = vec![
        (1, Face::new(bottom.to_vec(), dp)),
        (2, Face::new(top.to_vec(), dp)),
    ];
    for i in 0..n {
        let j = (i + 1) % n;
        let quad = vec![bottom[i], bottom[j], top[j], top[i]];
        let num = 3 + i as u32;
        let planar = match polygon_normal(&quad, dp) {
            None => true,
            Some(nrm) => quad
                .iter()
                .all(|&p| dot(sub(p, quad[0]), nrm).abs() <= TOL * dp),
        };
        if planar {
            faces.push((num, Face::new(quad, dp)));
        } else {
            faces.push((num, Face::new(vec![bottom[i], bottom[j], top[j]], dp)));
            faces.push((num, Face::new(vec![bottom[i], top[j], top[i]], dp)));
        }
    }
    faces
}

/// Draws a prism given its transformed bottom and top polygons (shared with drawbeach);
/// `fill_full` says whether `full` mode also fills the interior.
pub fn draw_prism(
    el: &Element,
    ctx: &mut DrawCtx,
    bottom: &[P3],
    top: &[P3],
    mask: &[u32],
    fill_full: bool,
) -> Result<()> {
    if !ctx.state.draw_points {
        return Ok(());
    }
    let lat = ctx.grid.lat.clone();
    let faces = prism_faces(bottom, top, lat.dp);
    let drawn = |num: u32| !mask.contains(&num);
    let cell = ctx.state.cell;
    let mode = ctx.state.mode;
    match mode {
        DrawMode::Full | DrawMode::Face => {
            if mode == DrawMode::Full && fill_full {
                let set = interior(el, &lat, bottom, top, &faces, false)?;
                for ijk in set.iter() {
                    ctx.grid.set(ijk, cell);
                }
            }
            for (num, f) in &faces {
                if drawn(*num) {
                    for_each_near_face(&lat, f, SURFACE_HALF_WIDTH, |ijk| ctx.grid.set(ijk, cell));
                }
            }
        }
        DrawMode::Solid => {
            let set = interior(el, &lat, bottom, top, &faces, true)?;
            for ijk in set.iter() {
                ctx.grid.set(ijk, cell);
            }
        }
        DrawMode::Wire => {
            let n = bottom.len();
            for i in 0..n {
                let j = (i + 1) % n;
                for (a, b) in [
                    (bottom[i], bottom[j]),
                    (top[i], top[j]),
                    (bottom[i], top[i]),
                ] {
                    for_each_near_segment(&lat, a, b, SURFACE_HALF_WIDTH, |ijk| {
                        ctx.grid.set(ijk, cell)
                    });
                }
            }
        }
    }
    Ok(())
}

/// Nodes inside the prism. With `strict`, nodes within 1e-6·dp of a face are left out.
fn interior(
    el: &Element,
    lat: &Lattice,
    bottom: &[P3],
    top: &[P3],
    faces: &[(u32, Face)],
    strict: bool,
) -> Result<NodeSet> {
    let all: Vec<P3> = bottom.iter().chain(top).copied().collect();
    let (lo, hi) = geom::bbox(&all);
    let Some((blo, bhi)) = node_box(lat, lo, hi) else {
        return Ok(NodeSet::new([0; 3], [0; 3]));
    };
    let mut set = NodeSet::new(blo, bhi);
    let inside = inside_test(&el.loc, bottom, top, lat.dp)?;
    for i in blo[0]..=bhi[0] {
        for j in blo[1]..=bhi[1] {
            for k in blo[2]..=bhi[2] {
                let ijk = [i, j, k];
                if inside(lat.pos(ijk)) {
                    set.set(ijk, true);
                }
            }
        }
    }
    if strict {
        for (_, f) in faces {
            for_each_near_face(lat, f, 0.0, |ijk| set.set(ijk, false));
        }
    }
    Ok(set)
}

type InsideFn = Box<dyn Fn(P3) -> bool>;

/// Point-in-prism test. Points on the surface may go either way (the surface bands or the strict
/// filter decide them).
fn inside_test(loc: &Location, bottom: &[P3], top: &[P3], dp: f64) -> Result<InsideFn> {
    let n = bottom.len();
    let Some(nb) = polygon_normal(bottom, dp) else {
        return Err(Error::case(
            loc,
            "the bottom polygon of the prism has no area (its points are collinear)",
        ));
    };
    let shift = sub(top[0], bottom[0]);
    let parallel = (0..n).all(|i| norm(sub(sub(top[i], bottom[i]), shift)) <= TOL * dp);
    let h = dot(shift, nb);
    if parallel && h.abs() > TOL * dp {
        // Project along the extrusion vector onto the bottom plane.
        let face = Face::new(bottom.to_vec(), dp);
        let (o, u, v) = plane_axes(bottom[0], nb);
        let poly: Vec<[f64; 2]> = face
            .pts
            .iter()
            .map(|&p| [dot(sub(p, o), u), dot(sub(p, o), v)])
            .collect();
        return Ok(Box::new(move |p: P3| {
            let s = dot(sub(p, o), nb) / h;
            if !(-TOL..=1.0 + TOL).contains(&s) {
                return false;
            }
            let q = sub(sub(p, scale(shift, s)), o);
            point_in_polygon_2d([dot(q, u), dot(q, v)], &poly)
        }));
    }
    if polygon_normal(top, dp).is_none() {
        return Err(Error::case(
            loc,
            "the top polygon of the prism has no area (its points are collinear)",
        ));
    }
    // General solid: winding number of the closed triangulated surface (fans on the caps, two
    // triangles per side), oriented consistently.
    let mut tris: Vec<[P3; 3]> = Vec::new();
    for i in 1..n - 1 {
        tris.push([bottom[0], bottom[i + 1], bottom[i]]);
        tris.push([top[0], top[i], top[i + 1]]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        tris.push([bottom[i], bottom[j], top[j]]);
        tris.push([bottom[i], top[j], top[i]]);
    }
    Ok(Box::new(move |p: P3| {
        geom::winding_number(p, &tris).abs() > 0.5
    }))
}

/// An orthonormal frame (origin, u, v) of the plane through `o` with unit normal `n`.
fn plane_axes(o: P3, n: P3) -> (P3, P3, P3) {
    let t = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u0 = cross(n, t);
    let u = scale(u0, 1.0 / norm(u0));
    let v = cross(n, u);
    (o, u, v)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::case::expr::Eval;
    use crate::case::xml::Document;
    use crate::generator::draw::DrawState;
    use crate::generator::grid::{Cell, Grid};

    /// Parses one primitive element from XML text.
    pub(crate) fn element(xml: &str) -> Element {
        Document::parse(xml, "test.xml").unwrap().root
    }

    /// Runs a primitive on a fresh grid and returns the grid.
    pub(crate) fn run(
        f: fn(&Element, &mut DrawCtx) -> Result<()>,
        xml: &str,
        lat: Lattice,
        mode: DrawMode,
    ) -> Result<Grid> {
        let el = element(xml);
        let mut grid = Grid::new(lat);
        let state = DrawState {
            mode,
            cell: Cell::bound(0),
            ..DrawState::default()
        };
        let eval = Eval::default();
        let mut ctx = DrawCtx {
            grid: &mut grid,
            state: &state,
            eval: &eval,
            case_dir: std::path::Path::new("."),
            mdbc: false,
        };
        f(&el, &mut ctx)?;
        Ok(grid)
    }

    pub(crate) fn count(g: &Grid) -> usize {
        g.cells.iter().filter(|c| !c.is_void()).count()
    }

    pub(crate) fn lat(dp: f64, lo: [f64; 3], hi: [f64; 3]) -> Lattice {
        Lattice::new(dp, None, lo, hi, &Location::default()).unwrap()
    }

    const RIGHT_PRISM: &str = r#"<drawprism mask="0">
        <point x="0" y="0" z="0"/><point x="1" y="0" z="0"/><point x="0" y="1" z="0"/>
        <point x="0" y="0" z="0.5"/><point x="1" y="0" z="0.5"/><point x="0" y="1" z="0.5"/>
    </drawprism>"#;

    #[test]
    fn right_prism_full() {
        // Spec §13.5: 66 nodes per layer (i + j ≤ 10) × 6 layers.
        let l = lat(0.1, [-0.5; 3], [2.0; 3]);
        let g = run(draw, RIGHT_PRISM, l.clone(), DrawMode::Full).unwrap();
        assert_eq!(count(&g), 66 * 6);
        // Face mode: both triangles (66 each) + the three sides between them (4 layers):
        // legs 11 + 11 − 1 corner, hypotenuse 11 less its two ends → 30 per layer.
        let g = run(draw, RIGHT_PRISM, l.clone(), DrawMode::Face).unwrap();
        assert_eq!(count(&g), 2 * 66 + 4 * 30);
        // Solid: strictly inside: i, j ≥ 1, i + j ≤ 9 → 36 per layer, 4 layers.
        let g = run(draw, RIGHT_PRISM, l, DrawMode::Solid).unwrap();
        assert_eq!(count(&g), 36 * 4);
    }

    #[test]
    fn masked_prism_draws_only_its_faces() {
        // Mask the two triangles and the hypotenuse (side 1 → face 4): the two legs remain,
        // 6 layers of 11 + 11 − 1 nodes.
        let xml = RIGHT_PRISM.replace("mask=\"0\"", "mask=\"1|2|4\"");
        let l = lat(0.1, [-0.5; 3], [2.0; 3]);
        let g = run(draw, &xml, l, DrawMode::Full).unwrap();
        assert_eq!(count(&g), 21 * 6);
    }

    #[test]
    fn sloping_face_band() {
        // 2D (y = 0) slope rising 0.1 per unit: the side between (0,0) and (10,1) with dp 0.1
        // selects, per column, the nodes whose vertical offset is ≤ 0.6·dp·sqrt(1.01) ≈ 0.603.
        let xml = r#"<drawprism mask="1|2|4|5">
            <point x="0" y="-1" z="0"/><point x="10" y="-1" z="1"/><point x="0" y="-1" z="1"/>
            <point x="0" y="1" z="0"/><point x="10" y="1" z="1"/><point x="0" y="1" z="1"/>
        </drawprism>"#;
        let l = lat(0.1, [-1.0, 0.0, -1.0], [12.0, 0.0, 3.0]);
        let g = run(draw, xml, l.clone(), DrawMode::Full).unwrap();
        // Column m (x = m·dp): the line is at 0.1·m dp; with r = m mod 10 the nodes below and
        // above are r/10 and 1 − r/10 away: both are drawn for r = 4, 5, 6, so 101 + 30.
        assert_eq!(count(&g), 131);
    }

    #[test]
    fn wrong_number_of_points_is_an_error() {
        let xml = r#"<drawprism><point x="0" y="0" z="0"/><point x="1" y="0" z="0"/>
            <point x="0" y="1" z="0"/><point x="0" y="0" z="1"/><point x="1" y="0" z="1"/>
            </drawprism>"#;
        let e = run(draw, xml, lat(0.1, [0.0; 3], [1.0; 3]), DrawMode::Full).unwrap_err();
        assert!(e.to_string().contains("found 5"), "{e}");
        let bad = RIGHT_PRISM.replace("mask=\"0\"", "mask=\"top\"");
        let e = run(draw, &bad, lat(0.1, [0.0; 3], [1.0; 3]), DrawMode::Full).unwrap_err();
        assert!(e.to_string().contains("mask"), "{e}");
    }

    #[test]
    fn oblique_and_tapered_prisms() {
        // A square frustum (top smaller than bottom) uses the winding-number test: its interior
        // lies inside the bounding box of the bottom square.
        let xml = r#"<drawprism>
            <point x="0" y="0" z="0"/><point x="1" y="0" z="0"/><point x="1" y="1" z="0"/><point x="0" y="1" z="0"/>
            <point x="0.3" y="0.3" z="1"/><point x="0.7" y="0.3" z="1"/><point x="0.7" y="0.7" z="1"/><point x="0.3" y="0.7" z="1"/>
        </drawprism>"#;
        let l = lat(0.1, [-0.5; 3], [2.0; 3]);
        let g = run(draw, xml, l.clone(), DrawMode::Full).unwrap();
        let bottom_layer = g
            .cells
            .iter()
            .enumerate()
            .filter(|(i, c)| !c.is_void() && l.ijk(*i)[2] == 5)
            .count();
        assert_eq!(bottom_layer, 121);
        let top_layer = g
            .cells
            .iter()
            .enumerate()
            .filter(|(i, c)| !c.is_void() && l.ijk(*i)[2] == 15)
            .count();
        assert_eq!(top_layer, 25);
    }
}
