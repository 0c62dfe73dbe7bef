//! `<drawbox>`: an axis-aligned box, `<boxfill>` = `solid` or a `|` list of faces
//! (`bottom` z-min, `top` z-max, `left` x-min, `right` x-max, `front` y-min, `back` y-max, `all`).
//!
//! Rasterisation (spec §13.4): in `full` mode faces snap to the nearest node and are inclusive,
//! so the node range per axis is `[round((p − x0)/dp), round((p + size − x0)/dp)]`. A face fill of
//! a box that is degenerate along some axis (e.g. a 2D box with size y = 0) draws nothing, as
//! GenCase does; `solid` still draws. In `solid` mode only nodes strictly inside are drawn (for a
//! face: on its snapped plane, strictly inside its two in-plane ranges). `face` mode draws the
//! surface of a solid box; `wire` its edges.
use crate::case::xml::Element;
use crate::error::{Error, Result};
use crate::generator::draw::{DrawCtx, DrawMode};
use crate::generator::shapes_out::ShapeGeom;

/// Faces as (axis, upper side).
const FACES: [(&str, usize, bool); 6] = [
    ("left", 0, false),
    ("right", 0, true),
    ("front", 1, false),
    ("back", 1, true),
    ("bottom", 2, false),
    ("top", 2, true),
];

/// Parsed `<boxfill>`: `None` = solid, else one flag per face in [`FACES`] order.
pub fn parse_boxfill(el: &Element) -> Result<Option<[bool; 6]>> {
    let t = match el.child("boxfill") {
        Some(b) => b.text(),
        None => "solid".to_string(),
    };
    let mut faces = [false; 6];
    let mut solid = false;
    for flag in t.split('|').map(|s| s.trim().to_ascii_lowercase()) {
        match flag.as_str() {
            "solid" => solid = true,
            "all" => faces = [true; 6],
            f => match FACES.iter().position(|(n, _, _)| *n == f) {
                Some(i) => faces[i] = true,
                None => {
                    return Err(Error::case(
                        &el.loc,
                        format!(
                            "unknown boxfill flag '{f}' (expected solid, all, bottom, top, left, right, front or back, joined with |)"
                        ),
                    ));
                }
            },
        }
    }
    Ok(if solid { None } else { Some(faces) })
}

/// Reads `<point>` + `<size>` | `<endpoint>` and returns (min, max) after the transform.
pub fn box_corners(el: &Element, ctx: &DrawCtx) -> Result<([f64; 3], [f64; 3])> {
    let p = ctx.eval.point(el.require_child("point")?)?;
    let q = match (el.child("size"), el.child("endpoint")) {
        (Some(s), None) => {
            let s = ctx.eval.point(s)?;
            [p[0] + s[0], p[1] + s[1], p[2] + s[2]]
        }
        (None, Some(e)) => ctx.eval.point(e)?,
        (Some(_), Some(_)) => {
            return Err(Error::case(
                &el.loc,
                "give either <size> or <endpoint>, not both",
            ));
        }
        (None, None) => return Err(Error::case(&el.loc, "missing <size> (or <endpoint>)")),
    };
    if ctx.state.axis_aligned().is_none() {
        return Err(Error::case(
            &el.loc,
            "<drawbox> under a rotation matrix is not supported (use drawprism or drawfilestl)",
        ));
    }
    let (a, b) = (ctx.state.apply(p), ctx.state.apply(q));
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for k in 0..3 {
        lo[k] = a[k].min(b[k]);
        hi[k] = a[k].max(b[k]);
    }
    Ok((lo, hi))
}

/// Fills an unclipped inclusive index box.
fn fill(ctx: &mut DrawCtx, lo: [i64; 3], hi: [i64; 3]) {
    let lat = &ctx.grid.lat;
    let (Some(x), Some(y), Some(z)) = (
        lat.clip(0, lo[0], hi[0]),
        lat.clip(1, lo[1], hi[1]),
        lat.clip(2, lo[2], hi[2]),
    ) else {
        return;
    };
    let c = ctx.state.cell;
    ctx.grid.set_box([x.0, y.0, z.0], [x.1, y.1, z.1], c);
}

/// `<layers vdp="v0,v1,…">`: the offsets, in units of dp, of the copies of the drawn faces.
fn parse_layers(el: &Element, ctx: &DrawCtx) -> Result<Option<Vec<f64>>> {
    let Some(l) = el.child("layers") else {
        return Ok(None);
    };
    let text = l.require_attr("vdp")?;
    let mut v = Vec::new();
    for part in text.split(',') {
        let t = part.trim();
        let x = ctx.eval.value(t).map_err(|m| {
            Error::case(
                &l.loc,
                format!("<layers vdp>: {m} (expected a comma list such as vdp=\"0.5,1.5\")"),
            )
        })?;
        v.push(x);
    }
    Ok(Some(v))
}

pub fn draw(el: &Element, ctx: &mut DrawCtx) -> Result<()> {
    let fillspec = parse_boxfill(el)?;
    let (lo, hi) = box_corners(el, ctx)?;
    let layers = parse_layers(el, ctx)?;
    if !ctx.state.draw_points {
        return Ok(());
    }
    let Some(layers) = layers else {
        return draw_box(ctx, fillspec, lo, hi);
    };
    // `<layers>` [EXP, CaseDambreak2DVRes]: for every offset v the drawn faces are moved
    // outwards by v·dp and the box grows by v·dp on those sides only (a side that is not
    // drawn keeps its position), then the faces of that grown box are drawn. This reproduces
    // GenCase's 5-layer tank of the VRes dam break node for node (4035 + removed = 5060 nodes).
    let Some(faces) = fillspec else {
        return Err(Error::case(
            &el.loc,
            "<drawbox><layers> with boxfill solid is not supported (layers copy the drawn faces; use a face list such as bottom|left|right)",
        ));
    };
    let dp = ctx.eval.value("#Dp").unwrap_or(ctx.grid.lat.dp);
    for off in layer_offsets(&layers, dp, ctx.grid.lat.dp, ctx.mdbc) {
        let (mut a, mut b) = (lo, hi);
        for (f, &(_, axis, upper)) in FACES.iter().enumerate() {
            if faces[f] {
                if upper {
                    b[axis] += off;
                } else {
                    a[axis] -= off;
                }
            }
        }
        draw_box(ctx, fillspec, a, b)?;
    }
    Ok(())
}

/// The offsets (m) of the layers `vdp` (in units of the case's `dp`) on a lattice of spacing
/// `lat_dp`. With lat_dp = dp (every uniform case) they are v·dp. The variable-resolution
/// generation (src/vr/generate.rs) draws on the finest lattice, lat_dp = dp/2ᵏ, and thins it
/// by the resolution map: there the layers are v·dp of the case's Dp (where GenCase's coarse
/// zone has them; v·lat_dp would fall between the nodes, half-node ties), and when they are
/// consecutive (steps of 1, as the official cases' 0.5, 1.5, … 4.5) the slab between the first
/// (the surface, for a first layer at 0.5 with `mdbc` walls) and the last is filled at lat_dp, so that the
/// thinning leaves the coarse zone's layers in the coarse region and rows of the fine spacing,
/// as deep, in the refined one.
fn layer_offsets(vdp: &[f64], dp: f64, lat_dp: f64, mdbc: bool) -> Vec<f64> {
    let consecutive = vdp.windows(2).all(|w| ((w[1] - w[0]) - 1.0).abs() < 1e-9);
    if lat_dp >= dp * (1.0 - 1e-9) || !consecutive || vdp.is_empty() {
        return vdp.iter().map(|v| v * dp).collect();
    }
    // From the surface with mDBC walls when the first layer is half a Dp out (the mDBC
    // layout: the coarse nodes are dp/2 off the surface, so the surface nodes belong to the
    // refined levels only, whose wall surface for mDBC is half their spacing inside,
    // src/vr/generate.rs `shift_normals_to_level`).
    let first = if mdbc && (vdp[0] - 0.5).abs() < 1e-9 {
        0.0
    } else {
        vdp[0] * dp
    };
    let last = vdp[vdp.len() - 1] * dp;
    let n = ((last - first) / lat_dp).round() as usize;
    (0..=n).map(|k| first + k as f64 * lat_dp).collect()
}

/// Draws the box (lo, hi) with the given fill in the current mode.
fn draw_box(
    ctx: &mut DrawCtx,
    fillspec: Option<[bool; 6]>,
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<()> {
    let lat = ctx.grid.lat.clone();
    let snapped_lo = [0, 1, 2].map(|a| lat.snap(a, lo[a]));
    let snapped_hi = [0, 1, 2].map(|a| lat.snap(a, hi[a]));
    let degenerate = (0..3).any(|a| snapped_lo[a] == snapped_hi[a]);
    let mode = ctx.state.mode;
    let faces = match (mode, fillspec) {
        (DrawMode::Full, None) => {
            fill(ctx, snapped_lo, snapped_hi);
            return Ok(());
        }
        (DrawMode::Solid, None) => {
            let r = [0, 1, 2].map(|a| lat.strict_range(a, lo[a], hi[a]));
            fill(ctx, r.map(|x| x.0), r.map(|x| x.1));
            return Ok(());
        }
        (DrawMode::Wire, _) => {
            draw_edges(ctx, snapped_lo, snapped_hi);
            return Ok(());
        }
        (DrawMode::Face, None) => [true; 6],
        (_, Some(f)) => f,
    };
    if degenerate {
        return Ok(());
    }
    for (f, &(_, axis, upper)) in FACES.iter().enumerate() {
        if !faces[f] {
            continue;
        }
        let plane = if upper {
            snapped_hi[axis]
        } else {
            snapped_lo[axis]
        };
        let (mut a, mut b) = (snapped_lo, snapped_hi);
        if mode == DrawMode::Solid {
            for k in 0..3 {
                if k != axis {
                    (a[k], b[k]) = lat.strict_range(k, lo[k], hi[k]);
                }
            }
        }
        a[axis] = plane;
        b[axis] = plane;
        fill(ctx, a, b);
    }
    Ok(())
}

/// Corner indices (bit 0 = x, bit 1 = y, bit 2 = z at the upper side) of each face in
/// [`FACES`] order, counter-clockwise seen from outside.
const FACE_CORNERS: [[usize; 4]; 6] = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
];

/// The surface of a `<drawbox>` for shape output: its faces (all six for `solid`, else those of
/// `<boxfill>`) as quads, after the transform. Independent of the draw mode.
pub fn surface(el: &Element, ctx: &DrawCtx) -> Result<ShapeGeom> {
    let faces = parse_boxfill(el)?.unwrap_or([true; 6]);
    let (lo, hi) = box_corners(el, ctx)?;
    let corner = |i: usize| [0, 1, 2].map(|a| if (i >> a) & 1 == 1 { hi[a] } else { lo[a] });
    Ok(ShapeGeom::Polygons(
        FACE_CORNERS
            .iter()
            .zip(faces)
            .filter(|(_, on)| *on)
            .map(|(c, _)| c.map(corner).to_vec())
            .collect(),
    ))
}

fn draw_edges(ctx: &mut DrawCtx, lo: [i64; 3], hi: [i64; 3]) {
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for &pu in &[lo[u], hi[u]] {
            for &pv in &[lo[v], hi[v]] {
                let (mut a, mut b) = (lo, hi);
                a[u] = pu;
                b[u] = pu;
                a[v] = pv;
                b[v] = pv;
                fill(ctx, a, b);
            }
        }
    }
}
